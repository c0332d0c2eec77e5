#pragma once
/// @file
/// An alternative uncertainty measure: the inter-token standard deviation.

#include <vita/backend/backend.hpp>
#include <vita/config.hpp>

namespace vita::uncertainty {

/// Inter-token standard deviation as the uncertainty.
///
/// \f[ u = \sqrt{\mathbf{p}_{\text{var}}} \in [0, \tfrac12] \f]
/// Not in the paper: an alternative to its variance (Section III-D). After the per-image max
/// normalisation it is a concave transform of the variance, so moderate disagreement lowers the
/// confidence more than with the variance, while the most ambiguous pixel still maps to 1 − α.
///
/// Shapes: element-wise on (H, W) or (B, H, W) tensors or scalars, like `variance`. No parameters.
///
/// @code
/// auto m = vita::uncertainty::moments_of_logits(logits);
/// auto u = vita::uncertainty::stddev{}(m.mean, m.variance);
/// @endcode
struct stddev
{
    template <class Mean, class Variance>
    VITA_INLINE auto operator()(const Mean&, const Variance& var) const
    {
        using B = backend_for_t<Variance>;
        return B::sqrt(var);
    }
};

}  // namespace vita::uncertainty
