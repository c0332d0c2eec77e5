"""The Python module gives the C++ results: tests/python/reference.cpp (vita_python_reference)
calls the same templates from C++ on the same inputs; losses, gradients and strategies on the
torch backend must agree to the last bit, and the post-processing's fused and generic paths too."""
import os
import pathlib
import subprocess

import numpy as np
import pytest
import torch

import vita

PROGRAM = pathlib.Path(os.environ.get("VITA_REFERENCE",
                                      pathlib.Path(vita.__file__).parents[2] / "bin" / "vita_python_reference"))
pytestmark = pytest.mark.skipif(not PROGRAM.exists(), reason=f"vita_python_reference is not built ({PROGRAM})")
STRATEGIES = {"independent": vita.strategy.independent(), "wta": vita.strategy.wta(),
              "relaxed_wta": vita.strategy.relaxed_wta(), "amcl": vita.strategy.amcl()}


@pytest.fixture(scope="module")
def cxx(tmp_path_factory):
    """The inputs, and the C++ program's outputs on them."""
    root = tmp_path_factory.mktemp("reference")
    generator = torch.Generator().manual_seed(11)
    inputs = {"logits": torch.randn(2, 3, 9, 7, generator=generator, dtype=torch.float64) * 2,
              "target": (torch.rand(2, 9, 7, generator=generator) > 0.4).double(),
              "semantic": torch.randn(2, 3, 16, 12, generator=generator) * 3,
              "geometric": torch.randn(2, 2, 16, 12, generator=generator) * 3}
    inputs["target"][0, 0, :3] = 255
    for name, x in inputs.items():
        np.save(root / f"{name}.npy", x.numpy())
    subprocess.run([str(PROGRAM), str(root), str(root)], check=True, capture_output=True)
    return inputs, {p.stem: torch.from_numpy(np.load(p)) for p in root.glob("*.npy") if p.stem not in inputs}


def test_pdt_values_and_gradients_equal_the_cpp_results(cxx):
    inputs, out = cxx
    x, y = inputs["logits"], inputs["target"]
    pdt = vita.loss.pdt()
    assert torch.equal(pdt.per_image(x, y), out["pdt_per_image"])
    assert torch.equal(pdt.value_and_grad(x, y)[1], out["pdt_grad"])
    z = x.clone().requires_grad_(True)
    pdt.per_image(z, y).sum().backward()
    assert torch.equal(z.grad, out["pdt_autograd"])


@pytest.mark.parametrize("name", STRATEGIES)
def test_strategies_equal_the_cpp_results(cxx, name):
    inputs, out = cxx
    value, grad = STRATEGIES[name].value_and_grad(vita.loss.pdt(), inputs["logits"], inputs["target"])
    assert torch.equal(value.reshape(1), out[f"{name}_value"])
    assert torch.equal(grad, out[f"{name}_grad"])


def test_postprocess_equals_the_cpp_results_on_each_path(cxx):
    inputs, out = cxx
    fused = vita.postprocess(inputs["semantic"], inputs["geometric"])
    generic = vita.postprocess(inputs["semantic"], inputs["geometric"], allow_fused=False)
    assert (fused.path, generic.path) == ("fused", "generic")
    assert torch.equal(fused.traversability, out["fused_T"])
    assert torch.equal(generic.traversability, out["generic_T"])
