#pragma once
/// @file
/// Perspective-diversified training (PDT), the paper's multi-hypothesis strategy.

#include <array>
#include <utility>
#include <vector>

#include <vita/backend/backend.hpp>
#include <vita/core/check.hpp>
#include <vita/loss/focal.hpp>
#include <vita/loss/reduction.hpp>
#include <vita/loss/tversky.hpp>

namespace vita::strategy {

/// One hypothesis' perspective: the parameters of its focal and Tversky terms.
struct perspective
{
    double focal_alpha = 0.5;  ///< focal class balance α ∈ [0, 1] (weight of the positive class)
    double focal_gamma = 2.0;  ///< focal focusing exponent γ ≥ 0
    double alpha_fp = 1.0;     ///< Tversky false-positive weight
    double alpha_fn = 1.0;     ///< Tversky false-negative weight
};

/// PDT: every hypothesis k is supervised through its own perspective on conservativeness.
///
/// \f[ \mathcal L_k = \mathcal L_{focal}(M_k, Y;\,\alpha_k, \gamma_k)
///       + \mathcal L_{Tversky}(M_k, Y;\,\alpha^{FP}_k, \alpha^{FN}_k),\qquad
///     \mathcal L_{sem} = \frac1B\sum_b\sum_k \mathcal L_{bk}. \f]
/// Paper: Eqs. (L_k), (Tversky) and (L_sem), Sec. III-D; defaults from Sec. IV-B:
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
/// Parameters: `perspectives` (K of them; the logits must have K hypotheses), `tversky_eps` = 1e-6.
/// Shapes: logits (B, K, H, W); target (0, 1 or 255 = ignore) and valid (B, H, W).
///
/// @code
/// vita::strategy::pdt pdt;                         // the paper's con/neu/agg
/// auto loss = pdt(logits, target);                 // 0-d, differentiable on torch
/// auto [value, grad] = pdt.value_and_grad(logits, target);   // analytic gradient (Eigen, xtensor)
/// @endcode
struct pdt
{
    std::vector<perspective> perspectives = {{0.2, 2.0, 3.0, 0.3}, {0.5, 2.0, 1.0, 1.0}, {0.8, 2.0, 0.3, 3.0}};
    double tversky_eps = 1e-6;

    /// The literal reading of the paper: γ_k ∈ {0.2, 0.5, 0.8} as focusing exponents, no class balance.
    static pdt gamma_as_focusing()
    {
        pdt p;
        p.perspectives = {{-1.0, 0.2, 3.0, 0.3}, {-1.0, 0.5, 1.0, 1.0}, {-1.0, 0.8, 0.3, 3.0}};
        return p;
    }

    /// Per-image, per-hypothesis losses \f$\mathcal L_{bk}\f$: shape (B, K).
    template <class L, class Y>
    auto per_hypothesis(const L& logits, const Y& target) const
    {
        return per_hypothesis_impl(logits, target, static_cast<const Y*>(nullptr));
    }
    template <class L, class Y, class M>
    auto per_hypothesis(const L& logits, const Y& target, const M& valid) const
    {
        return per_hypothesis_impl(logits, target, &valid);
    }

    /// \f$\mathcal L_{sem}\f$: a 0-d value (differentiable on the torch backend).
    template <class L, class Y>
    auto operator()(const L& logits, const Y& target) const
    {
        using B = backend_for_t<L>;
        return B::mean(B::sum(per_hypothesis(logits, target), 1));
    }
    template <class L, class Y, class M>
    auto operator()(const L& logits, const Y& target, const M& valid) const
    {
        using B = backend_for_t<L>;
        return B::mean(B::sum(per_hypothesis(logits, target, valid), 1));
    }

    /// \f$\mathcal L_{sem}\f$ and its analytic gradient with respect to the logits (B, K, H, W).
    template <class L, class Y>
    auto value_and_grad(const L& logits, const Y& target) const
    {
        return value_and_grad_impl(logits, target, static_cast<const Y*>(nullptr));
    }
    template <class L, class Y, class M>
    auto value_and_grad(const L& logits, const Y& target, const M& valid) const
    {
        return value_and_grad_impl(logits, target, &valid);
    }

private:
    loss::focal focal_of(const perspective& p) const { return loss::focal{p.focal_alpha, p.focal_gamma}; }
    loss::tversky tversky_of(const perspective& p) const { return loss::tversky{p.alpha_fp, p.alpha_fn, tversky_eps}; }

    template <class L>
    void check(const L& logits) const
    {
        using B = backend_for_t<L>;
        const auto s = B::shape(logits);
        check_rank(s, "logits", {"B", "K", "H", "W"});
        if (s[1] != static_cast<std::int64_t>(perspectives.size()))
            throw shape_error("argument 'logits' has shape " + to_string(s) + " but PDT has " +
                              std::to_string(perspectives.size()) + " perspectives; expected K = " +
                              std::to_string(perspectives.size()));
    }

    template <class X, class Y, class M>
    static auto term(const X& x, const Y& target, const M* valid, const loss::focal& f, const loss::tversky& t)
    {
        using B = backend_for_t<X>;
        if (valid)
            return B::add(f.per_image(x, target, *valid), t.per_image(x, target, *valid));
        return B::add(f.per_image(x, target), t.per_image(x, target));
    }

    template <class L, class Y, class M>
    auto per_hypothesis_impl(const L& logits, const Y& target, const M* valid) const
    {
        using B = backend_for_t<L>;
        check(logits);
        using part_t = decltype(term(B::select(logits, 1, 0), target, valid, loss::focal{}, loss::tversky{}));
        std::vector<part_t> parts;
        for (std::size_t k = 0; k < perspectives.size(); ++k)
            parts.push_back(term(B::select(logits, 1, static_cast<std::int64_t>(k)), target, valid,
                                 focal_of(perspectives[k]), tversky_of(perspectives[k])));
        return B::stack(parts, 1);
    }

    template <class X, class Y, class M>
    static auto term_grad(const X& x, const Y& target, const M* valid, const loss::focal& f, const loss::tversky& t)
    {
        using B = backend_for_t<X>;
        auto a = valid ? f.value_and_grad(x, target, *valid) : f.value_and_grad(x, target);
        auto b = valid ? t.value_and_grad(x, target, *valid) : t.value_and_grad(x, target);
        return std::make_pair(B::add(a.value, b.value), B::add(a.grad, b.grad));
    }

    template <class L, class Y, class M>
    auto value_and_grad_impl(const L& logits, const Y& target, const M* valid) const
    {
        using B = backend_for_t<L>;
        check(logits);
        using pair_t = decltype(term_grad(B::select(logits, 1, 0), target, valid, loss::focal{}, loss::tversky{}));
        std::vector<typename pair_t::first_type> values;
        std::vector<typename pair_t::second_type> grads;
        for (std::size_t k = 0; k < perspectives.size(); ++k) {
            auto [v, g] = term_grad(B::select(logits, 1, static_cast<std::int64_t>(k)), target, valid,
                                    focal_of(perspectives[k]), tversky_of(perspectives[k]));
            values.push_back(std::move(v));
            grads.push_back(std::move(g));
        }
        auto value = B::mean(B::sum(B::stack(values, 1), 1));
        const double batch = static_cast<double>(B::shape(logits)[0]);
        auto grad = B::div(B::stack(grads, 1), batch);
        return loss::value_and_grad_result<decltype(value), decltype(grad)>{std::move(value), std::move(grad)};
    }
};

}  // namespace vita::strategy
