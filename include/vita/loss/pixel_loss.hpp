#pragma once
/// @file
/// The per-image interface shared by every pixel-wise loss (BCE, focal, Smooth-L1), written once.
///
/// A pixel-wise formula defines its parameters, `check()`, `pixelwise(x, y)` and
/// `pixelwise_grad(x, y)` for inputs of the same shape. `pixel_loss<Formula, Target>` implements
/// the hooks of loss_interface.hpp: per image, the mean of `pixelwise` over the valid pixels (an
/// image without a valid pixel contributes 0), and its gradient.
/// `Target` says how targets are checked: `binary_target` (0, 1 or the ignore label 255) or
/// `real_target` (any finite value).

#include <utility>

#include <vita/backend/backend.hpp>
#include <vita/loss/interface.hpp>
#include <vita/loss/reduction.hpp>

namespace vita::loss {

/// Targets in {0, 1}; 255 marks a pixel as ignored.
struct binary_target
{
    template <class L, class Y, class M>
    static auto prepare(const L& x, const Y& target, const M* valid)
    {
        return detail::prepare_binary(x, target, valid);
    }
};

/// Any finite target (regression: risk maps, depth).
struct real_target
{
    template <class L, class Y, class M>
    static auto prepare(const L& x, const Y& target, const M* valid)
    {
        return detail::prepare_real(x, target, valid);
    }
};

/// The hooks of a pixel-wise `Formula` (see the file comment); `pixel_loss` is the user-facing loss.
template <class Formula, class Target>
struct pixel_hooks : Formula
{
    template <class L, class Y, class M>
    auto per_image_impl(const L& x, const Y& target, const M* valid) const
    {
        this->check();
        const auto in = Target::prepare(x, target, valid);
        return detail::mean_over_valid(this->pixelwise(x, in.target), in.valid);
    }

    template <class L, class Y, class M>
    auto value_and_grad_impl(const L& x, const Y& target, const M* valid) const
    {
        this->check();
        const auto in = Target::prepare(x, target, valid);
        auto value = detail::mean_over_valid(this->pixelwise(x, in.target), in.valid);
        auto grad = detail::mean_over_valid_grad(this->pixelwise_grad(x, in.target), in.valid);
        return value_and_grad_result<decltype(value), decltype(grad)>{std::move(value), std::move(grad)};
    }
};

/// A pixel-wise loss: its `Formula` (parameters, `check`, `pixelwise`, `pixelwise_grad`) with the
/// per-image interface.
template <class Formula, class Target>
using pixel_loss = loss_interface<pixel_hooks<Formula, Target>>;

}  // namespace vita::loss
