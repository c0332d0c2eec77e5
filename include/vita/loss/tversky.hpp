#pragma once
/// @file
/// Tversky loss on soft counts of σ(logits) (Salehi et al., 2017); Dice is its symmetric case.

#include <utility>

#include <vita/backend/backend.hpp>
#include <vita/core/check.hpp>
#include <vita/loss/interface.hpp>
#include <vita/loss/reduction.hpp>
#include <vita/loss/target.hpp>
#include <vita/loss/value_and_grad.hpp>

namespace vita::loss {

/// Tversky loss with false-positive weight `alpha_fp`, false-negative weight `alpha_fn`.
///
/// Per image, over its valid pixels, with \f$p = \sigma(M)\f$:
/// \f[ TP = \textstyle\sum p\,y,\quad FP = \sum p\,(1-y),\quad FN = \sum (1-p)\,y, \f]
/// \f[ \mathcal L_{Tversky} = 1 - \frac{TP + \epsilon}{TP + \alpha^{FP}\,FP + \alpha^{FN}\,FN + \epsilon}, \f]
/// and with \f$N = TP+\epsilon\f$, \f$D\f$ the denominator,
/// \f$\partial\mathcal L/\partial p_i = -\big(y_i D - N\,(y_i + \alpha^{FP}(1-y_i) - \alpha^{FN} y_i)\big)/D^2\f$,
/// times \f$p_i(1-p_i)\f$ for the logit.
/// Paper: Eq. (Tversky), Sec. III-D — the region term of each PDT hypothesis. A high
/// \f$\alpha^{FP}\f$ penalises predicting untraversable pixels as traversable. Dice is
/// \f$\alpha^{FP} = \alpha^{FN} = 0.5\f$.
///
/// Parameters (read at every call): `alpha_fp` = `alpha_fn` = 0.5 (Dice), both ≥ 0; `eps` = 1e-6 > 0.
/// Counts are accumulated in double.
///
/// Shapes: logits (B, K, H, W) or (B, H, W); target (0, 1 or 255 = ignore) and valid the same or
/// without the K axis. `per_image` returns (B, K) or (B,).
///
/// @code
/// vita::loss::tversky conservative{/*alpha_fp=*/3.0, /*alpha_fn=*/0.3};
/// auto per_image = conservative.per_image(logits, target);
/// @endcode
/// @code
/// @inproceedings{tversky, title = {Tversky Loss Function for Image Segmentation Using 3D Fully Convolutional
///   Deep Networks}, author = {Salehi, S. S. M. and Erdogmus, D. and Gholipour, A.}, booktitle = {MLMI}, year = {2017}}
/// @endcode
struct tversky_formula
{
    double alpha_fp = 0.5;  ///< weight of false positives, >= 0
    double alpha_fn = 0.5;  ///< weight of false negatives, >= 0
    double eps = 1e-6;      ///< smoothing of numerator and denominator, > 0

    /// Implementation hooks of loss_interface.
    template <class L, class Y, class M>
    auto per_image_impl(const L& logits, const Y& target, const M* valid) const
    {
        check();
        return per_image_prepared(logits, detail::prepare_binary(logits, target, valid));
    }

    template <class L, class Y, class M>
    auto value_and_grad_impl(const L& logits, const Y& target, const M* valid) const
    {
        check();
        return value_and_grad_prepared(logits, detail::prepare_binary(logits, target, valid));
    }

    /// Throws `vita::argument_error` naming a parameter out of range.
    void check() const
    {
        check_at_least(alpha_fp, 0.0, "alpha_fp");
        check_at_least(alpha_fn, 0.0, "alpha_fn");
        check_greater(eps, 0.0, "eps");
    }

    /// The per-image loss on inputs prepared once (<vita/loss/target.hpp>).
    template <class L, class In>
    auto per_image_prepared(const L& logits, const In& in) const
    {
        return compute(logits, in).value;
    }

    /// `per_image_prepared` and its gradient with respect to the logits.
    template <class L, class In>
    auto value_and_grad_prepared(const L& logits, const In& in) const
    {
        using B = backend_for_t<L>;
        auto r = compute(logits, in);
        const auto n = B::expand_trailing(r.numerator, logits);
        const auto d = B::expand_trailing(r.denominator, logits);
        const auto& y = in.target;
        // ∂D/∂p = y + α_FP (1 − y) − α_FN y on valid pixels
        const auto dd = B::add(B::mul(y, 1.0 - alpha_fp - alpha_fn), alpha_fp);
        const auto dl_dp = B::neg(B::div(B::sub(B::mul(y, d), B::mul(n, dd)), B::square(d)));
        const auto s = B::sigmoid(logits);
        auto grad = B::mul(B::mul(dl_dp, B::mul(s, B::sub(1.0, s))), in.valid);
        return value_and_grad_result<decltype(r.value), decltype(grad)>{std::move(r.value), std::move(grad)};
    }

private:
    template <class Value, class Counts>
    struct parts
    {
        Value value;
        Counts numerator, denominator;
    };

    template <class L, class In>
    auto compute(const L& logits, const In& in) const
    {
        using B = backend_for_t<L>;
        const auto p = B::mul(B::sigmoid(logits), in.valid);
        const auto tp = detail::sum_pixels(B::mul(p, in.target));
        const auto fp = detail::sum_pixels(B::mul(p, B::sub(in.valid, in.target)));
        const auto fn = detail::sum_pixels(B::mul(B::sub(in.valid, p), in.target));
        auto num = B::add(tp, eps);
        auto den = B::add(B::add(B::add(tp, B::mul(fp, alpha_fp)), B::mul(fn, alpha_fn)), eps);
        auto value = B::sub(1.0, B::div(num, den));
        return parts<decltype(value), decltype(num)>{std::move(value), std::move(num), std::move(den)};
    }
};

/// The user-facing loss (see tversky_formula for the formula and parameters).
using tversky = loss_interface<tversky_formula>;

}  // namespace vita::loss
