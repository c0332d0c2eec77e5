"""examples/python/ run to completion on small inputs."""
import pathlib
import subprocess
import sys

import numpy as np

import vita

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python"


def run(*args):
    env = {"PYTHONPATH": str(pathlib.Path(vita.__file__).parents[1]), "OMP_NUM_THREADS": "1"}
    return subprocess.run([sys.executable, *map(str, args)], check=True, capture_output=True, text=True, env=env).stdout


def test_the_training_example_decreases_its_loss():
    out = run(EXAMPLES / "train_pdt.py", "--steps", "12", "--scenes", "2", "--size", "32")
    first, last = map(float, out.splitlines()[-1].split(";")[0].split()[1::2])
    assert last < first and "path 'fused'" in out


def test_the_pseudo_label_folder_example_labels_and_skips(tmp_path):
    depth, masks, out = tmp_path / "depth", tmp_path / "masks", tmp_path / "out"
    depth.mkdir()
    masks.mkdir()
    for i in range(3):
        s = vita.synth.scene(i, size=48)
        np.save(depth / f"{i}.npy", s["depth"])
        np.save(masks / f"{i}.npy", s["traversable"] if i else np.zeros_like(s["traversable"]))
    log = run(EXAMPLES / "pseudo_labels_folder.py", depth, masks, out, "--depth-kind", "depth", "--threads", "2")
    assert "2 labelled, 1 skipped" in log
    assert sorted(p.name for p in out.iterdir()) == [f"{i}_{n}.npy" for i in (1, 2) for n in ("elevation", "slope", "valid")]
