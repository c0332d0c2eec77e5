"""scripts/ablation_stats.py, the main job's statistics: paired differences over seeds, their 95 %
Student-t interval and the reading of each claim, on reports whose numbers are chosen so that the
answer is known by hand."""
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "ablation_stats.py"
VARIANTS = ["a1-genie", "a2-su", "a3-gd", "a4-su-gd", "a5-vita"]


def report(iou, precision, domains=("test", "test-snow")):
    """A `vita eval` report.json with the same scores in every domain."""
    scores = {"iou": iou, "precision": precision, "recall": 0.9, "ap": 0.95}
    return {"mean": scores, "domains": {d: dict(scores) for d in domains}}


def write_seeds(root, scores):
    """scores[variant] = [(iou, precision) per seed] -> the seed folders the script reads."""
    seeds = len(scores["a1-genie"])
    dirs = []
    for s in range(seeds):
        d = root / f"seed-{s + 1}" / "runs"
        for v in VARIANTS:
            (d / v / "eval").mkdir(parents=True)
            (d / v / "eval" / "report.json").write_text(json.dumps(report(*scores[v][s])))
        dirs.append(str(d))
    return dirs


def run(dirs):
    out = subprocess.run([sys.executable, str(SCRIPT), *dirs], capture_output=True, text=True)
    return out.returncode, out.stdout, out.stderr


def claim_row(text, claim):
    return next(line for line in text.splitlines() if line.startswith("| " + claim))


@pytest.fixture
def three_seeds(tmp_path):
    # A1 precision 0.80 in every seed; A2 = A1 + 2, 3, 4 points (mean 3, sd 1): the interval is
    # 3 ± t(0.975, 2) · 1 / sqrt(3) = 3 ± 2.484; A3 = A1 − 2, 3, 4 points; A4 = A1 ± 1 point.
    a1 = [(0.70, 0.80)] * 3
    return write_seeds(tmp_path, {
        "a1-genie": a1,
        "a2-su": [(0.70, 0.82), (0.70, 0.83), (0.70, 0.84)],
        "a3-gd": [(0.70, 0.78), (0.70, 0.77), (0.70, 0.76)],
        "a4-su-gd": [(0.71, 0.81), (0.69, 0.79), (0.70, 0.80)],
        "a5-vita": a1,
    })


def test_paired_interval_and_readings(three_seeds):
    rc, out, err = run(three_seeds)
    assert rc == 0, err
    half = 4.303 / math.sqrt(3)
    assert f"| +3.0 | [{3 - half:+.1f}, {3 + half:+.1f}] | holds |" in claim_row(out, "A2 > A1 in precision")
    assert f"| -3.0 | [{-3 - half:+.1f}, {-3 + half:+.1f}] | does not hold |" in claim_row(out, "A3 > A1 in precision")
    assert "| not resolved |" in claim_row(out, "A4 > A1 in IoU")
    # Table III: mean ± sd over seeds of the mean over domains.
    assert "| A2 a2-su | x |  |  | 70.0 ± 0.0 | 83.0 ± 1.0 |" in out


def test_claims_per_domain(three_seeds):
    _, out, _ = run(three_seeds)
    section = out[out.index("## The same claims per test domain"):]
    assert "| claim | test | test-snow |" in section
    half = 4.303 / math.sqrt(3)
    row = claim_row(section, "A2 > A1 in precision")
    assert row.count(f"+3.0 [{3 - half:+.1f}, {3 + half:+.1f}]") == 2


def test_one_seed_has_no_interval(tmp_path):
    dirs = write_seeds(tmp_path, {v: [(0.7, 0.8)] for v in VARIANTS})
    rc, out, err = run(dirs)
    assert rc == 0, err
    assert "| +0.0 | - | not resolved |" in claim_row(out, "A2 > A1 in precision")


def test_missing_variant_is_named(tmp_path, three_seeds):
    missing = Path(three_seeds[1]) / "a3-gd" / "eval" / "report.json"
    missing.unlink()
    rc, _, err = run(three_seeds)
    assert rc != 0
    assert str(missing) in err and "every seed needs all five variants" in err
