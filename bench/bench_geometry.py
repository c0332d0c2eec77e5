"""Baseline for bench/bench_geometry.cpp: a straightforward vectorised NumPy implementation of the
geometric pseudo-labels of ViTA Sec. III-E, with the same conventions as vita's defaults
(inverse depth, median normalisation, unit coordinates, central differences via np.gradient,
least-squares plane over the traversable points, beta = 3).

The baseline is the fastest straightforward version: float32 throughout, as vita, and the plane
from the 3 x 3 scatter matrix of the centred points and `np.linalg.eigh` (the eigenvector of the
smallest eigenvalue). The version this file had before, float64 and a full SVD of the N x 3
centred points, is timed too ("svd64_" rows) so that the change of baseline can be seen.

Usage:
  bench_geometry.py DEPTH.npy MASK.npy REPEATS
      prints "plane_fit_ms=...", "per_pixel_ms=..." (everything but the fit, as in bench_geometry.cpp)
      and "total_ms=..." of the baseline, then the same three prefixed "svd64_", each the median of
      REPEATS calls in CPU time (time.process_time: the C++ rows report CPU time too, and on a shared
      machine wall time counts the other tenants)
  bench_geometry.py make-folder DIR COUNT SIZE
      writes DIR/depth/<k>.npy (float32 depth) and DIR/labels/<k>.npy (uint8 ground mask) of COUNT
      analytic scenes (a pitched pinhole camera over flat ground with one box, moved per scene),
      the input of the `vita pseudo-labels` throughput measurement in docs/performance.md
"""
import sys
import time

import numpy as np


def plane_fit_eigh(points):
    """Least-squares plane: the eigenvector of the smallest eigenvalue of the 3 x 3 scatter matrix."""
    centroid = points.mean(axis=0)
    q = points - centroid
    _, vectors = np.linalg.eigh(q.T @ q)  # eigenvalues ascending
    normal = vectors[:, 0]
    if normal[2] < 0:
        normal = -normal
    return normal, float(normal @ centroid)


def plane_fit_svd(points):
    """Least-squares plane: the last right singular vector of the centred N x 3 points."""
    centroid = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - centroid, full_matrices=False)
    normal = vt[-1]
    if normal[2] < 0:
        normal = -normal
    return normal, float(normal @ centroid)


def pseudo_labels(depth, mask, plane_fit=plane_fit_eigh, beta=3.0):
    """Slope and elevation risks, validity and the fit's time, in depth's dtype (float32 or float64)."""
    h, w = depth.shape
    dtype = depth.dtype
    valid = np.isfinite(depth) & (depth > 0)
    d = np.zeros_like(depth)
    d[valid] = 1 / depth[valid]
    d /= np.median(d[valid])
    s = dtype.type(1.0 / max(h, w))
    u = (np.arange(w, dtype=dtype) + dtype.type(0.5)) * s
    v = (np.arange(h, dtype=dtype) + dtype.type(0.5)) * s
    points = np.stack(np.broadcast_arrays(u[None, :], v[:, None], d), axis=-1)

    t0 = time.process_time()
    normal, offset = plane_fit(points[(mask > 0.5) & valid])
    fit = time.process_time() - t0
    normal = normal.astype(dtype)

    gv, gu = np.gradient(d, s)
    n = np.stack([-gu, -gv, np.ones_like(d)], axis=-1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    slope = np.clip((1 - np.abs(n @ normal)) * d, 0, 1)
    height = np.maximum(points @ normal - dtype.type(offset), 0)
    elevation = 1 - np.exp(-beta * height)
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


def median_times(depth, mask, repeats, plane_fit):
    """Median of `repeats` calls: (fit, total - fit, total) in ms of CPU time."""
    times = []
    for _ in range(repeats):
        start = time.process_time()
        _, _, _, fit = pseudo_labels(depth, mask, plane_fit)
        total = time.process_time() - start
        times.append((fit, total - fit, total))
    return [1e3 * float(np.median([t[i] for t in times])) for i in range(3)]


def main():
    if sys.argv[1] == "make-folder":
        make_folder(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]))
        return
    depth = np.load(sys.argv[1])
    mask = np.load(sys.argv[2])
    repeats = int(sys.argv[3])
    rows = [("", median_times(depth.astype(np.float32), mask, repeats, plane_fit_eigh)),
            ("svd64_", median_times(depth.astype(np.float64), mask, repeats, plane_fit_svd))]
    for prefix, (fit, per_pixel, total) in rows:
        print(f"{prefix}plane_fit_ms={fit:.4f}")
        print(f"{prefix}per_pixel_ms={per_pixel:.4f}")
        print(f"{prefix}total_ms={total:.4f}")


if __name__ == "__main__":
    main()
