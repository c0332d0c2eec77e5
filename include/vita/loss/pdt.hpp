#pragma once
/// @file
/// Perspective-diversified training (PDT), the paper's per-hypothesis loss: each of K hypotheses
/// is supervised through its own perspective on conservativeness.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <vita/backend/backend.hpp>
#include <vita/core/check.hpp>
#include <vita/loss/focal.hpp>
#include <vita/loss/interface.hpp>
#include <vita/loss/target.hpp>
#include <vita/loss/tversky.hpp>
#include <vita/loss/value_and_grad.hpp>

namespace vita::loss {

/// One hypothesis' perspective: the parameters and weights of its focal and Tversky terms.
struct perspective
{
    double focal_alpha = 0.5;     ///< focal class balance α ∈ [0, 1] (weight of the positive class); < 0 disables it
    double focal_gamma = 2.0;     ///< focal focusing exponent γ ≥ 0
    double alpha_fp = 1.0;        ///< Tversky false-positive weight α^FP ≥ 0
    double alpha_fn = 1.0;        ///< Tversky false-negative weight α^FN ≥ 0
    double focal_weight = 1.0;    ///< weight of the focal term ≥ 0 (the paper: 1)
    double tversky_weight = 1.0;  ///< weight of the Tversky term ≥ 0 (the paper: 1)
};

/// The hooks of the PDT loss (see `pdt` for the formula and parameters).
struct pdt_formula
{
    /// One perspective per hypothesis; the logits must have K = perspectives.size() hypotheses.
    std::vector<perspective> perspectives = {{0.2, 2.0, 3.0, 0.3}, {0.5, 2.0, 1.0, 1.0}, {0.8, 2.0, 0.3, 3.0}};
    double tversky_eps = 1e-6;  ///< ε of every Tversky term, > 0

    /// Per image and hypothesis: \f$\mathcal L_{bk}\f$, (B, K).
    template <class L, class Y, class M>
    auto per_image_impl(const L& logits, const Y& target, const M* valid) const
    {
        using B = backend_for_t<L>;
        const auto in = prepare(logits, target, valid);
        using part_t = decltype(term(B::select(logits, 1, 0), in, perspective{}));
        std::vector<part_t> parts;
        parts.reserve(perspectives.size());
        for (std::size_t k = 0; k < perspectives.size(); ++k)
            parts.push_back(term(B::select(logits, 1, static_cast<std::int64_t>(k)), in, perspectives[k]));
        return B::stack(parts, 1);
    }

    /// \f$\mathcal L_{bk}\f$ (B, K) and \f$\partial\mathcal L_{bk}/\partial M_{bkhw}\f$ (B, K, H, W).
    template <class L, class Y, class M>
    auto value_and_grad_impl(const L& logits, const Y& target, const M* valid) const
    {
        using B = backend_for_t<L>;
        const auto in = prepare(logits, target, valid);
        using pair_t = decltype(term_grad(B::select(logits, 1, 0), in, perspective{}));
        std::vector<decltype(std::declval<pair_t>().value)> values;
        std::vector<decltype(std::declval<pair_t>().grad)> grads;
        for (std::size_t k = 0; k < perspectives.size(); ++k) {
            auto r = term_grad(B::select(logits, 1, static_cast<std::int64_t>(k)), in, perspectives[k]);
            values.push_back(std::move(r.value));
            grads.push_back(std::move(r.grad));
        }
        auto value = B::stack(values, 1);
        auto grad = B::stack(grads, 1);
        return value_and_grad_result<decltype(value), decltype(grad)>{std::move(value), std::move(grad)};
    }

private:
    static loss::focal focal_of(const perspective& p) { return loss::focal{p.focal_alpha, p.focal_gamma}; }
    loss::tversky tversky_of(const perspective& p) const { return loss::tversky{p.alpha_fp, p.alpha_fn, tversky_eps}; }

    /// Checks the parameters and the logits (B, K, H, W) once, and prepares the target (B, H, W) once
    /// for all K hypotheses.
    template <class L, class Y, class M>
    auto prepare(const L& logits, const Y& target, const M* valid) const
    {
        using B = backend_for_t<L>;
        static_assert(static_rank_v<L> == -1 || static_rank_v<L> == 4,
                      "vita: PDT takes logits of shape (B, K, H, W) (see docs/losses.md#pdt)");
        check_arg(!perspectives.empty(), "perspectives", "is empty; expected one perspective per hypothesis");
        for (const auto& p : perspectives) {
            focal_of(p).check();
            tversky_of(p).check();
            check_at_least(p.focal_weight, 0.0, "focal_weight");
            check_at_least(p.tversky_weight, 0.0, "tversky_weight");
        }
        const auto k = static_cast<std::int64_t>(perspectives.size());
        check_extent(B::shape(logits), "logits", {"B", "K", "H", "W"}, 1, k,
                     "PDT has " + std::to_string(k) + (k == 1 ? " perspective" : " perspectives"));
        detail::check_prediction(logits, "logits");
        return detail::binary_input(B::select(logits, 1, 0), target, valid);
    }

