#pragma once
/// @file
/// The result of every analytic `value_and_grad`: a loss value and its gradient.

namespace vita::loss {

/// A loss value with its gradient with respect to the loss's input.
///
/// For a loss: `value` holds the per-image (per-hypothesis) losses, the input's shape without
/// (H, W), and `grad` is d value[b, k] / d input[b, k, h, w], the input's shape. For a strategy: `value`
/// is the 0-d training scalar and `grad` its gradient.
template <class Value, class Grad>
struct value_and_grad_result
{
    Value value;
    Grad grad;
};

}  // namespace vita::loss
