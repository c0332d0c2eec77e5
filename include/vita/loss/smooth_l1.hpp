#pragma once
/// @file
/// Smooth-L1 (Huber) regression loss, the geometric branch's loss.

#include <vita/backend/backend.hpp>
#include <vita/core/check.hpp>
#include <vita/loss/pixel_loss.hpp>

namespace vita::loss {

/// Smooth-L1 loss between a prediction and a real-valued target, with transition `beta`.
///
/// With \f$d = \hat r - r\f$:
/// \f[ \ell = \begin{cases} \tfrac{1}{2} d^2/\beta & |d| < \beta \\ |d| - \tfrac{1}{2}\beta & \text{else}\end{cases},
///     \qquad \frac{\partial\ell}{\partial\hat r} = \begin{cases} d/\beta & |d| < \beta \\ \operatorname{sign} d & \text{else}\end{cases} \f]
/// (PyTorch's `smooth_l1_loss`; β = 0 is the L1 loss). Paper: \f$\mathcal L_{geo}\f$, Sec. III-E,
/// applied to the predicted risks \f$R_c = \sigma(\cdot)\f$ against the pseudo risk maps \f$g^c\f$.
///
/// Parameter: `beta` = 1 (PyTorch's default; the paper does not state one). Risks lie in [0, 1],
/// so with β = 1 every residual is in the quadratic zone; choose β < 1 for a robust L1 tail.
///
/// Shapes: prediction (B, K, H, W) or (B, H, W) — it is not a logit; target and valid the same or
/// without the K axis. Per image: the mean over valid pixels.
///
/// @code
/// auto l = vita::loss::smooth_l1{/*beta=*/0.1}.per_image(risk, pseudo_risk);  // (B, K)
/// @endcode
struct smooth_l1_formula
{
    double beta = 1.0;  ///< transition point, >= 0

    void check() const { check_at_least(beta, 0.0, "beta"); }

    template <class P, class Y>
    auto pixelwise(const P& pred, const Y& y) const
    {
        using B = backend_for_t<P>;
        const auto d = B::sub(pred, y);
        const auto a = B::abs(d);
        if (beta == 0.0)
            return a;
        return B::where(B::greater(B::sub(beta, a), 0.0), B::div(B::mul(B::square(d), 0.5), beta), B::sub(a, 0.5 * beta));
    }

    template <class P, class Y>
    auto pixelwise_grad(const P& pred, const Y& y) const
    {
        using B = backend_for_t<P>;
        const auto d = B::sub(pred, y);
        if (beta == 0.0)
            return B::sign(d);
        return B::where(B::greater(B::sub(beta, B::abs(d)), 0.0), B::div(d, beta), B::sign(d));
    }
};

/// The user-facing loss (see smooth_l1_formula for the formula and parameters).
using smooth_l1 = pixel_loss<smooth_l1_formula, real_target>;

}  // namespace vita::loss
