#pragma once
/// @file
/// The per-pixel mean and population variance of K hypothesis probabilities (ViTA Eq. for
/// \f$\mathbf{P}\f$ and \f$\mathbf{p}_{\text{var}}\f$), the input of every uncertainty measure.

#include <string>

#include <vita/backend/backend.hpp>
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

namespace detail {

/// Checks that `shape` is (K, H, W) or (B, K, H, W) with K >= 2; returns the hypothesis axis (0 or 1).
inline int hypothesis_axis(const shape_t& s, const char* name)
{
    if (s.size() == 3)
        check_rank(s, name, {"K", "H", "W"});
    else if (s.size() == 4)
        check_rank(s, name, {"B", "K", "H", "W"});
    else
        throw shape_error("argument '" + std::string(name) + "' has shape " + to_string(s) +
                          " but expected (K, H, W) or (B, K, H, W)");
    const int axis = static_cast<int>(s.size()) - 3;
    if (s[axis] < 2)
        throw shape_error("argument '" + std::string(name) + "' has shape " + to_string(s) + " with K = " +
                          std::to_string(s[axis]) + " hypotheses but a variance needs K >= 2");
    return axis;
}

/// `hypothesis_axis` of `x`, which must also hold finite values.
template <class B, class X>
int check_hypotheses(const X& x, const char* name)
{
    const int axis = hypothesis_axis(B::shape(x), name);
    check_arg(B::all_finite(x), name, "has NaN or Inf values; expected finite values");
    return axis;
}

template <class B, class P>
auto moments_along(const P& p, int axis)
{
    auto mean = B::mean(p, axis);
    auto variance = B::mean(B::square(B::sub(p, B::expand(mean, axis, p))), axis);
    return hypothesis_moments<decltype(mean)>{std::move(mean), std::move(variance)};
}

}  // namespace detail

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
    const int axis = detail::check_hypotheses<B>(probabilities, "probabilities");
    const double lo = B::item(B::min(probabilities)), hi = B::item(B::max(probabilities));
    check_arg(lo >= 0 && hi <= 1, "probabilities",
              "has values in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]; expected values in [0, 1]");
    return detail::moments_along<B>(probabilities, axis);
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
    const int axis = detail::check_hypotheses<B>(logits, "logits");
    return detail::moments_along<B>(B::sigmoid(logits), axis);
}

}  // namespace vita::uncertainty
