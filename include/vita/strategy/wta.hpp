#pragma once
/// @file
/// Winner-takes-all over K hypotheses, per image and per pixel.

#include <utility>

#include <vita/backend/backend.hpp>
#include <vita/core/check.hpp>
#include <vita/loss/reduction.hpp>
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
///
/// @code
/// auto l = vita::strategy::wta_per_pixel{}(vita::loss::bce{}.pixelwise(logits, target_bkhw));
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
        return B::mean(loss::detail::mean_over_valid(best, valid));
    }

private:
    template <class X>
    static void check(const X& pixel_losses)
    {
        using B = backend_for_t<X>;
        check_rank(B::shape(pixel_losses), "pixel_losses", {"B", "K", "H", "W"});
        check_arg(B::all_finite(pixel_losses), "pixel_losses", "contains NaN or Inf; expected finite losses");
    }
};

}  // namespace vita::strategy
