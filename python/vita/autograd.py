"""The second gradient path: a torch.autograd.Function over vita's analytic value_and_grad.

`vita.strategy.X()(loss, logits, target)` differentiates through the torch backend's ATen
operations (autograd records every primitive). `analytic(strategy, loss, logits, target)` gives
the same training scalar, but computes it outside autograd with the strategy's closed-form
`value_and_grad` and hands that gradient to autograd: one recorded node instead of the graph of
primitives (less memory; no double backward).
"""
import torch


class _Analytic(torch.autograd.Function):
    @staticmethod
    def forward(ctx, logits, strategy, loss, target, valid):
        value, grad = strategy.value_and_grad(loss, logits.detach(), target, valid)
        ctx.save_for_backward(grad)
        return value

    @staticmethod
    def backward(ctx, grad_output):
        (grad,) = ctx.saved_tensors
        return grad_output * grad, None, None, None, None


def analytic(strategy, loss, logits, target, valid=None):
    """strategy(loss, logits, target, valid) with the gradient of strategy.value_and_grad.

    >>> total = vita.autograd.analytic(vita.strategy.wta(), vita.loss.pdt(), logits, target)
    >>> total.backward()
    """
    return _Analytic.apply(logits, strategy, loss, target, valid)
