"""vita.strategy: composition with losses as in C++, both gradient paths against gradcheck,
the strategies' limits, the schedules, and a training loop whose loss decreases."""
import pytest
import torch

import vita

STRATEGIES = [vita.strategy.independent(), vita.strategy.wta(), vita.strategy.relaxed_wta(epsilon=0.2),
              vita.strategy.amcl(temperature=0.5)]


@pytest.mark.parametrize("strategy", STRATEGIES, ids=repr)
def test_composition_is_the_strategy_of_the_losses_per_image_values(strategy, inputs):
    x, y = inputs()
    pdt = vita.loss.pdt()
    torch.testing.assert_close(strategy(pdt, x, y), strategy(pdt.per_image(x, y)), rtol=0, atol=0)
    value, per_image, weights = strategy.breakdown(pdt.per_image(x, y))
    torch.testing.assert_close(value, per_image.mean(), rtol=0, atol=0)
    assert weights.shape == (2, 3) and not weights.requires_grad


def test_wta_trains_the_best_hypothesis_and_amcl_spans_wta_and_the_mean(inputs):
    x, y = inputs()
    per_image = vita.loss.pdt().per_image(x, y)
    torch.testing.assert_close(vita.strategy.wta()(per_image), per_image.min(dim=1).values.mean(), rtol=0, atol=1e-15)
    torch.testing.assert_close(vita.strategy.amcl(temperature=0.0)(per_image), vita.strategy.wta()(per_image))
    torch.testing.assert_close(vita.strategy.amcl(temperature=1e9)(per_image), per_image.sum(dim=1).mean() / 3,
                               rtol=1e-7, atol=0)
    torch.testing.assert_close(vita.strategy.independent()(per_image), per_image.sum(dim=1).mean())


# aMCL's weights are a smooth function of the losses under a stop-gradient, so its gradient is not
# the derivative of its value (finite differences see the weights move): see the next test.
@pytest.mark.parametrize("strategy", STRATEGIES[:3], ids=repr)
def test_both_gradient_paths_pass_gradcheck_in_float64(strategy, inputs):
    x, y = inputs(b=2, h=3, w=4)
    x.requires_grad_(True)
    pdt = vita.loss.pdt()
    assert torch.autograd.gradcheck(lambda z: strategy(pdt, z, y), (x,), eps=1e-6, atol=1e-7)
    assert torch.autograd.gradcheck(lambda z: vita.autograd.analytic(strategy, pdt, z, y), (x,), eps=1e-6, atol=1e-7)


def test_amcl_gradient_holds_its_weights_fixed(inputs):
    x, y = inputs()
    x.requires_grad_(True)
    amcl, pdt = vita.strategy.amcl(temperature=0.5), vita.loss.pdt()
    (grad,) = torch.autograd.grad(amcl(pdt, x, y), x)
    _, _, weights = amcl.breakdown(pdt.per_image(x, y))
    (expected,) = torch.autograd.grad((weights * pdt.per_image(x, y)).sum(dim=1).mean(), x)
    torch.testing.assert_close(grad, expected, rtol=1e-12, atol=1e-15)
    assert torch.autograd.gradcheck(lambda z: (weights * pdt.per_image(z, y)).sum(dim=1).mean(), (x,), eps=1e-6,
                                    atol=1e-7)


@pytest.mark.parametrize("strategy", STRATEGIES, ids=repr)
def test_analytic_value_and_gradient_equal_autograds(strategy, inputs):
    x, y = inputs()
    x.requires_grad_(True)
    valid = (torch.arange(5) < 4).to(x.dtype).expand(2, 6, 5).contiguous()
    total = strategy(vita.loss.focal(), x, y, valid)
    (autograd,) = torch.autograd.grad(total, x)
    value, grad = strategy.value_and_grad(vita.loss.focal(), x.detach(), y, valid)
    torch.testing.assert_close(value, total.detach(), rtol=1e-12, atol=1e-12)
    torch.testing.assert_close(grad, autograd, rtol=1e-9, atol=1e-13)


class ScaledFocal:
    """A loss written in Python: strategies call its per_image (and value_and_grad)."""

    def __init__(self, scale):
        self.scale, self.focal = scale, vita.loss.focal()

    def per_image(self, logits, target, valid=None):
        return self.scale * self.focal.per_image(logits, target, valid)

    def value_and_grad(self, logits, target, valid=None):
        value, grad = self.focal.value_and_grad(logits, target, valid)
        return self.scale * value, self.scale * grad


def test_a_python_loss_composes_with_the_cpp_strategies(inputs):
    x, y = inputs()
    wta = vita.strategy.wta()
    torch.testing.assert_close(wta(ScaledFocal(2.0), x, y), 2.0 * wta(vita.loss.focal(), x, y))
    value, grad = wta.value_and_grad(ScaledFocal(2.0), x, y)
    torch.testing.assert_close(grad, 2.0 * wta.value_and_grad(vita.loss.focal(), x, y)[1])
    with pytest.raises(TypeError, match="argument 'loss'"):
        wta(object(), x, y)


def test_schedules_anneal_the_temperature():
    anneal = vita.strategy.schedule.exponential(t0=1.0, rate=0.5, floor=0.1)
    assert [anneal(step) for step in range(5)] == [1.0, 0.5, 0.25, 0.125, 0.1]
    assert vita.strategy.schedule.linear(start=1.0, end=0.0, steps=4)(2) == 0.5
    assert vita.strategy.schedule.constant(value=0.3)(100) == 0.3
    with pytest.raises(vita.ArgumentError, match="'rate'"):
        vita.strategy.schedule.exponential(rate=2.0)(0)
    assert repr(vita.strategy.amcl()) == "vita.strategy.amcl(temperature=1.0, wta_below=0.0)"


def test_strategy_errors(inputs):
    x, _ = inputs()
    with pytest.raises(vita.ShapeError, match="'per_hypothesis'"):
        vita.strategy.relaxed_wta()(torch.ones(2, 1, dtype=torch.float64))
    with pytest.raises(vita.ArgumentError, match="'temperature'"):
        vita.strategy.amcl(temperature=-1.0)(torch.ones(2, 3))


def test_ten_steps_of_pdt_with_wta_on_a_toy_network_decrease_the_loss(inputs):
    torch.manual_seed(0)
    image = torch.rand(4, 3, 16, 16)
    target = (image.mean(dim=1) > 0.5).float()
    net = torch.nn.Sequential(torch.nn.Conv2d(3, 8, 3, padding=1), torch.nn.ReLU(), torch.nn.Conv2d(8, 3, 1))
    optimiser = torch.optim.Adam(net.parameters(), lr=0.02)
    strategy, loss = vita.strategy.wta(), vita.loss.pdt()
    losses = []
    for _ in range(10):
        optimiser.zero_grad()
        total = strategy(loss, net(image), target)
        total.backward()
        optimiser.step()
        losses.append(total.item())
    assert losses[-1] < 0.8 * losses[0], losses
