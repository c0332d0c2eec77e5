#pragma once
/// @file
/// The public interface every vita loss shares, written once.
///
/// A loss is a `Formula` — an aggregate of its parameters (with the paper's defaults) and two hooks
/// taking the validity mask as a pointer (null: every pixel is valid unless its target is the
/// ignore label):
/// - `per_image_impl(x, target, const M* valid)` → per-image losses, the input's shape without (H, W);
/// - `value_and_grad_impl(x, target, const M* valid)` → `value_and_grad_result{per-image, d/dx}`.
/// A formula whose terms other losses reuse (focal and Tversky in `pdt`) also offers them on
/// inputs prepared once (<vita/loss/target.hpp>): `per_image_prepared(x, in)` and
/// `value_and_grad_prepared(x, in)`, after `check()` of its parameters.
/// `loss_interface<Formula>` derives from it and adds the overloads users call:
/// `per_image(x, target[, valid])`, `value_and_grad(x, target[, valid])` and
/// `operator()(x, target, reduction = mean)`. Deriving (rather than a CRTP base) keeps the loss an
/// aggregate whose parameters initialise by brace elision: `vita::loss::tversky{3.0, 0.3}`.

#include <vita/loss/reduction.hpp>
#include <vita/loss/target.hpp>
#include <vita/loss/value_and_grad.hpp>

namespace vita::loss {

template <class Formula>
struct loss_interface : Formula
{
    /// Per-image losses: shape (B, K) for (B, K, H, W) input, (B,) for (B, H, W).
    template <class X, class Y>
    auto per_image(const X& x, const Y& target) const
    {
        return this->per_image_impl(x, target, static_cast<const Y*>(nullptr));
    }
    template <class X, class Y, class M>
    auto per_image(const X& x, const Y& target, const M& valid) const
    {
        return this->per_image_impl(x, target, &valid);
    }

    /// Per-image losses and their gradient d value[b, k] / d x[b, k, h, w].
    template <class X, class Y>
    auto value_and_grad(const X& x, const Y& target) const
    {
        return this->value_and_grad_impl(x, target, static_cast<const Y*>(nullptr));
    }
    template <class X, class Y, class M>
    auto value_and_grad(const X& x, const Y& target, const M& valid) const
    {
        return this->value_and_grad_impl(x, target, &valid);
    }

    /// The reduced 0-d loss: the mean (default) or sum of the per-image losses.
    template <class X, class Y>
    auto operator()(const X& x, const Y& target, reduction r = reduction::mean) const
    {
        return reduce(per_image(x, target), r);
    }
};

}  // namespace vita::loss
