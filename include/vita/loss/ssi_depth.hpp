#pragma once
/// @file
/// The scale-shift-invariant depth loss (Ranftl et al., MiDaS), the auxiliary depth head's loss.

#include <cmath>
#include <utility>

#include <vita/backend/backend.hpp>
#include <vita/core/check.hpp>
#include <vita/loss/interface.hpp>
#include <vita/loss/reduction.hpp>

namespace vita::loss {

namespace detail {

/// The machine epsilon of the storage type of `like`'s values: 2⁻⁵² for double, 2⁻²³ for float,
/// 2⁻¹⁰ for half, 2⁻⁷ for bfloat16 (and coarser types). It is read from the backend's rounding of
/// 1 + 2⁻ᵖ because the torch backend's element type is a run-time property (its dtype), so
/// `std::numeric_limits` cannot be named generically.
template <class X>
double storage_epsilon(const X& like)
{
    using B = backend_for_t<X>;
    const auto one = B::sum(like);  // a single value of the storage type
    for (int bits : {52, 23, 10}) {
        const double e = std::ldexp(1.0, -bits);
        if (B::item(B::full_like(one, 1.0 + e)) != 1.0)
            return e;
    }
    return std::ldexp(1.0, -7);
}

}  // namespace detail

/// Scale-and-shift-invariant L1 depth loss with a closed-form least-squares alignment per image.
///
/// Per image, over its n valid pixels, \f$(\hat s, \hat t) = \arg\min_{s,t}\sum (s\hat d + t - d)^2\f$
/// in closed form on centred sums (accumulated in double),
/// \f[ \hat s = \frac{\sum (\hat d - \bar{\hat d})(d - \bar d)}{\sum (\hat d - \bar{\hat d})^2},\qquad
///     \hat t = \bar d - \hat s\,\bar{\hat d},\qquad
///     \mathcal L_{distill} = \frac{1}{n}\sum |\hat s\,\hat d + \hat t - d|. \f]
/// Paper: Eq. (L_distill), Sec. III-E; d is the teacher's (DepthAnything 3) relative depth.
///
/// The gradient with respect to \f$\hat d\f$ includes the dependence of \f$\hat s, \hat t\f$ on the
/// prediction (as autograd through the closed form would): with \f$g_i = \operatorname{sign}(r_i)\f$,
/// \f$G = \sum g\f$, \f$A = \sum g\,(\hat d - \bar{\hat d})\f$ and
/// \f$\partial\hat s/\partial\hat d_i = \big((d_i - \bar d) - 2\hat s(\hat d_i - \bar{\hat d})\big)/\sum(\hat d - \bar{\hat d})^2\f$,
/// \f[ \partial\mathcal L/\partial\hat d_i = \tfrac1n\big(g_i\hat s - G\hat s/n + A\,\partial\hat s/\partial\hat d_i\big). \f]
///
/// Degenerate images: the scale is identifiable only where the prediction varies by more than its
/// own rounding. With \f$\varepsilon\f$ the machine epsilon of the prediction's storage type
/// (2⁻²³ for float, 2⁻⁵² for double) and \f$c\f$ = `constant_ulps`, an image is constant when
/// \f[ \textstyle\sum(\hat d-\bar{\hat d})^2 \le (c\,\varepsilon)^2 \sum \hat d^{\,2}, \f]
/// that is, when its standard deviation is at most c roundings of its root mean square. Both sides
/// scale as a², so the test, the loss and ŝ·d̂ do not change when the prediction is multiplied by
/// any a ≠ 0 (ŝ becomes ŝ/a and the gradient ∂L/∂d̂ becomes (∂L/∂d̂)/a), as long as d̂² stays a
/// normal number of the storage type. A constant image gets \f$\hat s = 0, \hat t = \bar d\f$ and
/// the loss is the mean absolute deviation of d (gradient 0). An image without a valid pixel
/// contributes 0. MiDaS chose the same alignment; the paper fits "over all pixels per image",
/// which is this with `valid` all ones. (An absolute variance threshold, as before, declared any
/// prediction with standard deviation ≲ 1e-3 constant: a depth head initialised near zero got a
/// zero gradient from L_distill and never learnt.)
///
/// Parameters: `constant_ulps` = 16 (≥ 0), the spread in roundings up to which a prediction counts as
/// constant. Fitting a scale to rounding noise would give ŝ ~ 1/(ε·|d̂|) and a gradient of that
/// size; 16 roundings leave a margin over the ≲ 1 rounding of the centred values, and any spread
/// above it (relative 1.9e-6 in float, 3.6e-15 in double) is fitted. Read at every call.
/// Shapes: prediction (B, H, W) or (B, K, H, W); target and valid the same or without the K axis.
///
/// @code
/// auto l = vita::loss::ssi_depth{}.per_image(pred_depth, teacher_depth, valid);  // (B,)
/// @endcode
/// @code
/// @article{ssi, title = {Towards Robust Monocular Depth Estimation: Mixing Datasets for Zero-Shot Cross-Dataset
///   Transfer}, author = {Ranftl, R. and Lasinger, K. and Hafner, D. and Schindler, K. and Koltun, V.},
///   journal = {IEEE TPAMI}, year = {2022}}
/// @endcode
struct ssi_depth_formula
{
    double constant_ulps = 16;  ///< relative spread, in machine epsilons, up to which a prediction is constant; ≥ 0

