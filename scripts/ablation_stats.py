#!/usr/bin/env python3
"""Table III over several seeds: per variant the mean ± standard deviation over seeds of the
mean over test domains (IoU, precision, recall, AP of T at 0.5, in %), and for each claim of the
paper's Sec. IV-D the paired difference over seeds with a 95 % Student-t interval, read as
"holds" (the interval lies on the paper's side of 0), "does not hold" (it lies on the other side)
or "not resolved" (it contains 0); then the same differences per test domain. With one seed
there is no interval: every claim is "not resolved" and the differences are printed as they are.

    python3 scripts/ablation_stats.py SEED_DIR [SEED_DIR ...]   # each SEED_DIR/<variant>/eval/report.json

Paired: seed s gives one dataset and one fine-tuning seed for all five variants, so a difference
is taken within a seed and its spread over seeds is what the interval measures.
"""
import json
import math
import statistics
import sys
from pathlib import Path

VARIANTS = ["a1-genie", "a2-su", "a3-gd", "a4-su-gd", "a5-vita"]
NAMES = {"a1-genie": "A1", "a2-su": "A2", "a3-gd": "A3", "a4-su-gd": "A4", "a5-vita": "A5"}
METRICS = ["iou", "precision", "recall", "ap"]

# The claims of Sec. IV-D (Table III): (label, better variant, baseline, metric, the paper's difference in points).
CLAIMS = [
    ("A2 > A1 in precision (semantic uncertainty)", "a2-su", "a1-genie", "precision", 83.55 - 73.04),
    ("A3 > A1 in precision (geometric distillation)", "a3-gd", "a1-genie", "precision", 77.87 - 73.04),
    ("A4 > A1 in IoU (SU + GD)", "a4-su-gd", "a1-genie", "iou", 77.34 - 71.26),
    ("A4 > A1 in precision (SU + GD)", "a4-su-gd", "a1-genie", "precision", 83.33 - 73.04),
    ("A5 > A4 in IoU (CMT)", "a5-vita", "a4-su-gd", "iou", 78.52 - 77.34),
    ("A5 > A4 in precision (CMT)", "a5-vita", "a4-su-gd", "precision", 84.80 - 83.33),
]

# Two-sided 95 % quantiles of Student's t, df = 1 … 30 (beyond: the normal's 1.96).
T975 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145, 2.131,
        2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042]


def t_quantile(df):
    return T975[df - 1] if df <= len(T975) else 1.96


def interval(diffs):
    """Mean and 95 % t-interval of paired differences (None for fewer than two)."""
    m = statistics.fmean(diffs)
    if len(diffs) < 2:
        return m, None
    half = t_quantile(len(diffs) - 1) * statistics.stdev(diffs) / math.sqrt(len(diffs))
    return m, (m - half, m + half)


def interval_text(ci):
    return f"[{ci[0]:+.1f}, {ci[1]:+.1f}]" if ci else "-"


def verdict(ci):
    if ci is None or ci[0] <= 0 <= ci[1]:
        return "not resolved"
    return "holds" if ci[0] > 0 else "does not hold"


def load(seed_dirs):
    """{variant: [report per seed]}, every seed having every variant."""
    out = {v: [] for v in VARIANTS}
    for d in seed_dirs:
        for v in VARIANTS:
            p = Path(d) / v / "eval" / "report.json"
            if not p.exists():
                sys.exit(f"ablation_stats: {p} is missing (every seed needs all five variants)")
            out[v].append(json.loads(p.read_text()))
    return out


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    reports = load(sys.argv[1:])
    n = len(sys.argv) - 1
    value = lambda r, metric: 100 * r["mean"][metric]
    fmt = lambda xs: f"{statistics.fmean(xs):.1f} ± {statistics.stdev(xs):.1f}" if len(xs) > 1 else f"{xs[0]:.1f}"
    print(f"## Table III on the synthetic world: mean over the test domains, {n} seed{'s' if n > 1 else ''} "
          f"(mean ± sd over seeds, T at 0.5, %)\n")
    print("| | SU | GD | CMT | IoU | Prec. | Rec. | AP |")
    print("|---|:-:|:-:|:-:|---:|---:|---:|---:|")
    marks = {"a1-genie": ("", "", ""), "a2-su": ("x", "", ""), "a3-gd": ("", "x", ""), "a4-su-gd": ("x", "x", ""),
             "a5-vita": ("x", "x", "x")}
    for v in VARIANTS:
        cells = [fmt([value(r, m) for r in reports[v]]) for m in METRICS]
        print(f"| {NAMES[v]} {v} | " + " | ".join(marks[v]) + " | " + " | ".join(cells) + " |")
    domains = list(reports["a1-genie"][0]["domains"])
    print("\n## Per domain: IoU / precision / recall of T (%, mean over seeds)\n")
    print("| | " + " | ".join(domains) + " |")
    print("|---|" + "---:|" * len(domains))
    for v in VARIANTS:
        cells = []
        for d in domains:
            got = [r["domains"][d] for r in reports[v] if d in r["domains"]]
            cells.append(" / ".join(f"{100 * statistics.fmean(s[k] for s in got):.1f}"
                                    for k in ("iou", "precision", "recall")) if got else "-")
        print(f"| {NAMES[v]} | " + " | ".join(cells) + " |")
    print(f"\n## The paper's claims (Sec. IV-D): paired differences over {n} seed{'s' if n > 1 else ''}, "
          "95 % t-interval, points\n")
    print("| claim | paper | here (mean) | 95 % interval | reading |")
    print("|---|---:|---:|---|---|")
    for label, better, base, metric, paper in CLAIMS:
        m, ci = interval([value(a, metric) - value(b, metric) for a, b in zip(reports[better], reports[base])])
        print(f"| {label} | {paper:+.1f} | {m:+.1f} | {interval_text(ci)} | {verdict(ci)} |")
    print(f"\n## The same claims per test domain (the reading above is the mean over the domains; this one "
          "shows where an effect comes from): mean [95 % interval], points\n")
    print("| claim | " + " | ".join(domains) + " |")
    print("|---|" + "---|" * len(domains))
    for label, better, base, metric, _ in CLAIMS:
        cells = []
        for d in domains:
            pairs = [(a["domains"][d], b["domains"][d]) for a, b in zip(reports[better], reports[base])
                     if d in a["domains"] and d in b["domains"]]
            m, ci = interval([100 * (a[metric] - b[metric]) for a, b in pairs]) if pairs else (None, None)
            cells.append("-" if m is None else f"{m:+.1f} {interval_text(ci)}")
        print(f"| {label} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
