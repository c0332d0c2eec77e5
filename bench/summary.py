"""Prints the tables of docs/performance.md from the Google Benchmark JSON files that
scripts/bench.sh writes into one folder (stdlib only).

Each row is the median over the repetitions of a benchmark (its only run when it has one); the
time is CPU time (for the NumPy rows, a manual time: the script's own median of 20 calls in CPU
time) except for the rows that ask for wall time (UseRealTime: the LibTorch model rows, marked).
Ratios are between rows of the same file, i.e. of one run.

Usage: summary.py OUT_DIR
"""
import json
import os
import re
import sys
from collections import namedtuple

UNIT = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}
# t: the row's time in ms (wall where kind == "wall", else CPU); cpu: its CPU time in ms (the
# process's for MeasureProcessCPUTime rows, else the benchmark thread's); label and items_per_second
# as the program set them (None when it did not).
Row = namedtuple("Row", "t kind cpu label ips")


def rows(path):
    """run_name -> Row for one JSON file, and the file's context."""
    with open(path) as f:
        data = json.load(f)
    out = {}
    for b in data.get("benchmarks", []):
        if b.get("error_occurred"):
            continue
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        name = b.get("run_name", b["name"])
        if b.get("run_type") == "iteration" and b.get("repetitions", 1) > 1:
            continue  # the median aggregate stands for the repetitions
        manual = "manual_time" in b["name"]  # a time the program measured itself: the NumPy rows' CPU time
        wall = "real_time" in b["name"]
        unit = UNIT[b.get("time_unit", "ns")]
        t = b["real_time"] if manual or wall else b["cpu_time"]
        out[name] = Row(t * unit, "wall" if wall else "CPU", b["cpu_time"] * unit, b.get("label"),
                        b.get("items_per_second"))
    return out, data.get("context", {})


def ms(t):
    return f"{t:.3g} ms" if t < 1000 else f"{t / 1000:.3g} s"


def header(title, context):
    isa = context.get("vita_isa")
    print(f"\n### {title}" + (f" (vita ISA: {isa})" if isa else ""))
    load = context.get("load_avg")
    print(f"\nrun of {context.get('date', '?')}"
          + (", load average " + " ".join(f"{x:.2f}" for x in load) if load else ""))
    print()


def geometry(r):
    print("| stage | vita | NumPy float32, scatter + eigh (baseline) | baseline / vita "
          "| NumPy float64, full SVD | SVD / vita |")
    print("|---|---:|---:|---:|---:|---:|")
    for stage, key in (("plane fit", "plane_fit"), ("per-pixel", "per_pixel"), ("total", "total")):
        v = r.get(f"BM_pseudo_labels_{key}")
        n = r.get(f"BM_numpy_{key}/iterations:1/manual_time")
        s = r.get(f"BM_numpy_svd64_{key}/iterations:1/manual_time")
        if not v:
            continue
        cells = [stage, ms(v[0])]
        for other in (n, s):
            cells += [ms(other[0]), f"{other[0] / v[0]:.1f}x"] if other else ["-", "-"]
        print("| " + " | ".join(cells) + " |")


def against(r, baseline, label, cost=False, only=""):
    """Every row with its time and baseline / row (how many times faster than the baseline), or
    row / baseline when `cost` (how many baselines a row costs); only rows whose name starts with
    `only` get a ratio (the others measure something else). Where the rows are timed in wall time,
    their CPU time and the ratio of CPU times come in two more columns."""
    b = r.get(baseline)
    wall = any(row.kind == "wall" for row in r.values())

    def ratio(name, t, tb):
        if not b or not name.startswith(only):
            return "-"
        return f"{t / tb:.2f}x" if cost else f"{tb / t:.2f}x"

    head = "row / " + label if cost else label + " / row"
    if wall:
        print(f"| row | wall | CPU | {head} (wall) | {head} (CPU) |")
        print("|---|---:|---:|---:|---:|")
    else:
        print(f"| row | time | {head} |")
        print("|---|---:|---:|")
    for name, row in r.items():
        cells = [name, ms(row.t)]
        if wall:
            cells += [ms(row.cpu), ratio(name, row.t, b.t if b else 0), ratio(name, row.cpu, b.cpu if b else 0)]
        else:
            cells += [ratio(name, row.t, b.t if b else 0)]
        print("| " + " | ".join(cells) + " |")


