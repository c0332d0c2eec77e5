#pragma once
/// @file
/// The per-image interface shared by every pixel-wise loss (BCE, focal, Smooth-L1), written once.
///
/// A pixel-wise loss `Derived` defines `pixelwise(x, y)` and `pixelwise_grad(x, y)` for inputs of
/// the same shape. `pixel_loss<Derived, Target>` adds, for x of shape (B, K, H, W) or (B, H, W):
/// - `per_image(x, target[, valid])`: the mean of `pixelwise` over the valid pixels of each
///   image — shape (B, K) or (B,); an image without a valid pixel contributes 0;
/// - `value_and_grad(x, target[, valid])`: those values and d value[b,k] / d x[b,k,h,w];
/// - `operator()(x, target, reduction)`: the reduced 0-d loss.
/// `Target` says how targets are checked: `binary_target` (0, 1 or the ignore label 255) or
/// `real_target` (any finite value).

#include <utility>

#include <vita/backend/backend.hpp>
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

template <class Derived, class Target>
struct pixel_loss
{
    template <class L, class Y>
    auto per_image(const L& x, const Y& target) const
    {
        return per_image_impl(x, target, static_cast<const Y*>(nullptr));
    }
    template <class L, class Y, class M>
    auto per_image(const L& x, const Y& target, const M& valid) const
    {
        return per_image_impl(x, target, &valid);
    }

    template <class L, class Y>
    auto value_and_grad(const L& x, const Y& target) const
    {
        return value_and_grad_impl(x, target, static_cast<const Y*>(nullptr));
    }
    template <class L, class Y, class M>
    auto value_and_grad(const L& x, const Y& target, const M& valid) const
    {
        return value_and_grad_impl(x, target, &valid);
    }

    template <class L, class Y>
    auto operator()(const L& x, const Y& target, reduction r = reduction::mean) const
    {
        return reduce(per_image(x, target), r);
    }

private:
    const Derived& self() const { return static_cast<const Derived&>(*this); }

    template <class L, class Y, class M>
    auto per_image_impl(const L& x, const Y& target, const M* valid) const
    {
        self().check();
        const auto in = Target::prepare(x, target, valid);
        return detail::mean_over_valid(self().pixelwise(x, in.target), in.valid);
    }

    template <class L, class Y, class M>
    auto value_and_grad_impl(const L& x, const Y& target, const M* valid) const
    {
        self().check();
        const auto in = Target::prepare(x, target, valid);
        auto value = detail::mean_over_valid(self().pixelwise(x, in.target), in.valid);
        auto grad = detail::mean_over_valid_grad(self().pixelwise_grad(x, in.target), in.valid);
        return value_and_grad_result<decltype(value), decltype(grad)>{std::move(value), std::move(grad)};
    }
};

}  // namespace vita::loss
