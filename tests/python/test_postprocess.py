"""vita.postprocess, vita.uncertainty and vita.fusion: which path runs, the paths' agreement, a
fusion policy written in Python, and the formulas' limits."""
import pytest
import torch

import vita

FUSIONS = [vita.fusion.conservative_product(), vita.fusion.min_of_factors(), vita.fusion.semantic_only(),
           vita.fusion.weighted_geometric_mean(slope_weight=1.0)]
MEASURES = [vita.uncertainty.variance(), vita.uncertainty.stddev(), vita.uncertainty.entropy()]


def logits(dtype, batch=(2,), k=3, h=7, w=9):
    generator = torch.Generator().manual_seed(5)
    sem = torch.randn(*batch, k, h, w, generator=generator, dtype=dtype) * 3
    geo = torch.randn(*batch, 2, h, w, generator=generator, dtype=dtype) * 3
    return sem, geo


@pytest.mark.parametrize("fusion", FUSIONS, ids=repr)
@pytest.mark.parametrize("measure", MEASURES, ids=repr)
@pytest.mark.parametrize("dtype", [torch.float32, torch.float64])
def test_the_fused_and_generic_paths_agree(fusion, measure, dtype):
    sem, geo = logits(dtype)
    fused = vita.postprocess(sem, geo, measure=measure, fusion=fusion, alpha=0.6)
    generic = vita.postprocess(sem, geo, measure=measure, fusion=fusion, alpha=0.6, allow_fused=False)
    assert (fused.path, generic.path) == ("fused", "generic")
    tolerance = dict(rtol=1e-5, atol=1e-6) if dtype == torch.float32 else dict(rtol=1e-12, atol=1e-13)
    for name in ("probability", "uncertainty", "confidence", "r_slope", "r_elev", "traversability"):
        a, b = getattr(fused, name), getattr(generic, name)
        assert a.shape == (2, 7, 9) and a.dtype == dtype
        torch.testing.assert_close(a, b, **tolerance)


def test_the_paper_configuration_from_its_parts():
    sem, geo = logits(torch.float64, batch=())
    r = vita.postprocess(sem, geo)
    mean, var = vita.uncertainty.moments(sem)
    confidence = vita.uncertainty.confidence(alpha=0.7)(vita.uncertainty.per_image_max(eps=1e-6)(var))
    risk = torch.sigmoid(geo)
    t = vita.fusion.conservative_product()(confidence, mean, risk[0], risk[1])
    torch.testing.assert_close(r.traversability, t, rtol=1e-12, atol=1e-14)
    torch.testing.assert_close(r.probability, torch.sigmoid(sem).mean(dim=0), rtol=1e-12, atol=1e-14)
    torch.testing.assert_close(r.confidence.min(), 1 - 0.7 * var.max() / (var.max() + 1e-6))
    p, c, s, e, t2 = r  # unpacks as P, C, R_slope, R_elev, T
    assert t2 is not None and torch.equal(t2, r.traversability) and torch.equal(s, risk[0])


def test_which_path_runs():
    sem, geo = logits(torch.float32)
    assert vita.postprocess(sem, geo).path == "fused"
    assert vita.postprocess(sem.requires_grad_(), geo).path == "generic"  # autograd
    sem, geo = logits(torch.float32)
    assert vita.postprocess(sem.transpose(-1, -2), geo.transpose(-1, -2)).path == "generic"  # not contiguous
    assert vita.postprocess(sem, geo, fusion=lambda c, p, s, e: c * p).path == "generic"  # a Python policy
    assert vita.postprocess(sem.double(), geo).path == "generic"  # mixed dtypes


def test_the_generic_path_carries_autograd():
    sem, geo = logits(torch.float64, h=4, w=3)
    sem.requires_grad_(True)
    geo.requires_grad_(True)
    assert torch.autograd.gradcheck(lambda s, g: vita.postprocess(s, g).traversability, (sem, geo), eps=1e-6,
                                    atol=1e-7)


def test_a_fusion_policy_written_in_python_runs_on_the_generic_path():
    sem, geo = logits(torch.float64)
    calls = []

    def product(confidence, p, r_slope, r_elev):
        calls.append(confidence.shape)
        return confidence * p * (1 - torch.maximum(r_slope, r_elev))

    mine = vita.postprocess(sem, geo, fusion=product)
    assert calls == [(2, 7, 9)] and mine.path == "generic"
    risk = torch.sigmoid(geo)
    torch.testing.assert_close(mine.traversability,
                               mine.confidence * mine.probability * (1 - torch.maximum(risk[:, 0], risk[:, 1])))
    with pytest.raises(ZeroDivisionError):
        vita.postprocess(sem, geo, fusion=lambda *maps: 1 / 0)
    with pytest.raises(TypeError, match="argument 'fusion'"):
        vita.postprocess(sem, geo, fusion=3)


def test_fusion_limits():
    ones, zeros = torch.ones(4, 4), torch.zeros(4, 4)
    half = ones / 2
    torch.testing.assert_close(vita.fusion.conservative_product()(ones, half, zeros, ones), half * 0.5)
    torch.testing.assert_close(vita.fusion.min_of_factors()(ones, half, zeros, half), half)
    torch.testing.assert_close(vita.fusion.semantic_only()(half, half, ones, ones), half * half)
    with pytest.raises(vita.ArgumentError, match="weight"):
        vita.fusion.weighted_geometric_mean(semantic_weight=-1.0)(ones, half, zeros, zeros)


def test_postprocess_errors():
    sem, geo = logits(torch.float32)
    with pytest.raises(vita.ShapeError, match="'geometric_logits'"):
        vita.postprocess(sem, geo[:, :1])
    with pytest.raises(vita.ShapeError, match="K >= 2"):
        vita.postprocess(sem[:, :1], geo)
    sem[1, 2, 3, 4] = float("inf")
    for allow_fused in (True, False):
        with pytest.raises(vita.ArgumentError, match="'semantic_logits'"):
            vita.postprocess(sem, geo, allow_fused=allow_fused)
    with pytest.raises(vita.ArgumentError, match="'alpha'"):
        vita.postprocess(*logits(torch.float32), alpha=2.0)
