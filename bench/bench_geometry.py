"""Baseline for bench/bench_geometry.cpp: a straightforward vectorised NumPy implementation of the
geometric pseudo-labels of ViTA Sec. III-D, with the same conventions as vita's defaults
(inverse depth, median normalisation, unit coordinates, central differences via np.gradient,
least-squares plane by SVD over the traversable points, beta = 3).

Usage: bench_geometry.py DEPTH.npy MASK.npy REPEATS
Prints three lines "plane_fit_ms=...", "per_pixel_ms=...", "total_ms=..." (best of REPEATS).
"""
import sys
import time

import numpy as np


def plane_fit(points):
    centroid = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - centroid, full_matrices=False)
    normal = vt[-1]
    if normal[2] < 0:
        normal = -normal
    return normal, float(normal @ centroid)


def pseudo_labels(depth, mask, beta=3.0):
    h, w = depth.shape
    valid = np.isfinite(depth) & (depth > 0)
    d = np.where(valid, 1.0 / np.where(valid, depth, 1.0), 0.0)
    d = d / np.median(d[valid])
    s = 1.0 / max(h, w)
    v, u = np.mgrid[0:h, 0:w]
    u = (u + 0.5) * s
    v = (v + 0.5) * s
    points = np.stack([u, v, d], axis=-1)

    t0 = time.perf_counter()
    normal, offset = plane_fit(points[(mask > 0.5) & valid])
    t1 = time.perf_counter()

    gv, gu = np.gradient(d, s)
    n = np.stack([-gu, -gv, np.ones_like(d)], axis=-1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    slope = np.clip((1.0 - np.abs(n @ normal)) * d, 0.0, 1.0)
    height = np.maximum(points @ normal - offset, 0.0)
    elevation = 1.0 - np.exp(-beta * height)
    slope[~valid] = 0
    elevation[~valid] = 0
    t2 = time.perf_counter()
    return slope, elevation, valid, t1 - t0, t2 - t1


def main():
    depth = np.load(sys.argv[1]).astype(np.float64)
    mask = np.load(sys.argv[2])
    repeats = int(sys.argv[3])
    best = [float("inf")] * 3
    for _ in range(repeats):
        start = time.perf_counter()
        _, _, _, fit, per_pixel = pseudo_labels(depth, mask)
        total = time.perf_counter() - start
        best = [min(a, b) for a, b in zip(best, (fit, per_pixel, total))]
    print(f"plane_fit_ms={best[0] * 1e3:.4f}")
    print(f"per_pixel_ms={best[1] * 1e3:.4f}")
    print(f"total_ms={best[2] * 1e3:.4f}")


if __name__ == "__main__":
    main()
