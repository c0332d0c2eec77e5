#!/usr/bin/env python3
"""The Python module's call overhead and its post-processing paths, single-threaded, one run.

Rows (CPU time per call, median of --reps runs of --iters calls each; docs/performance.md,
"Python module"):
  pdt_python          vita.strategy.independent()(vita.loss.pdt(), x, y).backward() on (1, 3, 512, 512)
                      float logits, the workload of bench_losses' torch_autograd row, which this
                      script runs in the same session as the C++ baseline (--cxx-bench)
  pdt_cxx             that C++ row (bench/bench_losses --benchmark_filter=torch_autograd)
  pseudo_labels_512   vita.geometry.pseudo_labels on a 512x512 teacher map of the synthetic world
  pseudo_labels_8     the same call on 8x8: the fixed cost of a call (binding + C++ set-up), an upper
                      bound of the binding's overhead per call
  postprocess_fused / postprocess_generic / postprocess_eager
                      vita.postprocess on (3, 512, 512) + (2, 512, 512) float CPU tensors on each
                      path, and the same formulas written in torch eager
  pool_2_threads      eight 1024x1024 pseudo-label calls in a 2-thread pool vs serially (the GIL is released),
                      measured first, with glibc's default allocator; every other row runs after
                      vita.keep_large_allocations_in_heap(), as the C++ benchmark programs do

Usage: PYTHONPATH=build/release/python python3 bench/bench_python.py [--cxx-bench build/release/bench/bench_losses]
"""
import argparse
import concurrent.futures
import json
import os
import subprocess
import tempfile
import time

import numpy as np
import torch

import vita


def cpu_time(function, iters, reps):
    times = []
    for _ in range(reps):
        start = time.process_time()
        for _ in range(iters):
            function()
        times.append((time.process_time() - start) / iters)
    return float(np.median(times))


def wall_time(function, reps):
    times = []
    for _ in range(reps):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def eager_postprocess(sem, geo, alpha=0.7, eps=1e-6):
    p = torch.sigmoid(sem)
    mean = p.mean(dim=0)
    var = ((p - mean) ** 2).mean(dim=0)
    c = 1 - alpha * var / (var.max() + eps)
    risk = torch.sigmoid(geo)
    return mean, var, c, c * mean * (1 - (risk[0] + risk[1]) / 2)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--reps", type=int, default=5)
    parser.add_argument("--cxx-bench", default=os.path.join("build", "release", "bench", "bench_losses"))
    args = parser.parse_args()
    torch.set_num_threads(1)
    # First, with glibc's default allocator: the thread pool (its arenas are not tuned by the call below)
    big = vita.synth.scene(4, size=1024)
    big_depth, big_mask = np.nan_to_num(big["teacher_inverse_depth"], nan=0.0), big["traversable"]
    images = [big_depth * (1 + 0.01 * i) for i in range(8)]
    serial = wall_time(lambda: [vita.geometry.pseudo_labels(d, big_mask) for d in images], args.reps)
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        list(pool.map(lambda d: vita.geometry.pseudo_labels(d, big_mask), images[:2]))  # the threads start
        pooled = wall_time(lambda: list(pool.map(lambda d: vita.geometry.pseudo_labels(d, big_mask), images)),
                           args.reps)
    vita.keep_large_allocations_in_heap()  # as the C++ benchmark programs do; from here on
    rows = {}

    generator = torch.Generator().manual_seed(7)
    x0 = torch.randn(1, 3, 512, 512, generator=generator) * 3
    y = (torch.rand(1, 512, 512, generator=generator) < 0.4).float()
    strategy, pdt = vita.strategy.independent(), vita.loss.pdt()

    def pdt_step():
        x = x0.clone().requires_grad_(True)
        strategy(pdt, x, y).backward()

    rows["pdt_python"] = cpu_time(pdt_step, 10, args.reps)
    if os.path.exists(args.cxx_bench):
        with tempfile.NamedTemporaryFile(suffix=".json") as report:
            subprocess.run([args.cxx_bench, "--benchmark_filter=torch_autograd", f"--benchmark_out={report.name}",
                            "--benchmark_out_format=json", f"--benchmark_repetitions={args.reps}",
                            "--benchmark_report_aggregates_only=true"], check=True, capture_output=True)
            runs = json.load(open(report.name))["benchmarks"]
        median = next(r for r in runs if r.get("aggregate_name") == "median")
        rows["pdt_cxx"] = median["cpu_time"] * {"ms": 1e-3, "us": 1e-6, "ns": 1e-9}[median["time_unit"]]

    scene = vita.synth.scene(3, size=512)
    depth = np.nan_to_num(scene["teacher_inverse_depth"], nan=0.0)
    mask = scene["traversable"]
    rows["pseudo_labels_512"] = cpu_time(lambda: vita.geometry.pseudo_labels(depth, mask), 10, args.reps)
    small_depth, small_mask = np.ascontiguousarray(depth[::64, ::64]), np.ascontiguousarray(mask[::64, ::64])
    small_mask[:] = 1
    rows["pseudo_labels_8"] = cpu_time(lambda: vita.geometry.pseudo_labels(small_depth, small_mask), 200, args.reps)

    sem = torch.randn(3, 512, 512, generator=generator) * 3
    geo = torch.randn(2, 512, 512, generator=generator) * 3
    rows["postprocess_fused"] = cpu_time(lambda: vita.postprocess(sem, geo), 20, args.reps)
    rows["postprocess_generic"] = cpu_time(lambda: vita.postprocess(sem, geo, allow_fused=False), 20, args.reps)
    rows["postprocess_eager"] = cpu_time(lambda: eager_postprocess(sem, geo), 20, args.reps)



    print(f"torch {torch.__version__}, {torch.get_num_threads()} thread(s), median of {args.reps}")
    for name, seconds in rows.items():
        print(f"  {name:22s} {seconds * 1e3:9.3f} ms")
    if "pdt_cxx" in rows:
        print(f"  PDT through Python / C++:              {rows['pdt_python'] / rows['pdt_cxx']:.3f}")
    print(f"  pseudo-labels fixed cost / 512x512:    {rows['pseudo_labels_8'] / rows['pseudo_labels_512']:.4f}")
    print(f"  postprocess eager / fused:             {rows['postprocess_eager'] / rows['postprocess_fused']:.2f}")
    print(f"  postprocess eager / generic:           {rows['postprocess_eager'] / rows['postprocess_generic']:.2f}")
    print(f"  8 pseudo-label calls at 1024x1024, 2 threads vs 1: {serial / pooled:.2f}x (wall, {os.cpu_count()} cores, "
          f"load average {os.getloadavg()[0]:.1f})")


if __name__ == "__main__":
    main()
