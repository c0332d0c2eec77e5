"""vita.nn.ViTA: presets, model files (save/load round trip, the file's keys), inference to the
five maps, and fine-tuning through forward() and parameters() in a PyTorch loop."""
import numpy as np
import pytest
import torch

import vita


@pytest.fixture(scope="module")
def model():
    return vita.ViTA.from_config("a5-vita-cpu", seed=1)  # SAM2 Hiera-T at 256, random weights


def image(h=48, w=64):
    return torch.from_numpy(vita.synth.scene(2, size=max(h, w))["rgb"][:h, :w].copy())


def test_inference_gives_the_five_maps(model):
    assert repr(model) == "vita.nn.ViTA('a5-vita-cpu', image_size=256)"
    maps = model.infer(image())
    assert set(maps) == {"P", "uncertainty", "C", "R_slope", "R_elev", "T"}
    for name, m in maps.items():
        assert m.shape == (1, 48, 64) and torch.isfinite(m).all(), name
    assert 0 <= maps["T"].min() and maps["T"].max() <= 1
    torch.testing.assert_close(maps["T"], maps["C"] * maps["P"] * (1 - (maps["R_slope"] + maps["R_elev"]) / 2))


def test_a_model_file_round_trips_with_the_state_dict_keys(model, tmp_path):
    path = tmp_path / "model.pt"
    model.save(str(path))
    loaded = vita.ViTA.load(str(path))
    a, b = model.state_dict(), loaded.state_dict()
    assert list(a) == list(b) and all(torch.equal(a[k], b[k]) for k in a)
    assert torch.equal(model.infer(image())["T"], loaded.infer(image())["T"])
    assert "image_encoder.trunk.patch_embed.proj.weight" in a and "semantic_tokens.weight" in a


def test_fine_tuning_in_a_pytorch_loop_changes_the_model(tmp_path):
    model = vita.ViTA.from_config("a2-su-cpu", seed=2)
    before = model.infer(image())["P"]
    parameters = model.parameters()
    weight = model.state_dict()["semantic_tokens.weight"]
    assert any(weight.data_ptr() == p.data_ptr() for p in parameters)  # the state dict shares the model's memory
    optimiser = torch.optim.SGD(parameters, lr=1.0)
    model.train()
    x = torch.randn(1, 3, 256, 256)
    target = torch.ones(1, 64, 64)
    loss = vita.strategy.wta()(vita.loss.pdt(), model.forward(x)["semantic_logits"], target)
    loss.backward()
    assert sum(float(p.grad.abs().sum()) for p in parameters if p.grad is not None) > 0
    optimiser.step()
    model.eval()
    assert not torch.equal(before, model.infer(image())["P"])


def test_model_errors(model, tmp_path):
    with pytest.raises(vita.IoError):
        vita.ViTA.load(str(tmp_path / "missing.pt"))
    with pytest.raises(vita.ArgumentError, match="preset"):
        vita.ViTA.from_config("a9")
    with pytest.raises(vita.ShapeError, match="'image'"):
        model.infer(torch.zeros(32, 32, 3))
