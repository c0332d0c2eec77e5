#!/usr/bin/env python3
"""The geometric pseudo-labels of a folder of depth maps, in a thread pool with a progress bar.

For every <stem>.npy depth map (H, W) in DEPTH and its <stem>.npy mask (non-zero = traversable)
in MASKS, writes <stem>_slope.npy, <stem>_elevation.npy and <stem>_valid.npy to OUT. vita releases
the GIL while it labels, so the threads run on all cores. Images whose mask gives no ground plane
are skipped and listed (vita.DegenerateGroundPlaneError); a broken file stops the run.

    PYTHONPATH=build/release/python python3 examples/python/pseudo_labels_folder.py DEPTH MASKS OUT --depth-kind depth
"""
import argparse
import concurrent.futures
import os
import pathlib

import numpy as np
import tqdm

import vita


def label(depth_file, masks, out, depth_kind):
    depth = np.load(depth_file)
    mask = np.load(masks / depth_file.name) != 0
    try:
        r = vita.geometry.pseudo_labels(depth, mask, depth_kind=depth_kind)
    except vita.DegenerateGroundPlaneError as e:
        return depth_file.stem, str(e)
    for name in ("slope", "elevation", "valid"):
        np.save(out / f"{depth_file.stem}_{name}.npy", r[name])
    return depth_file.stem, None


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("depth", type=pathlib.Path)
    parser.add_argument("masks", type=pathlib.Path)
    parser.add_argument("out", type=pathlib.Path)
    parser.add_argument("--depth-kind", choices=["depth", "inverse_depth"], required=True)
    parser.add_argument("--threads", type=int, default=os.cpu_count())
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    files = sorted(args.depth.glob("*.npy"))
    kind = getattr(vita.geometry.depth_kind, args.depth_kind)
    skipped = []
    with concurrent.futures.ThreadPoolExecutor(args.threads) as pool:
        jobs = [pool.submit(label, f, args.masks, args.out, kind) for f in files]
        for job in tqdm.tqdm(concurrent.futures.as_completed(jobs), total=len(jobs), unit="image"):
            stem, why = job.result()
            if why:
                skipped.append((stem, why))
    print(f"{len(files) - len(skipped)} labelled, {len(skipped)} skipped")
    for stem, why in skipped:
        print(f"  {stem}: {why}")


if __name__ == "__main__":
    main()
