#!/usr/bin/env python3
"""Prints the paper's Table III from `vita eval` reports: one row per variant (IoU / precision /
recall of T at 0.5, in %, averaged over the test domains), then the per-domain table.

    python3 scripts/ablation_table.py RUNS_DIR      # RUNS_DIR/<variant>/eval/report.json
"""
import json
import sys
from pathlib import Path

COLUMNS = {  # the components of each variant, as the paper's Table III
    "a1-genie": ("A1", "", "", ""),
    "a2-su": ("A2", "x", "", ""),
    "a3-gd": ("A3", "", "x", ""),
    "a4-su-gd": ("A4", "x", "x", ""),
    "a5-vita": ("A5", "x", "x", "x"),
}


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    runs = Path(sys.argv[1])
    reports = {}
    for variant in COLUMNS:
        path = runs / variant / "eval" / "report.json"
        if path.exists():
            reports[variant] = json.loads(path.read_text())
    if not reports:
        sys.exit(f"no report under {runs}/<variant>/eval/report.json")
    pct = lambda v: f"{100 * v:.2f}"
    print("## Table III on the synthetic world (mean over the test domains, T at 0.5, %)\n")
    print("| | SU | GD | CMT | IoU | Prec. | Rec. | AP | IoU (P) | Prec. (P) |")
    print("|---|:-:|:-:|:-:|---:|---:|---:|---:|---:|---:|")
    for variant, r in reports.items():
        m = r["mean"]
        name, su, gd, cmt = COLUMNS[variant]
        print(f"| {name} {variant} | {su} | {gd} | {cmt} | {pct(m['iou'])} | {pct(m['precision'])} | "
              f"{pct(m['recall'])} | {pct(m['ap'])} | {pct(m['semantic_only']['iou'])} | "
              f"{pct(m['semantic_only']['precision'])} |")
    domains = list(next(iter(reports.values()))["domains"])
    print("\n## Per domain: IoU / precision / recall of T (%)\n")
    print("| | " + " | ".join(domains) + " |")
    print("|---|" + "---:|" * len(domains))
    for variant, r in reports.items():
        cells = []
        for d in domains:
            s = r["domains"].get(d)
            cells.append(f"{pct(s['iou'])} / {pct(s['precision'])} / {pct(s['recall'])}" if s else "-")
        print(f"| {COLUMNS[variant][0]} {variant} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
