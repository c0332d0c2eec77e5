#pragma once
/// @file
/// The common form of the multi-hypothesis strategies that weight K per-hypothesis losses:
/// \f[ \mathcal L = \frac1B\sum_b\sum_k \mathrm{sg}[w_{bk}]\,L_{bk}, \f]
/// with sg the stop-gradient. A strategy is `hypothesis_weighting<Weights>`, where `Weights` is an
/// aggregate of the strategy's parameters that defines `weights(L)` for L of shape (B, K);
/// `hypothesis_weighting` derives from it (so parameters initialise by brace elision,
/// `vita::strategy::amcl{0.5}`) and adds the call operator, the shape checks and
/// `value_and_grad(loss, logits, target[, valid])`, which trains outside autograd: it returns the
/// scalar and \f$\partial\mathcal L/\partial M_{bkhw} = w_{bk}/B\cdot\partial L_{bk}/\partial M_{bkhw}\f$.

#include <utility>

#include <vita/backend/backend.hpp>
#include <vita/core/check.hpp>
#include <vita/loss/reduction.hpp>

namespace vita::strategy {

namespace detail {

template <class X>
void check_losses(const X& per_hypothesis, int min_k = 1)
{
    using B = backend_for_t<X>;
    const auto s = B::shape(per_hypothesis);
    check_rank(s, "per_hypothesis", {"B", "K"});
    if (s.size() != 2 || s.back() < min_k)
        throw shape_error("argument 'per_hypothesis' has shape " + to_string(s) + " but expected K >= " +
                          std::to_string(min_k) + " hypotheses");
    check_arg(B::all_finite(per_hypothesis), "per_hypothesis", "contains NaN or Inf; expected finite losses");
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
