#pragma once
/// @file
/// The per-pixel mean and population variance of K hypothesis probabilities (ViTA Eq. for
/// \f$\mathbf{P}\f$ and \f$\mathbf{p}_{\text{var}}\f$), the input of every uncertainty measure.

#include <string>

#include <vita/backend/backend.hpp>
#include <vita/backend/check.hpp>
#include <vita/backend/lazy.hpp>
#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/core/shape.hpp>

namespace vita::uncertainty {

/// The two moments over the hypothesis axis: `mean` is \f$\mathbf{P}\f$, `variance` is
/// \f$\mathbf{p}_{\text{var}}\f$. Both have shape (H, W) or (B, H, W).
template <class X>
struct hypothesis_moments
{
    X mean;
    X variance;
};

/// The hypothesis axis of K maps: 0 for (K, H, W), 1 for (B, K, H, W). Throws `vita::shape_error`
/// naming `name` for another rank, an empty extent or K < 2 (a variance needs two hypotheses).
///
/// @code
/// const int axis = vita::uncertainty::hypothesis_axis(B::shape(logits), "logits");
/// @endcode
inline int hypothesis_axis(const shape_t& s, const char* name)
{
    const int layout = check_rank_one_of(s, name, {{"K", "H", "W"}, {"B", "K", "H", "W"}});
    if (layout == 0)
        check_extent_at_least(s, name, {"K", "H", "W"}, 0, 2, "a variance needs K >= 2 hypotheses");
    else
        check_extent_at_least(s, name, {"B", "K", "H", "W"}, 1, 2, "a variance needs K >= 2 hypotheses");
    return layout;
}

/// The two moments of probabilities `p` along `axis`, without checks (for a caller that checked
/// its input, such as <vita/pipeline/postprocess.hpp>): the formula of `moments_of_probabilities`.
/// `p` may be lazy (<vita/backend/lazy.hpp>), such as σ of the logits: it is evaluated once, and
/// the moments are lazy values then, else values of p's backend.
template <class P>
auto moments_along(const P& p, int axis)
{
    using L = backend_for_t<decltype(vita::lazy(p))>;
    const auto probabilities = L::eval(vita::lazy(p));  // read twice below: evaluated once
    auto mean = L::mean(probabilities, axis);
    auto variance = L::mean(square(probabilities - L::expand(mean, axis, probabilities)), axis);
    return hypothesis_moments<decltype(like_input<P>(mean))>{like_input<P>(std::move(mean)),
                                                              like_input<P>(std::move(variance))};
}

/// Mean and population variance over K hypothesis probabilities.
///
/// \f[ \mathbf{P} = \frac{1}{K}\sum_k p_k,\qquad
///     \mathbf{p}_{\text{var}} = \frac{1}{K}\sum_k (p_k - \mathbf{P})^2 \f]
/// Paper: Section III-D, "Uncertainty Estimation" (with \f$p_k = \sigma(\mathbf{M}_k)\f$, \f$N_s = K = 3\f$).
/// The variance is the population one (divided by K, not K − 1), as in the paper.
///
/// Shapes: `probabilities` is (K, H, W) or (B, K, H, W) with K >= 2, values in [0, 1]; the
/// moments are (H, W) or (B, H, W). Throws `vita::shape_error` for another rank or K < 2 and
/// `vita::argument_error` for NaN/Inf or values outside [0, 1].
///
/// @code
/// auto m = vita::uncertainty::moments_of_probabilities(p);   // p: (3, H, W)
/// auto mean = m.mean, var = m.variance;                      // (H, W) each
/// @endcode
template <class Probabilities>
auto moments_of_probabilities(const Probabilities& probabilities)
{
    using B = backend_for_t<Probabilities>;
    const int axis = hypothesis_axis(B::shape(probabilities), "probabilities");
    check_finite(probabilities, "probabilities");
    const double lo = B::item(B::min(probabilities)), hi = B::item(B::max(probabilities));
    check_arg(lo >= 0 && hi <= 1, "probabilities",
              "has values in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]; expected values in [0, 1]");
    return moments_along(probabilities, axis);
}

/// Mean and population variance of \f$\sigma(\mathbf{M}_k)\f$ over K hypothesis logit maps.
///
/// \f[ \mathbf{P} = \frac{1}{K}\sum_k \sigma(\mathbf{M}_k),\qquad
///     \mathbf{p}_{\text{var}} = \frac{1}{K}\sum_k \bigl(\sigma(\mathbf{M}_k) - \mathbf{P}\bigr)^2 \f]
/// Paper: Section III-D, "Uncertainty Estimation".
///
/// Shapes: `logits` is (K, H, W) or (B, K, H, W) with K >= 2; the moments are (H, W) or
/// (B, H, W). Throws `vita::shape_error` for another rank or K < 2 and `vita::argument_error`
/// for NaN/Inf logits. Any finite logit is fine (σ is evaluated without overflow).
///
/// @code
/// auto m = vita::uncertainty::moments_of_logits(mask_logits);   // (3, H, W) → (H, W)
/// @endcode
template <class Logits>
auto moments_of_logits(const Logits& logits)
{
    using B = backend_for_t<Logits>;
    const int axis = hypothesis_axis(B::shape(logits), "logits");
    check_finite(logits, "logits");
    auto m = moments_along(sigmoid(vita::lazy(logits)), axis);
    return hypothesis_moments<decltype(like_input<Logits>(m.mean))>{like_input<Logits>(std::move(m.mean)),
                                                                    like_input<Logits>(std::move(m.variance))};
}

}  // namespace vita::uncertainty
