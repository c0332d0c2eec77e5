#pragma once
/// @file
/// Winner-takes-all over K hypotheses, per image and per pixel.

#include <utility>

#include <vita/backend/backend.hpp>
#include <vita/backend/check.hpp>
#include <vita/core/check.hpp>
#include <vita/loss/reduction.hpp>
#include <vita/loss/value_and_grad.hpp>
#include <vita/strategy/weighting.hpp>

namespace vita::strategy {

/// Winner-takes-all per image: only the hypothesis with the lowest loss is trained.
///
/// \f[ w_{bk} = \mathrm{sg}\big[\mathbb 1(k = \arg\min_j L_{bj})\big],\qquad
///     \mathcal L = \frac1B\sum_b \min_k L_{bk}. \f]
/// Ties go to the first hypothesis. Paper: the WTA baseline of Fig. (fig:pdt a) and SAM's
/// multimask training (argmin over the mask tokens).
///
/// Shapes: `per_hypothesis` (B, K) → a 0-d value.
///
/// @code
/// auto total = vita::strategy::wta{}(per_hypothesis_losses);
/// @endcode
struct wta_weights
{
    template <class X>
    auto weights(const X& per_hypothesis) const
    {
        return backend_for_t<X>::one_hot_argmin(per_hypothesis, 1);
    }
};

/// The user-facing strategy (see wta_weights for the formula and parameters).
using wta = hypothesis_weighting<wta_weights>;

/// Winner-takes-all per pixel: at every pixel only the hypothesis with the lowest pixel loss is trained.
///
/// \f[ \mathcal L = \frac1B\sum_b \frac{1}{n_b}\sum_{hw \in \text{valid}_b} \min_k \ell_{bkhw}, \f]
/// with \f$n_b\f$ = max(1, #valid pixels of image b). Ties go to the first hypothesis.
///
/// Shapes: `pixel_losses` (B, K, H, W), `valid` (B, H, W) of 0/1 (optional) → a 0-d value.
/// With a pixel-wise loss (one with `pixelwise` and `pixelwise_grad`: bce, focal, smooth_l1) and
/// logits (B, K, H, W), `(loss, logits, target[, valid])` prepares the target (B, H, W) as the loss
/// does (ignore label, validity), and `value_and_grad` gives
/// \f$\partial\mathcal L/\partial M_{bkhw} = \mathrm{sg}[w_{bkhw}]\,v_{bhw}/(B\,n_b)\cdot\partial\ell_{bkhw}/\partial M_{bkhw}\f$.
///
/// @code
/// auto l = vita::strategy::wta_per_pixel{}(vita::loss::bce{}.pixelwise(logits, target_bkhw));
/// auto r = vita::strategy::wta_per_pixel{}.value_and_grad(vita::loss::bce{}, logits, target);  // analytic
/// @endcode
struct wta_per_pixel
{
    template <class X>
    auto weights(const X& pixel_losses) const
    {
        return backend_for_t<X>::one_hot_argmin(pixel_losses, 1);
    }

    template <class X>
    auto operator()(const X& pixel_losses) const
    {
        using B = backend_for_t<X>;
        check(pixel_losses);
        const auto w = B::stop_gradient(weights(pixel_losses));
        return B::mean(B::mean(B::mean(B::sum(B::mul(w, pixel_losses), 1), -1), -1));
    }

    template <class X, class M>
    auto operator()(const X& pixel_losses, const M& valid) const
    {
        using B = backend_for_t<X>;
        check(pixel_losses);
        const auto w = B::stop_gradient(weights(pixel_losses));
        const auto best = B::sum(B::mul(w, pixel_losses), 1);  // (B, H, W)
        check_same_shape(B::shape(valid), "valid", B::shape(best), "pixel_losses without K");
        return B::mean(loss::mean_over_valid(best, valid));
    }

    /// The training scalar of a pixel-wise `loss` on logits (B, K, H, W) and a target (B, H, W).
    template <class Loss, class L, class Y>
    auto operator()(const Loss& loss, const L& logits, const Y& target) const
    {
        return winners(loss, logits, target, static_cast<const Y*>(nullptr)).value;
    }
    template <class Loss, class L, class Y, class M>
    auto operator()(const Loss& loss, const L& logits, const Y& target, const M& valid) const
    {
        return winners(loss, logits, target, &valid).value;
    }

    /// The training scalar and its gradient with respect to the logits.
    template <class Loss, class L, class Y>
    auto value_and_grad(const Loss& loss, const L& logits, const Y& target) const
    {
        return with_grad(loss, logits, winners(loss, logits, target, static_cast<const Y*>(nullptr)));
    }
    template <class Loss, class L, class Y, class M>
    auto value_and_grad(const Loss& loss, const L& logits, const Y& target, const M& valid) const
    {
        return with_grad(loss, logits, winners(loss, logits, target, &valid));
    }

private:
    template <class In, class W, class V>
    struct winner_pass
    {
        In in;    ///< the prepared target and validity, (B, K, H, W)
        W w;      ///< the one-hot winners, (B, K, H, W)
        V value;  ///< the training scalar
    };

    template <class Loss, class L, class Y, class M>
    auto winners(const Loss& loss, const L& logits, const Y& target, const M* valid) const
    {
        using B = backend_for_t<L>;
        check_rank(B::shape(logits), "logits", {"B", "K", "H", "W"});
        loss.check();
        auto in = Loss::target_type::prepare(logits, target, valid);  // the same for every hypothesis
        const auto pixel_losses = loss.pixelwise(logits, in.target);
        check(pixel_losses);
        auto w = B::stop_gradient(weights(pixel_losses));
        auto value = B::mean(loss::mean_over_valid(B::sum(B::mul(w, pixel_losses), 1), B::select(in.valid, 1, 0)));
        return winner_pass<decltype(in), decltype(w), decltype(value)>{std::move(in), std::move(w), std::move(value)};
    }

    template <class Loss, class L, class Pass>
    static auto with_grad(const Loss& loss, const L& logits, Pass pass)
    {
        using B = backend_for_t<L>;
        const double batch = static_cast<double>(B::shape(logits)[0]);
        auto grad = B::div(loss::mean_over_valid_grad(B::mul(pass.w, loss.pixelwise_grad(logits, pass.in.target)),
                                                      pass.in.valid),
                           batch);
        return loss::value_and_grad_result<decltype(pass.value), decltype(grad)>{std::move(pass.value), std::move(grad)};
    }

    template <class X>
    static void check(const X& pixel_losses)
    {
        using B = backend_for_t<X>;
        check_rank(B::shape(pixel_losses), "pixel_losses", {"B", "K", "H", "W"});
        check_finite(pixel_losses, "pixel_losses", "finite losses");
    }
};

}  // namespace vita::strategy
