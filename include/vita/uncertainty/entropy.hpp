#pragma once
/// @file
/// An alternative uncertainty measure: the binary entropy of the mean probability.

#include <vita/backend/backend.hpp>
#include <vita/config.hpp>

namespace vita::uncertainty {

/// Binary entropy (in nats) of the mean traversability probability as the uncertainty.
///
/// \f[ u = H(\mathbf{P}) = -\mathbf{P}\ln\mathbf{P} - (1-\mathbf{P})\ln(1-\mathbf{P}) \in [0, \ln 2],
///     \qquad 0 \ln 0 := 0 \f]
/// Not in the paper: the classical predictive-entropy alternative to its inter-token variance
/// (Section III-D). It measures total (aleatoric + epistemic) uncertainty: it is high wherever
/// \f$\mathbf{P} \approx \tfrac12\f$, even when all K tokens agree, whereas the variance is zero
/// whenever they agree. The unit is irrelevant after the per-image max normalisation.
///
/// Shapes: element-wise on (H, W) or (B, H, W) tensors or scalars, like `variance`. No parameters.
/// \f$\mathbf{P} \in \{0, 1\}\f$ gives exactly 0 (the logarithm's argument is floored at 1e-30,
/// which only matters where it is multiplied by 0).
///
/// @code
/// auto m = vita::uncertainty::moments_of_logits(logits);
/// auto u = vita::uncertainty::entropy{}(m.mean, m.variance);
/// @endcode
struct entropy
{
    template <class Mean, class Variance>
    VITA_INLINE auto operator()(const Mean& mean, const Variance&) const
    {
        using B = backend_for_t<Mean>;
        constexpr double floor = 1e-30;  // a normal number in float and double: log stays finite
        const auto q = B::sub(1.0, mean);
        const auto plogp = B::mul(mean, B::log(B::maximum(mean, floor)));
        const auto qlogq = B::mul(q, B::log(B::maximum(q, floor)));
        return B::neg(B::add(plogp, qlogq));
    }
};

}  // namespace vita::uncertainty
