#pragma once
/// @file
/// The per-image interface shared by every pixel-wise loss (BCE, focal, Smooth-L1), written once.
///
/// A pixel-wise formula defines its parameters, `check()`, `pixelwise(x, y)` and
/// `pixelwise_grad(x, y)` for inputs of the same shape. `pixel_loss<Formula, Target>` implements
/// the hooks of loss_interface.hpp: per image, the mean of `pixelwise` over the valid pixels (an
/// image without a valid pixel contributes 0), and its gradient.
/// `Target` says how targets are checked (<vita/loss/target.hpp>): `binary_target` (0, 1 or the
/// ignore label 255) or `real_target` (any finite value).

#include <utility>

#include <vita/backend/backend.hpp>
#include <vita/loss/interface.hpp>
#include <vita/loss/reduction.hpp>
#include <vita/loss/target.hpp>
#include <vita/loss/value_and_grad.hpp>

namespace vita::loss {

/// The hooks of a pixel-wise `Formula` (see the file comment); `pixel_loss` is the user-facing loss.
template <class Formula, class Target>
struct pixel_hooks : Formula
{
    /// How targets are checked and prepared (`binary_target` or `real_target`).
    using target_type = Target;

    template <class L, class Y, class M>
    auto per_image_impl(const L& x, const Y& target, const M* valid) const
    {
        this->check();
        return per_image_prepared(x, Target::prepare(x, target, valid));
    }

    template <class L, class Y, class M>
    auto value_and_grad_impl(const L& x, const Y& target, const M* valid) const
    {
        this->check();
        return value_and_grad_prepared(x, Target::prepare(x, target, valid));
    }

    /// Per image, the mean of `pixelwise` over the valid pixels of inputs prepared once.
    template <class L, class In>
    auto per_image_prepared(const L& x, const In& in) const
    {
        return mean_over_valid(this->pixelwise(x, in.target), in.valid);
    }

    /// `per_image_prepared` and its gradient with respect to `x`.
    template <class L, class In>
    auto value_and_grad_prepared(const L& x, const In& in) const
    {
        auto value = mean_over_valid(this->pixelwise(x, in.target), in.valid);
        auto grad = mean_over_valid_grad(this->pixelwise_grad(x, in.target), in.valid);
        return value_and_grad_result<decltype(value), decltype(grad)>{std::move(value), std::move(grad)};
    }
};

/// A pixel-wise loss: its `Formula` (parameters, `check`, `pixelwise`, `pixelwise_grad`) with the
/// per-image interface.
template <class Formula, class Target>
using pixel_loss = loss_interface<pixel_hooks<Formula, Target>>;

}  // namespace vita::loss
