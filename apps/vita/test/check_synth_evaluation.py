"""Asserts the evaluation table of `vita synth --scenes 6 --size 64 --seed 1 --evaluate`.

The expected values were computed once by that command (GCC 12, x86-64, 2026-12-17). The world,
the teacher and the pseudo-labeller are deterministic for a seed, so the values move only with
floating-point details: the same build under VITA_ISA=baseline, avx2 and avx512 differs by at most
2.7e-6 (a few swapped ranks among the ~4000 pixels of a scene). The tolerance, 1e-3 absolute,
leaves room for another compiler or libm while a changed formula moves the values by far more
(reading the teacher's inverse depth as depth moves every one of them by 0.023 to 0.86).

    python3 check_synth_evaluation.py <dataset folder>/evaluation.json
"""
import json
import sys

TOLERANCE = 1e-3
EXPECTED = {  # split: (scenes, slope rho, slope IoU, elevation rho, elevation IoU)
    "train": (3, 0.605918, 0.783064, 0.601225, 0.553751),
    "val": (1, 0.601926, 0.869856, 0.758981, 0.755176),
    "test": (1, 0.701375, 0.850534, 0.736285, 0.739895),
    "test-snow": (1, 0.741148, 0.807092, 0.619805, 0.610063),
    "all": (6, 0.643700, 0.812779, 0.653124, 0.627731),
}
KEYS = ("slope_spearman", "slope_iou", "elevation_spearman", "elevation_iou")

splits = json.load(open(sys.argv[1]))["splits"]
failures = []
if set(splits) != set(EXPECTED):
    failures.append(f"splits {sorted(splits)}, expected {sorted(EXPECTED)}")
for name, (scenes, *values) in EXPECTED.items():
    got = splits.get(name, {})
    if got.get("scenes") != scenes:
        failures.append(f"{name}: {got.get('scenes')} scenes, expected {scenes}")
    for key, want in zip(KEYS, values):
        v = got.get(key)
        if not isinstance(v, (int, float)) or abs(v - want) > TOLERANCE:
            failures.append(f"{name}.{key} = {v}, expected {want} ± {TOLERANCE}")
        else:
            print(f"ok {name}.{key} = {v:.6f} (expected {want} ± {TOLERANCE})")
for f in failures:
    print("FAIL:", f)
sys.exit(1 if failures else 0)
