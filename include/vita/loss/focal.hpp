#pragma once
/// @file
/// Sigmoid focal loss from logits (Lin et al., 2017), in torchvision's convention.

#include <vita/backend/backend.hpp>
#include <vita/backend/lazy.hpp>
#include <vita/core/check.hpp>
#include <vita/loss/pixel_loss.hpp>

namespace vita::loss {

/// Sigmoid focal loss with class balance `alpha` and focusing exponent `gamma`.
///
/// With \f$z = (2y-1)\,x\f$, \f$p_t = \sigma(z)\f$ and \f$\alpha_t = \alpha y + (1-\alpha)(1-y)\f$:
/// \f[ \ell(x, y) = -\alpha_t\,(1-p_t)^{\gamma}\,\log p_t, \qquad
///     \frac{\partial\ell}{\partial x} = (2y-1)\,\alpha_t\,(1-p_t)^{\gamma}\,
///     \big(\gamma\,p_t\log p_t - (1-p_t)\big). \f]
/// Paper: the per-pixel term of each PDT hypothesis, Eq. (L_k), Sec. III-D; focal loss [focal].
///
/// Both factors are evaluated in log space: \f$\log p_t = \log\sigma(z)\f$ and
/// \f$(1-p_t)^\gamma = \exp(\gamma\log\sigma(-z))\f$. So the value is finite at |x| = 100, and —
/// unlike the autograd of `pow(1 - p_t, gamma)`, whose derivative \f$\gamma(1-p_t)^{\gamma-1}\f$ is
/// infinite once \f$1-p_t\f$ rounds to 0 (|x| ≳ 17 in float) for 0 < γ < 1 — both the analytic
/// gradient above and torch autograd through this form are finite and exact on confidently
/// correct pixels.
///
/// Parameters (read at every call):
/// - `alpha` = 0.25 (torchvision's default): weight of the positive class, in [0, 1]; a negative
///   value disables class balancing (\f$\alpha_t = 1\f$), as in torchvision.
/// - `gamma` = 2: focusing exponent, ≥ 0; γ = 0 with α < 0 is BCE.
///
/// Shapes: logits (B, K, H, W) or (B, H, W); target (0, 1 or 255 = ignore) and valid the same or
/// without the K axis. Per image: the mean over valid pixels.
///
/// @code
/// vita::loss::focal f{/*alpha=*/0.5, /*gamma=*/2.0};
/// auto per_image = f.per_image(logits, target);   // (B, K)
/// @endcode
/// @code
/// @inproceedings{focal, title = {Focal Loss for Dense Object Detection}, author = {Lin, T.-Y. and Goyal, P. and
///   Girshick, R. and He, K. and Doll{\'a}r, P.}, booktitle = {ICCV}, year = {2017}}
/// @endcode
struct focal_formula
{
    double alpha = 0.25;  ///< positive-class weight in [0, 1]; < 0 disables balancing
    double gamma = 2.0;   ///< focusing exponent, >= 0

    void check() const
    {
        check_arg(alpha <= 1.0, "alpha", "must be <= 1 (or negative to disable class balancing)");
        check_at_least(gamma, 0.0, "gamma");
    }

    // Written with the expression façade (<vita/backend/lazy.hpp>): on Eigen each map is one
    // pass; the result is a value of the logits' backend.
    template <class L, class Y>
    auto pixelwise(const L& logits, const Y& target) const
    {
        const auto x = vita::lazy(logits);
        const auto y = vita::lazy(target);
        const auto z = x * (y * 2.0 - 1.0);
        return like_input<L>(class_weight(y) * modulation(z) * -log_sigmoid(z));
    }

    template <class L, class Y>
    auto pixelwise_grad(const L& logits, const Y& target) const
    {
        const auto x = vita::lazy(logits);
        const auto y = vita::lazy(target);
        const auto sign = y * 2.0 - 1.0;
        const auto z = x * sign;
        const auto bracket = sigmoid(z) * log_sigmoid(z) * gamma - sigmoid(-z);
        return like_input<L>((sign * class_weight(y)) * (modulation(z) * bracket));
    }

private:
    /// (1 − p_t)^γ = exp(γ · log σ(−z)).
    template <class Z>
    auto modulation(const Z& z) const
    {
        return exp(log_sigmoid(-z) * gamma);
    }

    /// α_t = α y + (1 − α)(1 − y), or 1 when balancing is off (α < 0).
    template <class Y>
    auto class_weight(const Y& y) const
    {
        return alpha < 0 ? y * 0.0 + 1.0 : y * (2.0 * alpha - 1.0) + (1.0 - alpha);
    }
};

/// The user-facing loss (see focal_formula for the formula and parameters).
using focal = pixel_loss<focal_formula, binary_target>;

}  // namespace vita::loss
