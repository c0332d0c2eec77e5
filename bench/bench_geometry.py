"""Baseline for bench/bench_geometry.cpp: a straightforward vectorised NumPy implementation of the
geometric pseudo-labels of ViTA Sec. III-E, with the same conventions as vita's defaults
(inverse depth, median normalisation, unit coordinates, central differences via np.gradient,
least-squares plane by SVD over the traversable points, beta = 3).

Usage:
  bench_geometry.py DEPTH.npy MASK.npy REPEATS
      prints "plane_fit_ms=...", "per_pixel_ms=..." (everything but the fit, as in bench_geometry.cpp)
      and "total_ms=...", each the best of REPEATS
  bench_geometry.py make-folder DIR COUNT SIZE
      writes DIR/depth/<k>.npy (float32 depth) and DIR/labels/<k>.npy (uint8 ground mask) of COUNT
      analytic scenes (a pitched pinhole camera over flat ground with one box, moved per scene),
      the input of the `vita pseudo-labels` throughput measurement in docs/performance.md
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
    fit = time.perf_counter() - t0

    gv, gu = np.gradient(d, s)
    n = np.stack([-gu, -gv, np.ones_like(d)], axis=-1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    slope = np.clip((1.0 - np.abs(n @ normal)) * d, 0.0, 1.0)
    height = np.maximum(points @ normal - offset, 0.0)
    elevation = 1.0 - np.exp(-beta * height)
    slope[~valid] = 0
    elevation[~valid] = 0
    return slope, elevation, valid, fit


def render(size, k):
    """Depth z and ground mask of a camera 1.5 m above flat ground, pitched down 0.35 rad, f = 0.8 size,
    looking at a box that moves with k (sky is NaN)."""
    f, c, height, pitch = 0.8 * size, size / 2 - 0.5, 1.5, 0.35
    r, col = np.mgrid[0:size, 0:size].astype(np.float64)
    x, y = (col - c) / f, (r - c) / f
    dirs = np.stack([x, -y * np.cos(pitch) - np.sin(pitch), -y * np.sin(pitch) + np.cos(pitch)], axis=-1)
    origin = np.array([0.0, height, 0.0])
    with np.errstate(divide="ignore", invalid="ignore"):
        t_ground = np.where(dirs[..., 1] < 0, -height / dirs[..., 1], np.inf)
        lo = np.array([-1.0 + 0.1 * (k % 7), 0.0, 4.0 + 0.2 * (k % 5)])
        hi = np.array([0.2 + 0.1 * (k % 7), 0.3 + 0.1 * (k % 4), 5.0 + 0.2 * (k % 5)])
        ta, tb = (lo - origin) / dirs, (hi - origin) / dirs
        t_near = np.max(np.minimum(ta, tb), axis=-1)
        t_far = np.min(np.maximum(ta, tb), axis=-1)
    t_box = np.where((t_near <= t_far) & (t_near > 0), t_near, np.inf)
    t = np.minimum(t_ground, t_box)
    depth = np.where(np.isfinite(t), t, np.nan).astype(np.float32)
    return depth, (t_ground < t_box).astype(np.uint8)


def make_folder(root, count, size):
    import os

    for sub in ("depth", "labels"):
        os.makedirs(os.path.join(root, sub), exist_ok=True)
    for k in range(count):
        depth, mask = render(size, k)
        np.save(os.path.join(root, "depth", f"{k:06d}.npy"), depth)
        np.save(os.path.join(root, "labels", f"{k:06d}.npy"), mask)


def main():
    if sys.argv[1] == "make-folder":
        make_folder(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]))
        return
    depth = np.load(sys.argv[1]).astype(np.float64)
    mask = np.load(sys.argv[2])
    repeats = int(sys.argv[3])
    best = [float("inf")] * 3
    for _ in range(repeats):
        start = time.perf_counter()
        _, _, _, fit = pseudo_labels(depth, mask)
        total = time.perf_counter() - start
        best = [min(a, b) for a, b in zip(best, (fit, total - fit, total))]
    print(f"plane_fit_ms={best[0] * 1e3:.4f}")
    print(f"per_pixel_ms={best[1] * 1e3:.4f}")
    print(f"total_ms={best[2] * 1e3:.4f}")


if __name__ == "__main__":
    main()
