"""vita.loss: values against the formulas' definitions, gradients (autograd and analytic) against
gradcheck in float64, keyword defaults from C++, reprs and errors."""
import pytest
import torch

import vita

LOSSES = [vita.loss.focal(), vita.loss.bce(), vita.loss.tversky(alpha_fp=3.0, alpha_fn=0.3),
          vita.loss.smooth_l1(beta=0.5), vita.loss.pdt(), vita.loss.sam2_mask()]


def k_of(loss):
    return len(loss.perspectives) if isinstance(loss, vita.loss.pdt) else 3


def test_focal_matches_torchvisions_definition(inputs):
    x, y = inputs(k=1)
    x, y = x[:, 0], y
    loss = vita.loss.focal(alpha=0.3, gamma=1.5)
    p = torch.sigmoid(x)
    ce = torch.nn.functional.binary_cross_entropy_with_logits(x, y, reduction="none")
    p_t = p * y + (1 - p) * (1 - y)
    expected = ((0.3 * y + 0.7 * (1 - y)) * ce * (1 - p_t) ** 1.5).mean(dim=(1, 2))
    torch.testing.assert_close(loss.per_image(x, y), expected, rtol=1e-12, atol=1e-12)
    torch.testing.assert_close(loss(x, y), expected.mean(), rtol=1e-12, atol=1e-12)
    torch.testing.assert_close(loss(x, y, reduction=vita.loss.reduction.sum), expected.sum(), rtol=1e-12, atol=1e-12)


def test_tversky_at_one_half_is_dice(inputs):
    x, y = inputs(k=1)
    x = x[:, 0]
    p = torch.sigmoid(x)
    tp = (p * y).sum(dim=(1, 2))
    dice = 1 - (2 * tp + 2e-6) / (p.sum(dim=(1, 2)) + y.sum(dim=(1, 2)) + 2e-6)
    torch.testing.assert_close(vita.loss.tversky().per_image(x, y), dice, rtol=1e-12, atol=1e-12)


def test_pdt_is_the_sum_of_its_perspectives_focal_and_tversky_terms(inputs):
    x, y = inputs()
    pdt = vita.loss.pdt()
    per_image = pdt.per_image(x, y)
    assert per_image.shape == (2, 3)
    for k, p in enumerate(pdt.perspectives):
        focal = vita.loss.focal(alpha=p.focal_alpha, gamma=p.focal_gamma).per_image(x[:, k], y)
        tversky = vita.loss.tversky(alpha_fp=p.alpha_fp, alpha_fn=p.alpha_fn, eps=pdt.tversky_eps).per_image(x[:, k], y)
        torch.testing.assert_close(per_image[:, k], p.focal_weight * focal + p.tversky_weight * tversky,
                                   rtol=0, atol=0)


def test_defaults_are_the_papers():
    pdt = vita.loss.pdt()
    assert [(p.focal_alpha, p.focal_gamma, p.alpha_fp, p.alpha_fn) for p in pdt.perspectives] == [
        (0.2, 2.0, 3.0, 0.3), (0.5, 2.0, 1.0, 1.0), (0.8, 2.0, 0.3, 3.0)]
    assert pdt.tversky_eps == 1e-6
    assert [p.focal_alpha for p in vita.loss.pdt.gamma_as_focusing().perspectives] == [-1.0, -1.0, -1.0]
    assert vita.loss.focal().alpha == 0.25 and vita.loss.focal().gamma == 2.0
    assert vita.loss.sam2_mask().perspectives[0].focal_weight == 20.0


def test_keyword_arguments_reprs_and_equality():
    f = vita.loss.focal(gamma=1.0)
    assert (f.alpha, f.gamma) == (0.25, 1.0)
    assert repr(f) == "vita.loss.focal(alpha=0.25, gamma=1.0)"
    assert f == vita.loss.focal(alpha=0.25, gamma=1.0) and f != vita.loss.focal()
    f.alpha = 0.5
    assert repr(f) == "vita.loss.focal(alpha=0.5, gamma=1.0)"
    assert eval(repr(vita.loss.pdt()), {"vita": vita}) == vita.loss.pdt()  # noqa: S307


def test_docstrings_carry_the_equation_and_the_parameters():
    doc = vita.loss.pdt.__doc__
    assert "\\mathcal L_{bk}" in doc and "Sec. IV-B" in doc
    assert "alpha_fp: float = 0.5" in vita.loss.tversky.__init__.__doc__
    assert "-\\alpha_t" in vita.loss.focal.__doc__


@pytest.mark.parametrize("loss", LOSSES, ids=repr)
def test_autograd_gradient_passes_gradcheck_in_float64(loss, inputs):
    x, y = inputs(b=2, k=k_of(loss), h=3, w=4)
    x.requires_grad_(True)
    assert torch.autograd.gradcheck(lambda z: loss.per_image(z, y), (x,), eps=1e-6, atol=1e-7)


@pytest.mark.parametrize("loss", LOSSES, ids=repr)
def test_analytic_gradient_equals_autograd(loss, inputs):
    x, y = inputs(b=2, k=k_of(loss), h=3, w=4)
    x.requires_grad_(True)
    value, grad = loss.value_and_grad(x.detach(), y)
    per_image = loss.per_image(x, y)
    torch.testing.assert_close(value, per_image.detach(), rtol=1e-12, atol=1e-12)
    (autograd,) = torch.autograd.grad(per_image.sum(), x)
    torch.testing.assert_close(grad, autograd, rtol=1e-9, atol=1e-12)


def test_float32_and_the_ignore_label_and_the_validity_mask(inputs):
    x, y = inputs(dtype=torch.float32)
    y[:, 0, :] = 255
    valid = torch.ones_like(y)
    valid[:, 1, :] = 0
    loss = vita.loss.pdt()
    full = loss.per_image(x, y, valid)
    assert full.dtype == torch.float32
    cut = loss.per_image(x[:, :, 2:], y[:, 2:])
    torch.testing.assert_close(full, cut, rtol=1e-5, atol=1e-6)


def test_ssi_depth_is_invariant_to_scale_and_shift(inputs):
    pred, _ = inputs(k=1)
    pred = pred[:, 0]
    teacher = 3.0 * pred + 1.5
    assert vita.loss.ssi_depth().per_image(pred, teacher).abs().max() < 1e-10
    assert vita.loss.ssi_depth().per_image(pred, teacher.flip(-1)).min() > 1e-3


def test_bad_input_raises_the_vita_error_tree(inputs):
    x, y = inputs()
    with pytest.raises(vita.ShapeError, match="argument 'logits' has shape \\(2, 2, 6, 5\\)") as e:
        vita.loss.pdt()(x[:, :2], y)
    assert isinstance(e.value, ValueError) and isinstance(e.value, vita.Error)
    with pytest.raises(vita.ArgumentError, match="argument 'gamma' is -1"):
        vita.loss.focal(gamma=-1.0)(x, y)
    x[0, 0, 0, 0] = float("nan")
    with pytest.raises(vita.ArgumentError, match="NaN"):
        vita.loss.pdt()(x, y)
    x, y = inputs()
    with pytest.raises(vita.ShapeError, match="argument 'target' has shape \\(2, 3, 5\\)"):
        vita.loss.focal()(x, y[:, :3])
    with pytest.raises(TypeError):
        vita.loss.focal()(x.numpy(), y)
