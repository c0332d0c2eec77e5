"""vita.synth.scene and vita.data: the binding's scene equals the `vita synth` program's files, and
a torch DataLoader batches a synth split read by vita.data."""
import json
import os
import pathlib
import shutil
import subprocess

import numpy as np
import pytest
import torch

import vita

PROGRAM = pathlib.Path(os.environ.get("VITA_PROGRAM", pathlib.Path(vita.__file__).parents[2] / "bin" / "vita"))
needs_program = pytest.mark.skipif(not PROGRAM.exists(), reason=f"the vita program is not built ({PROGRAM})")
needs_data = pytest.mark.skipif(not hasattr(vita, "data"), reason="vita.data needs OpenCV")


@pytest.fixture(scope="module")
def synth_folder(tmp_path_factory):
    root = tmp_path_factory.mktemp("synth")
    subprocess.run([str(PROGRAM), "synth", "--out", str(root), "--scenes", "6", "--size", "40", "--threads", "1",
                    "--seed", "3"], check=True, capture_output=True)
    return root


def test_a_scene_is_deterministic_and_complete():
    a, b = vita.synth.scene(7, biome=vita.synth.biome.park, size=32), vita.synth.scene(7, vita.synth.biome.park, 32)
    assert a["rgb"].shape == (32, 32, 3) and a["rgb"].dtype == np.uint8 and a["normal"].shape == (32, 32, 3)
    assert all(np.array_equal(a[k], b[k], equal_nan=k != "rgb") for k in ("rgb", "depth", "teacher_inverse_depth"))
    assert not np.array_equal(a["rgb"], vita.synth.scene(8, vita.synth.biome.park, 32)["rgb"])
    assert set(a["annotators"]) == {"conservative", "neutral", "liberal"}
    assert set(np.unique(a["traversable"])) <= {0, 1}
    with pytest.raises(vita.ArgumentError, match="size"):
        vita.synth.scene(1, size=0)


@needs_program
@needs_data
def test_the_scene_equals_the_vita_synth_programs_files(synth_folder):
    manifest = json.loads((synth_folder / "manifest.json").read_text())
    first = next(s for s in manifest["scenes"] if s["split"] == "train")
    scene = vita.synth.scene(first["seed"], biome=getattr(vita.synth.biome, first["biome"]), size=40)
    sample = vita.data.open("synth", synth_folder, "train")[0]
    assert sample["id"] == "train/" + first["id"]
    assert np.array_equal(sample["image"], scene["rgb"])
    assert np.array_equal(np.load(synth_folder / "train" / "truth" / "depth" / (first["id"] + ".npy")), scene["depth"])


@needs_program
@needs_data
def test_a_dataloader_batches_a_synth_split(synth_folder):
    dataset = vita.data.open("synth", synth_folder, "train", label=vita.data.synth_label.eval)
    assert len(dataset) >= 2 and dataset.depth_kind == vita.geometry.depth_kind.inverse_depth
    batch = next(iter(torch.utils.data.DataLoader(dataset, batch_size=2, shuffle=False)))
    assert batch["image"].shape == (2, 40, 40, 3) and batch["label"].dtype == torch.uint8
    assert batch["depth"].shape == (2, 40, 40) and batch["id"] == [dataset[0]["id"], dataset[1]["id"]]
    assert dataset[-1]["id"] == dataset[len(dataset) - 1]["id"]
    with pytest.raises(IndexError):
        dataset[len(dataset)]


@needs_program
@needs_data
def test_a_missing_file_is_an_os_error_naming_it(synth_folder, tmp_path):
    root = tmp_path / "copy"
    shutil.copytree(synth_folder, root)
    dataset = vita.data.open("synth", root, "train")
    image = pathlib.Path(dataset.files(0)["image"])
    image.unlink()
    with pytest.raises(vita.IoError) as e:
        dataset[0]
    assert isinstance(e.value, OSError) and image.name in str(e.value)
    with pytest.raises(vita.ArgumentError, match="manifest"):
        vita.data.open("synth", tmp_path / "missing", "train")
    with pytest.raises(ValueError, match="argument 'kind'"):
        vita.data.open("kitti", tmp_path, "train")
