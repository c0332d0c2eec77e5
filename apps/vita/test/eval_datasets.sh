#!/usr/bin/env bash
# End to end: the Table II report of `vita eval` over several datasets at once.
#   eval_datasets.sh VITA WORK
# A GOOSE tree in the published layout (goose_label_mapping.csv, images/<split>/<scenario>/…_vis.png,
# labels/<split>/<scenario>/…_labelids.png), a Campus-style folder, and Cityscapes, ACDC (four
# conditions, pooled) and ORFD trees in their layouts are written by Python (stdlib: zlib PNGs),
# with the expected image, labelled and positive pixel counts. `vita corrupt` writes a
# corrupted copy of GOOSE's val images to disk; one `vita eval` then evaluates GOOSE val with the
# on-the-fly corruptions, GOOSE val again with that copy read back (corrupt=DIR), and the others,
# with a micro model trained for a few seconds on `vita synth` data. Asserted: the domains and their
# image counts; every domain's and every corruption pair's pixel counts against the fixture's
# labels; metrics in [0, 1] and IoU = tp / (tp + fp + fn); the -C domain the mean of its pairs; the
# on-disk copy gives the same numbers as the on-the-fly mode (the seeding is per image and
# corruption); the model hash equals sha256sum's; version, seed, threshold rule and dataset roots
# recorded; the files of the report exist. Then broken arguments fail with messages naming what is
# wrong.
set -euo pipefail
vita=$1
work=$2
rm -rf "$work"
mkdir -p "$work"

python3 - "$work" <<'PY'
import json, os, struct, sys, zlib

work = sys.argv[1]

def png(path, width, height, rows, channels):
    """An 8-bit PNG (gray or RGB) from a list of byte rows."""
    os.makedirs(os.path.dirname(path), exist_ok=True)
    def chunk(kind, data):
        c = kind + data
        return struct.pack(">I", len(data)) + c + struct.pack(">I", zlib.crc32(c) & 0xFFFFFFFF)
    raw = b"".join(b"\x00" + bytes(r) for r in rows)
    colour = {1: 0, 3: 2}[channels]
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, colour, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))

state = [12345]
def rand(n):
    state[0] = (state[0] * 1103515245 + 12345) % 2**31
    return state[0] % n

S = 64
# GOOSE ids of goose_label_mapping.csv (a subset); the shipped remap decides them by name.
classes = {"undefined": 0, "asphalt": 23, "tree_trunk": 28, "low_grass": 50, "sky": 53}
value = {"undefined": 255, "asphalt": 1, "tree_trunk": 0, "low_grass": 1, "sky": 0}
tint = {"undefined": (0, 0, 0), "asphalt": (90, 90, 95), "tree_trunk": (80, 50, 30), "low_grass": (60, 150, 40),
        "sky": (150, 190, 240)}
by_id = {v: k for k, v in classes.items()}