    template <class X, class In>
    auto term(const X& x, const In& in, const perspective& p) const
    {
        using B = backend_for_t<X>;
        return B::add(B::mul(focal_of(p).per_image_prepared(x, in), p.focal_weight),
                      B::mul(tversky_of(p).per_image_prepared(x, in), p.tversky_weight));
    }

    template <class X, class In>
    auto term_grad(const X& x, const In& in, const perspective& p) const
    {
        using B = backend_for_t<X>;
        auto f = focal_of(p).value_and_grad_prepared(x, in);
        auto t = tversky_of(p).value_and_grad_prepared(x, in);
        auto value = B::add(B::mul(f.value, p.focal_weight), B::mul(t.value, p.tversky_weight));
        auto grad = B::add(B::mul(f.grad, p.focal_weight), B::mul(t.grad, p.tversky_weight));
        return value_and_grad_result<decltype(value), decltype(grad)>{std::move(value), std::move(grad)};
    }
};

/// PDT: every hypothesis k is supervised through its own perspective on conservativeness.
///
/// \f[ \mathcal L_{bk} = w^{f}_k\,\mathcal L_{focal}(M_{bk}, Y_b;\,\alpha_k, \gamma_k)
///       + w^{T}_k\,\mathcal L_{Tversky}(M_{bk}, Y_b;\,\alpha^{FP}_k, \alpha^{FN}_k). \f]
/// Paper: Eq. (L_k) with the Tversky loss of Eq. (Tversky), Sec. III-D (\f$w^f_k = w^T_k = 1\f$).
/// This is a *per-hypothesis loss*: `per_image` returns the (B, K) matrix, and a multi-hypothesis
/// strategy reduces it. The paper's \f$\mathcal L_{sem} = \mathcal L_{con} + \mathcal L_{neu} +
/// \mathcal L_{agg}\f$ (Eq. L_sem) is `strategy::independent` over it; WTA, aMCL or relaxed WTA over
/// the same perspectives are the same expression with another strategy. The target is checked and
/// prepared once for all K hypotheses.
///
/// Defaults from Sec. IV-B:
///
/// | token | focal α | focal γ | α_FP | α_FN |
/// |---|---|---|---|---|
/// | conservative | 0.2 | 2 | 3.0 | 0.3 |
/// | neutral      | 0.5 | 2 | 1.0 | 1.0 |
/// | aggressive   | 0.8 | 2 | 0.3 | 3.0 |
///
/// **Reading of the paper's γ_k ∈ {0.2, 0.5, 0.8}.** The paper calls the focal "perspective
/// weighting parameter" γ_k, but says the conservative token gets the *low* value and must
/// predict fewer positives. That is what the focal class balance α does (the weight of the
/// positive class: a low α makes false negatives cheap), not the focusing exponent γ: with α fixed,
/// γ rescales the loss of easy and hard pixels alike on both sides and does not move a pixel's
/// decision threshold. So the default reads the values as α_k with the standard focusing γ = 2.
/// `pdt::gamma_as_focusing()` builds the literal reading (γ_k as the exponent, α disabled).
/// The test "PDT orders the hypotheses' positive rates" trains three logit maps on one ambiguous
/// label and checks con < neu < agg.
///
/// Other losses of this form: SAM2's mask loss (GeNIE's A1 baseline) is one perspective
/// {α 0.25, γ 2, α_FP = α_FN = 0.5, focal weight 20, Tversky weight 1} with `tversky_eps` = 0.5,
/// which is SAM2's Dice with +1 smoothing.
///
/// Parameters (read at every call): `perspectives` (K ≥ 1 of them; see `perspective` for each
/// field's range), `tversky_eps` = 1e-6 > 0.
/// Shapes: logits (B, K, H, W); target (0, 1 or 255 = ignore) and valid (0/1) (B, H, W).
/// `per_image` → (B, K); `value_and_grad` → {(B, K), (B, K, H, W)}; `operator()` → the mean over
/// (B, K) (for L_sem use a strategy, below).
///
/// @code
/// vita::loss::pdt pdt;                                                   // the paper's con/neu/agg
/// auto l_sem = vita::strategy::independent{}(pdt, logits, target, valid);  // Eq. (L_sem): 0-d
/// auto r = vita::strategy::wta{}.value_and_grad(pdt, logits, target);      // WTA over the perspectives
/// @endcode
struct pdt : loss_interface<pdt_formula>
{
    /// The literal reading of the paper: γ_k ∈ {0.2, 0.5, 0.8} as focusing exponents, no class balance.
    static pdt gamma_as_focusing()
    {
        pdt p;
        p.perspectives = {{-1.0, 0.2, 3.0, 0.3}, {-1.0, 0.5, 1.0, 1.0}, {-1.0, 0.8, 0.3, 3.0}};
        return p;
    }

    /// SAM2's mask loss (GeNIE's A1 baseline) as one perspective: 20 · focal(α 0.25, γ 2) + Dice,
    /// with SAM2's +1 smoothing (Tversky α_FP = α_FN = 0.5, ε = 0.5).
    static pdt sam2_mask()
    {
        pdt p;
        p.perspectives = {{0.25, 2.0, 0.5, 0.5, /*focal_weight=*/20.0, /*tversky_weight=*/1.0}};
        p.tversky_eps = 0.5;
        return p;
    }
};

}  // namespace vita::loss
