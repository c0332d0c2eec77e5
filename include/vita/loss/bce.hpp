#pragma once
/// @file
/// Sigmoid binary cross-entropy from logits.

#include <vita/backend/backend.hpp>
#include <vita/backend/lazy.hpp>
#include <vita/loss/pixel_loss.hpp>

namespace vita::loss {

/// Binary cross-entropy on logits, numerically stable for any finite logit.
///
/// \f[ \ell(x, y) = -\big(y \log\sigma(x) + (1-y)\log\sigma(-x)\big),\qquad
///     \frac{\partial\ell}{\partial x} = \sigma(x) - y, \f]
/// with \f$\log\sigma\f$ evaluated as \f$\min(x,0) - \log(1 + e^{-|x|})\f$. The gradient is written
/// from \f$\sigma\f$ directly, so it is exact at \f$x = 0\f$ (differentiating the |x| form is not).
/// Per image: the mean over its valid pixels (target ≠ 255 and `valid` ≠ 0); see pixel_loss.hpp.
///
/// Shapes: logits (B, K, H, W) or (B, H, W); target and valid the same or without the K axis.
///
/// @code
/// auto per_image = vita::loss::bce{}.per_image(logits, target);          // (B, K)
/// auto [value, grad] = vita::loss::bce{}.value_and_grad(logits, target);
/// @endcode
struct bce_formula
{
    void check() const {}

    /// Element-wise loss for targets in {0, 1} of the logits' shape.
    template <class L, class Y>
    auto pixelwise(const L& logits, const Y& target) const
    {
        const auto x = vita::lazy(logits);
        const auto y = vita::lazy(target);
        return like_input<L>(-(y * log_sigmoid(x) + (1.0 - y) * log_sigmoid(-x)));
    }

    /// d pixelwise / d x.
    template <class L, class Y>
    auto pixelwise_grad(const L& logits, const Y& target) const
    {
        return like_input<L>(sigmoid(vita::lazy(logits)) - vita::lazy(target));
    }
};

/// The user-facing loss (see bce_formula for the formula and parameters).
using bce = pixel_loss<bce_formula, binary_target>;

}  // namespace vita::loss