def training(r):
    """The ViTA step against the SAM2 step of the same arguments (threads, size), wall and CPU."""
    print("| size | SAM2 step (wall / CPU) | ViTA step (wall / CPU) | ViTA / SAM2 (wall / CPU) "
          "| images/s (ViTA, wall) |")
    print("|---|---:|---:|---:|---:|")
    for name, s in r.items():
        if not name.startswith("BM_sam2_train_step/"):
            continue
        v = r.get(name.replace("BM_sam2_train_step/", "BM_vita_train_step/", 1))
        if not v:
            continue
        ips = f"{v.ips:.3g}" if v.ips else "-"
        print(f"| {v.label or name} ({s.label or '-'}; {name.split('/')[1]} thread(s)) "
              f"| {ms(s.t)} / {ms(s.cpu)} | {ms(v.t)} / {ms(v.cpu)} "
              f"| {v.t / s.t:.2f} / {v.cpu / s.cpu:.2f} | {ips} |")


def distributed(text):
    """The table of bench/distributed_scaling.sh's `dist_worker bench` lines: each round's images/s
    (rank 0, global), all-reduce time per step and its share of the step, by number of processes."""
    runs = {}
    for m in re.finditer(r"(\d+) process\(es\): dist_worker bench: ([\d.]+) images/s, all-reduce ([\d.]+) "
                         r"ms/step \(([\d.]+)% of the step\)", text):
        runs.setdefault(int(m[1]), []).append((float(m[2]), float(m[3]), float(m[4])))
    if not runs:
        return
    print("| processes | images/s (each round) | median images/s | all-reduce per step | share of the step |")
    print("|---|---:|---:|---:|---:|")
    for n, rs in sorted(runs.items()):
        ips = sorted(r[0] for r in rs)
        median = (ips[(len(ips) - 1) // 2] + ips[len(ips) // 2]) / 2
        reduce = ", ".join(f"{r[1]:.1f} ms" for r in rs) if n > 1 else "-"
        share = ", ".join(f"{r[2]:.0f} %" for r in rs) if n > 1 else "-"
        print(f"| {n} | {', '.join(f'{r[0]:.0f}' for r in rs)} | {median:.0f} | {reduce} | {share} |")
    print()


BASELINES = {
    "postprocess": ("postprocess/torch_eager", "torch_eager"),
    "losses": ("torch_autograd", "autograd"),
    "synth": ("BM_baseline_pixel_pass", "pixel pass", True),
    "corrupt": ("BM_baseline_opencv_gaussian_blur", "blur", True),
    "sam2": ("BM_vita_sam2_bplus_image_encoder_512/threads:1/onednn:0/iterations:5/process_time/real_time", "onednn:0",
             False, "BM_vita_sam2_bplus_image_encoder_512/threads:1/"),
    "vita": ("BM_sam2_bplus_encode_and_decode_512/1/real_time", "SAM2 encode+decode", True),
}


def main():
    out = sys.argv[1]
    machine = os.path.join(out, "machine.txt")
    if os.path.exists(machine):
        with open(machine) as f:
            print("".join("    " + line for line in f))
    names = [n for n in os.listdir(out) if n.endswith(".json")]
    for name in sorted(names, key=lambda n: (re.sub(r"-(avx2|torch-avx512)", "", n), len(n), n)):
        section = name[: -len(".json")]
        try:
            r, context = rows(os.path.join(out, name))
        except (ValueError, KeyError) as e:
            print(f"\n### {section}: unreadable ({e})")
            continue
        base = re.sub(r"-(avx2|torch-avx512)$", "", section)
        note = {"-avx2": " — every library capped at AVX2 on this machine",
                "-torch-avx512": " — LibTorch told to use its AVX-512 kernels (ATEN_CPU_CAPABILITY=avx512)"}
        header(section + note.get(section[len(base):], ""), context)
        if base == "geometry":
            geometry(r)
        elif base == "training":
            training(r)
        elif BASELINES.get(base):
            against(r, *BASELINES[base])
        else:
            against(r, None, "-")
        if base == "postprocess":
            fused = r.get("postprocess/fused/host_reused_buffers")
            eager = r.get("postprocess/torch_eager")
            floor = r.get("floor/read_5_write_4_maps")
            if fused and eager and floor:
                print(f"\nfused (reused buffers) is {eager[0] / fused[0]:.2f}x faster than torch_eager; "
                      f"it takes {fused[0] / floor[0]:.2f}x the memory floor; torch_eager / floor = "
                      f"{eager[0] / floor[0]:.2f}x")
    for name, title in (("labeller.txt", "labeller (vita pseudo-labels, 256 images of 512 x 512)"),
                        ("distributed.txt", "distributed (bench/distributed_scaling.sh)")):
        if os.path.exists(os.path.join(out, name)):
            print(f"\n### {title}\n")
            with open(os.path.join(out, name)) as f:
                text = f.read()
            if name == "distributed.txt":
                distributed(text)
            print("".join("    " + line for line in text.splitlines(True)))


if __name__ == "__main__":
    main()