def scene(k):
    """Label ids and RGB rows of image k: sky, trees, then ground split into asphalt and grass."""
    horizon, split = 18 + 3 * k, 20 + 5 * k
    ids, rgb = [], []
    for r in range(S):
        row_ids, row_rgb = [], []
        for c in range(S):
            if r < horizon:
                name = "sky"
            elif r < horizon + 10:
                name = "tree_trunk" if (c // 8) % 2 else "sky"
            elif r >= S - 3:
                name = "undefined"
            else:
                name = "asphalt" if c < split else "low_grass"
            row_ids.append(classes[name])
            row_rgb.extend(min(255, t + rand(25)) for t in tint[name])
        ids.append(row_ids)
        rgb.append(row_rgb)
    return ids, rgb

expected = {}
goose = os.path.join(work, "goose")
os.makedirs(goose)
with open(os.path.join(goose, "goose_label_mapping.csv"), "w") as f:
    f.write("class_name,label_key,has_instance,hex\n")
    for name, i in classes.items():
        f.write(f"{name},{i},0,#000000\n")
k = 0
labelled = positive = images = 0
for split, scenarios in (("val", {"2022-07-22_flight": 3, "2023-01-20_aying": 2}), ("train", {"2022-08-01_park": 1})):
    for scenario, n in scenarios.items():
        for i in range(n):
            prefix = f"{scenario}__{i:04d}_1658{k:05d}"
            ids, rgb = scene(k)
            k += 1
            png(os.path.join(goose, "images", split, scenario, prefix + "_windshield_vis.png"), S, S, rgb, 3)
            png(os.path.join(goose, "labels", split, scenario, prefix + "_labelids.png"), S, S, ids, 1)
            if split == "val":
                images += 1
                values = [value[by_id[v]] for row in ids for v in row]
                labelled += sum(v != 255 for v in values)
                positive += sum(v == 1 for v in values)
expected["goose-val"] = {"images": images, "labelled": labelled, "positive": positive}

campus = os.path.join(work, "campus")
labelled = positive = 0
for i in range(3):
    ids, rgb = scene(i + 1)
    label = [[255 if value[by_id[v]] == 1 else 0 for v in row] for row in ids]  # binary_0_255: no ignore
    png(os.path.join(campus, "images", f"frame{i}.png"), S, S, rgb, 3)
    png(os.path.join(campus, "labels", f"frame{i}.png"), S, S, label, 1)
    labelled += S * S
    positive += sum(v == 255 for row in label for v in row)
expected["campus"] = {"images": 3, "labelled": labelled, "positive": positive}

# Cityscapes and ACDC: labelIds, road (7) positive, void (0-6) ignored, other ids negative.
city_id = {"undefined": 0, "asphalt": 7, "tree_trunk": 21, "low_grass": 22, "sky": 23}
city_value = lambda i: 1 if i == 7 else 255 if i <= 6 else 0
def labelled_positive(ids):
    values = [city_value(v) for row in ids for v in row]
    return sum(v != 255 for v in values), sum(v == 1 for v in values)
n = labelled = positive = 0
for city, count in (("bonn", 2), ("ulm", 1)):
    for i in range(count):
        ids, rgb = scene(n)
        ids = [[city_id[by_id[v]] for v in row] for row in ids]
        stem = f"{city}_{i:06d}_000019"
        png(os.path.join(work, "cityscapes", "leftImg8bit", "val", city, stem + "_leftImg8bit.png"), S, S, rgb, 3)
        png(os.path.join(work, "cityscapes", "gtFine", "val", city, stem + "_gtFine_labelIds.png"), S, S, ids, 1)
        a, b = labelled_positive(ids)
        n, labelled, positive = n + 1, labelled + a, positive + b
expected["cityscapes-val"] = {"images": n, "labelled": labelled, "positive": positive}
n = labelled = positive = 0
for c, condition in enumerate(("fog", "night", "rain", "snow")):
    ids, rgb = scene(c + 2)
    ids = [[city_id[by_id[v]] for v in row] for row in ids]
    stem = f"GOPR04{c}0_frame_000{c}00"
    png(os.path.join(work, "acdc", "rgb_anon", condition, "val", f"GOPR04{c}0", stem + "_rgb_anon.png"), S, S, rgb, 3)
    png(os.path.join(work, "acdc", "gt", condition, "val", f"GOPR04{c}0", stem + "_gt_labelIds.png"), S, S, ids, 1)
    a, b = labelled_positive(ids)
    n, labelled, positive = n + 1, labelled + a, positive + b
expected["acdc-val"] = {"images": n, "labelled": labelled, "positive": positive}
# ORFD: colour masks, traversable where blue > 200 (no ignore).
n = positive = 0
for i in range(2):
    ids, rgb = scene(i)
    mask = [[(0, 0, 255) if value[by_id[v]] == 1 else (255, 0, 0) for v in row] for row in ids]  # RGB order
    name = f"16235{i}8421"
    png(os.path.join(work, "orfd", "testing", "y0613_1242", "image_data", name + ".png"), S, S, rgb, 3)
    png(os.path.join(work, "orfd", "testing", "y0613_1242", "gt_image", name + "_fillcolor.png"), S, S,
        [[x for px in row for x in px] for row in mask], 3)
    n, positive = n + 1, positive + sum(px == (0, 0, 255) for row in mask for px in row)
expected["orfd-testing"] = {"images": n, "labelled": n * S * S, "positive": positive}
json.dump(expected, open(os.path.join(work, "expected.json"), "w"))
PY

# A micro model trained for a few seconds on a tiny synthetic dataset: untrained, T stays below τ
# everywhere and the counts at τ would be trivially equal across domains and corruptions.
"$vita" synth --out "$work/synth" --scenes 8 --size 64 --seed 2 --split-fractions 0.5,0.25,0.25,0 --contact-sheet 0 > /dev/null
{ cat "$(dirname "${BASH_SOURCE[0]}")/micro-model.yaml"; echo 'train: {epochs: 20, batch_size: 2, log_every: 100, seed: 5, warmup_steps: 1, lr: {encoder: 1.0e-2, decoder: 1.0e-2, geometric: 1.0e-2}}'; } > "$work/micro.yaml"
"$vita" train --config a5-vita-cpu --config "$work/micro.yaml" --data "$work/synth" --out "$work/run" --threads 1 \
  --workers 1 > /dev/null
model=$work/run/best.pt
"$vita" corrupt --in "$work/goose/images/val" --out "$work/goose-val-c" --types gaussian_noise,contrast \
  --severities 1,3 --seed 9 --threads 1 > /dev/null

"$vita" eval --model "$model" --out "$work/report" --threads 1 --workers 1 --panels 1 \
  --dataset "goose:$work/goose,corrupt=yes" \
  --dataset "goose:$work/goose,name=goose-val-disk,corrupt=$work/goose-val-c" \
  --dataset "folder:$work/campus,name=campus" --dataset "cityscapes:$work/cityscapes" \
  --dataset "acdc:$work/acdc" --dataset "orfd:$work/orfd" \
  --corruptions gaussian_noise,contrast --severities 1,3 --seed 9 > "$work/eval.log"

python3 - "$work" "$(sha256sum "$model" | cut -d' ' -f1)" "$("$vita" --version)" <<'PY'
import json, os, sys

work, sha, version = sys.argv[1:4]
r = json.load(open(os.path.join(work, "report", "report.json")))
expected = json.load(open(os.path.join(work, "expected.json")))

assert r["model_sha256"] == sha, (r["model_sha256"], sha)
assert r["vita_version"] == version, r["vita_version"]
assert r["threshold"] == 0.5 and ">=" in r["threshold_rule"], (r["threshold"], r["threshold_rule"])
assert r["seed"] == 9 and r["model_config"]["image_size"] == "64", (r["seed"], r["model_config"])
roots = [(d["kind"], d["root"], d["splits"]) for d in r["datasets"]]
goose, campus = os.path.realpath(os.path.join(work, "goose")), os.path.realpath(os.path.join(work, "campus"))
real = lambda name: os.path.realpath(os.path.join(work, name))
assert roots == [("goose", goose, ["val"]), ("goose", goose, ["val"]), ("folder", campus, [""]),
                 ("cityscapes", real("cityscapes"), ["val"]), ("acdc", real("acdc"), ["val"]),
                 ("orfd", real("orfd"), ["testing"])], roots
assert r["datasets"][0]["remap"].endswith("goose_traversable.json"), r["datasets"][0]
assert r["corruption_setup"]["corruptions"] == ["gaussian_noise", "contrast"], r["corruption_setup"]
assert r["corruption_setup"]["severities"] == [1, 3], r["corruption_setup"]

domains = r["domains"]
assert set(domains) == {"goose-val", "goose-val-C", "goose-val-disk", "goose-val-disk-C", "campus", "cityscapes-val",
                        "acdc-val", "orfd-testing"}, domains.keys()
fixture = {"goose-val": "goose-val", "goose-val-C": "goose-val", "goose-val-disk": "goose-val",
           "goose-val-disk-C": "goose-val", "campus": "campus", "cityscapes-val": "cityscapes-val",
           "acdc-val": "acdc-val", "orfd-testing": "orfd-testing"}
def check_counts(where, c, want):
    assert c["tp"] + c["fn"] == want["positive"], (where, c, want)
    assert c["tp"] + c["fp"] + c["fn"] + c["tn"] == want["labelled"], (where, c, want)
def check_scores(where, d):
    for k in ("iou", "precision", "recall", "ap"):
        assert 0 <= d[k] <= 1, (where, k, d[k])
for name, d in domains.items():
    want = expected[fixture[name]]
    assert d["images"] == want["images"], (name, d["images"], want)
    check_scores(name, d)
    check_scores(name + " P", d["semantic_only"])
    if "counts" in d:
        c = d["counts"]
        check_counts(name, c, want)
        assert abs(d["iou"] - c["tp"] / max(1, c["tp"] + c["fp"] + c["fn"])) < 1e-12, name

# Every corruption pair: the labels are the fixture's, the scores in range; the -C domain their mean.
for name in ("goose-val", "goose-val-disk"):
    pairs = r["corruptions"][name]
    assert set(pairs) == {"gaussian_noise", "contrast"} and all(set(p) == {"1", "3"} for p in pairs.values()), pairs
    cells = [pairs[c][k] for c in pairs for k in ("1", "3")]
    for cell in cells:
        check_counts(name, cell["counts"], expected["goose-val"])
        check_scores(name, cell)
    c = domains[name + "-C"]
    assert c["pairs"] == 4
    for k in ("iou", "precision", "recall", "ap"):
        assert abs(c[k] - sum(cell[k] for cell in cells) / 4) < 1e-12, (name, k)
        for corruption, cell in c["per_corruption"].items():
            assert abs(cell[k] - (pairs[corruption]["1"][k] + pairs[corruption]["3"][k]) / 2) < 1e-12, (name, k)
assert domains["goose-val-C"]["corrupted_from"] == "on the fly"
assert domains["goose-val-disk-C"]["corrupted_from"] == os.path.join(work, "goose-val-c")
# The on-disk copy of vita corrupt and the on-the-fly corruptions are the same images: same numbers.
assert r["corruptions"]["goose-val"] == r["corruptions"]["goose-val-disk"], (r["corruptions"]["goose-val"],
                                                                           r["corruptions"]["goose-val-disk"])
# The model predicts traversable pixels on the fixture (else the count checks above say little) ...
assert domains["goose-val"]["counts"]["tp"] > 0 and domains["campus"]["counts"]["tp"] > 0, domains
# ... and the corrupted images reach the model: some pair differs from the clean domain.
clean = domains["goose-val"]
assert any(cell["counts"] != clean["counts"] or cell["ap"] != clean["ap"]
           for p in r["corruptions"]["goose-val"].values() for cell in p.values()), r["corruptions"]["goose-val"]

report = os.path.join(work, "report")
md = open(os.path.join(report, "report.md")).read()
assert "## Table II layout" in md and ("| goose-val | goose-val-C | goose-val-disk | goose-val-disk-C | campus | "
                                      "cityscapes-val | acdc-val | orfd-testing |") in md, md
assert sha in md and "per corruption" in md, md
for f in ("pr_curves.png", "corruption_severity.png", "corruptions.md"):
    assert os.path.getsize(os.path.join(report, f)) > 0, f
panels = os.listdir(os.path.join(report, "panels"))
for prefix in ("goose-val_", "goose-val-disk_", "campus_", "cityscapes-val_", "acdc-val_", "orfd-testing_"):
    assert sum(p.startswith(prefix) for p in panels) == 1, (prefix, panels)
print("report ok:", {k: round(v["iou"], 3) for k, v in domains.items()})
PY

# Broken arguments: a clear message naming the argument or file.
fails() {  # fails <expected text> <eval arguments…>
  local want=$1
  shift
  if "$vita" eval --model "$model" --out "$work/broken" --threads 1 --workers 1 --panels 0 "$@" \
       > /dev/null 2> "$work/err.log"; then
    echo "expected a failure: $*" >&2
    exit 1
  fi
  grep -qF -- "$want" "$work/err.log" || { echo "expected '$want' in:" >&2; cat "$work/err.log" >&2; exit 1; }
}
fails "the kind 'gose' is not one of" --dataset "gose:$work/goose"
fails "the key 'remapp' is not one of" --dataset "goose:$work/goose,remapp=x.json"
fails "is not a folder" --dataset "goose:$work/nowhere"
fails "neither 'yes' (on the fly) nor a folder" --dataset "goose:$work/goose,corrupt=$work/nowhere"
fails "two domains are named 'goose-val'" --dataset "goose:$work/goose" --dataset "goose:$work/goose"
fails "give --data DIR or one or more --dataset" --corruptions contrast
rm "$work/goose-val-c/contrast/3/2023-01-20_aying/2023-01-20_aying__0001_165800004_windshield_vis.png"
fails "contrast/3/2023-01-20_aying/2023-01-20_aying__0001_165800004_windshield_vis.png" \
  --dataset "goose:$work/goose,corrupt=$work/goose-val-c" --corruptions contrast --severities 3
echo "eval_datasets: ok"
