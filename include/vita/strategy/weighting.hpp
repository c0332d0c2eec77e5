#pragma once
/// @file
/// The common form of the multi-hypothesis strategies that weight K per-hypothesis losses:
/// \f[ \mathcal L = \frac1B\sum_b\sum_k \mathrm{sg}[w_{bk}]\,L_{bk}, \f]
/// with sg the stop-gradient. A strategy is `hypothesis_weighting<Weights>`, where `Weights` is an
/// aggregate of the strategy's parameters that defines `weights(L)` for L of shape (B, K);
/// `hypothesis_weighting` derives from it (so parameters initialise by brace elision,
/// `vita::strategy::amcl{0.5}`) and adds the call operators and the shape checks.
///
/// A strategy combines the (B, K) matrix of any *per-hypothesis loss* — a loss whose
/// `per_image(logits (B, K, H, W), target)` is (B, K): `loss::pdt` (each hypothesis its own
/// perspective), or any pixel or region loss of vita::loss applied to every hypothesis alike. So
/// every strategy over every such loss is one expression:
///
/// @code
/// auto l_sem = vita::strategy::independent{}(vita::loss::pdt{}, logits, target);  // the paper's L_sem
/// auto l_wta = vita::strategy::wta{}(vita::loss::pdt{}, logits, target);          // WTA over the perspectives
/// auto l_mcl = vita::strategy::amcl{0.5}(vita::loss::bce{}, logits, target);       // aMCL over BCE
/// auto r = vita::strategy::amcl{0.5}.value_and_grad(vita::loss::pdt{}, logits, target);  // analytic
/// @endcode
///
/// `value_and_grad(loss, logits, target[, valid])` trains outside autograd: it returns the scalar
/// and \f$\partial\mathcal L/\partial M_{bkhw} = w_{bk}/B\cdot\partial L_{bk}/\partial M_{bkhw}\f$.

#include <utility>

#include <vita/backend/backend.hpp>
#include <vita/backend/check.hpp>
#include <vita/core/check.hpp>
#include <vita/loss/value_and_grad.hpp>

namespace vita::strategy {

/// A strategy's view of one batch: the training scalar and what it is made of, per image and per
/// hypothesis (which hypothesis won, for logging and for the Fig. 4 diversity analysis).
template <class Scalar, class PerImage, class Weights>
struct weighted_losses
{
    Scalar value;        ///< 0-d: (1/B) Σ_b per_image_b, what `operator()` returns
    PerImage per_image;  ///< (B,): Σ_k w_bk L_bk
    Weights weights;     ///< (B, K): w_bk (detached on LibTorch)
};

namespace detail {

template <class X>
void check_losses(const X& per_hypothesis, int min_k = 1)
{
    using B = backend_for_t<X>;
    check_extent_at_least(B::shape(per_hypothesis), "per_hypothesis", {"B", "K"}, 1, min_k, "hypotheses");
    check_finite(per_hypothesis, "per_hypothesis", "finite losses");
}

/// mean_b Σ_k w_bk L_bk.
template <class W, class X>
auto combine(const W& w, const X& per_hypothesis)
{
    using B = backend_for_t<X>;
    return B::mean(B::sum(B::mul(w, per_hypothesis), 1));
}

}  // namespace detail

template <class Weights>
struct hypothesis_weighting : Weights
{
    /// The training scalar for per-image, per-hypothesis losses of shape (B, K).
    template <class X>
    auto operator()(const X& per_hypothesis) const
    {
        using B = backend_for_t<X>;
        detail::check_losses(per_hypothesis);
        return detail::combine(B::stop_gradient(this->weights(per_hypothesis)), per_hypothesis);
    }

    /// The training scalar with its per-image values and the weights, for losses of shape (B, K).
    ///
    /// @code
    /// auto r = vita::strategy::wta{}.breakdown(pdt.per_image(logits, target));
    /// auto winners = r.weights;   // (B, K) one-hot: the hypothesis each image trained
    /// @endcode
    template <class X>
    auto breakdown(const X& per_hypothesis) const
    {
        using B = backend_for_t<X>;
        detail::check_losses(per_hypothesis);
        auto w = B::stop_gradient(this->weights(per_hypothesis));
        auto per_image = B::sum(B::mul(w, per_hypothesis), 1);
        auto value = B::mean(per_image);
        return weighted_losses<decltype(value), decltype(per_image), decltype(w)>{std::move(value), std::move(per_image),
                                                                                  std::move(w)};
    }

    /// The training scalar of a per-hypothesis `loss` on logits (B, K, H, W) and a target.
    template <class Loss, class L, class Y>
    auto operator()(const Loss& loss, const L& logits, const Y& target) const
    {
        return (*this)(loss.per_image(logits, target));
    }
    template <class Loss, class L, class Y, class M>
    auto operator()(const Loss& loss, const L& logits, const Y& target, const M& valid) const
    {
        return (*this)(loss.per_image(logits, target, valid));
    }

    /// The training scalar and its gradient with respect to the logits, for any loss with
    /// `value_and_grad(logits, target)` returning (B, K) values and (B, K, H, W) gradients.
    template <class Loss, class L, class Y>
    auto value_and_grad(const Loss& loss, const L& logits, const Y& target) const
    {
        return finish(loss.value_and_grad(logits, target), logits);
    }
    template <class Loss, class L, class Y, class M>
    auto value_and_grad(const Loss& loss, const L& logits, const Y& target, const M& valid) const
    {
        return finish(loss.value_and_grad(logits, target, valid), logits);
    }

private:
    template <class R, class L>
    auto finish(R r, const L& logits) const
    {
        using B = backend_for_t<L>;
        detail::check_losses(r.value);
        const auto w = B::stop_gradient(this->weights(r.value));
        auto value = detail::combine(w, r.value);
        const double batch = static_cast<double>(B::shape(r.value)[0]);
        auto grad = B::mul(B::expand_trailing(B::div(w, batch), logits), r.grad);
        return loss::value_and_grad_result<decltype(value), decltype(grad)>{std::move(value), std::move(grad)};
    }
};

}  // namespace vita::strategy