    /// Implementation hooks of loss_interface.
    template <class P, class Y, class M>
    auto per_image_impl(const P& pred, const Y& target, const M* valid) const
    {
        return fit(pred, prepare(pred, target, valid)).value;
    }

    template <class P, class Y, class M>
    auto value_and_grad_impl(const P& pred, const Y& target, const M* valid) const
    {
        return with_grad(pred, prepare(pred, target, valid));
    }

    /// The per-image alignment: scale and shift, each of the prediction's shape without (H, W).
    template <class P, class Y, class M>
    auto scale_and_shift(const P& pred, const Y& target, const M& valid) const
    {
        auto f = fit(pred, prepare(pred, target, &valid));
        return std::make_pair(std::move(f.scale), std::move(f.shift));
    }

private:
    template <class Value, class Pixels>
    struct alignment
    {
        Value value, scale, shift, count;
        Value identifiable;  ///< 1 where the prediction varies enough to fit a scale
        Value safe_cxx;      ///< Σ(x − x̄)² where identifiable, else 1
        Pixels cx, cy, residual;
    };

    template <class P, class Y, class M>
    auto prepare(const P& pred, const Y& target, const M* valid) const
    {
        check_at_least(constant_ulps, 0.0, "constant_ulps");
        return detail::prepare_real(pred, target, valid);
    }

    template <class P, class In>
    auto fit(const P& x, const In& in) const
    {
        using B = backend_for_t<P>;
        const auto& v = in.valid;
        auto n = B::maximum(detail::sum_pixels(v), 1.0);
        const auto mean_x = B::div(detail::sum_pixels(B::mul(x, v)), n);
        const auto mean_y = B::div(detail::sum_pixels(B::mul(in.target, v)), n);
        auto cx = B::mul(B::sub(x, B::expand_trailing(mean_x, x)), v);
        auto cy = B::mul(B::sub(in.target, B::expand_trailing(mean_y, x)), v);
        auto cxx = detail::sum_pixels(B::square(cx));
        const auto cxy = detail::sum_pixels(B::mul(cx, cy));
        // Σx² = Σ(x − x̄)² + n·x̄² over the valid pixels; constant when Σ(x − x̄)² ≤ (c·ε)²·Σx²
        const double tau = constant_ulps * detail::storage_epsilon(x);  // the prediction's own rounding
        const auto sum_xx = B::add(cxx, B::mul(n, B::square(mean_x)));
        auto identifiable = B::greater(B::sub(cxx, B::mul(sum_xx, tau * tau)), 0.0);
        auto safe_cxx = B::where(identifiable, cxx, B::full_like(cxx, 1.0));
        auto scale = B::mul(B::div(cxy, safe_cxx), identifiable);
        auto shift = B::sub(mean_y, B::mul(scale, mean_x));
        // r = s·x + t − y = s·(x − x̄) − (y − ȳ) on valid pixels
        auto residual = B::sub(B::mul(cx, B::expand_trailing(scale, x)), cy);
        auto value = B::div(detail::sum_pixels(B::abs(residual)), n);
        return alignment<decltype(value), decltype(residual)>{
            std::move(value),    std::move(scale), std::move(shift), std::move(n), std::move(identifiable),
            std::move(safe_cxx), std::move(cx),    std::move(cy),    std::move(residual)};
    }

    template <class P, class In>
    auto with_grad(const P& x, const In& in) const
    {
        using B = backend_for_t<P>;
        auto f = fit(x, in);
        const auto g = B::sign(f.residual);  // 0 on invalid pixels, where the residual is 0
        const auto big_g = detail::sum_pixels(g);
        const auto big_a = detail::sum_pixels(B::mul(g, f.cx));
        const auto s = B::expand_trailing(f.scale, x);
        const auto n = B::expand_trailing(f.count, x);
        // ∂ŝ/∂x_i = (cy_i − 2 ŝ cx_i) / Σcx², zero where the scale is not identifiable
        const auto ds = B::mul(B::div(B::sub(f.cy, B::mul(B::mul(s, f.cx), 2.0)), B::expand_trailing(f.safe_cxx, x)),
                               B::expand_trailing(f.identifiable, x));
        const auto term = B::add(B::sub(B::mul(g, s), B::mul(B::div(B::mul(B::expand_trailing(big_g, x), s), n), in.valid)),
                                 B::mul(B::expand_trailing(big_a, x), ds));
        auto grad = B::div(term, n);
        return value_and_grad_result<decltype(f.value), decltype(grad)>{std::move(f.value), std::move(grad)};
    }
};

/// The user-facing loss (see ssi_depth_formula for the formula and parameters).
using ssi_depth = loss_interface<ssi_depth_formula>;

}  // namespace vita::loss
