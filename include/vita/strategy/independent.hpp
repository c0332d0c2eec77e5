#pragma once
/// @file
/// Every hypothesis trained on its own loss: the plain sum over K.

#include <vita/backend/backend.hpp>
#include <vita/strategy/weighting.hpp>

namespace vita::strategy {

/// Independent training of K hypotheses: \f$w_{bk} = 1\f$, so \f$\mathcal L = \frac1B\sum_b\sum_k L_{bk}\f$.
/// Paper: \f$\mathcal L_{sem} = \mathcal L_{con} + \mathcal L_{neu} + \mathcal L_{agg}\f$ (Eq. L_sem, Sec. III-D)
/// is this strategy over the per-hypothesis loss `loss::pdt`: `independent{}(loss::pdt{}, logits, target)`.
///
/// Shapes: `per_hypothesis` (B, K) → a 0-d value.
///
/// @code
/// auto total = vita::strategy::independent{}(per_hypothesis_losses);
/// @endcode
struct independent_weights
{
    template <class X>
    auto weights(const X& per_hypothesis) const
    {
        return backend_for_t<X>::full_like(per_hypothesis, 1.0);
    }
};

/// The user-facing strategy (see independent_weights for the formula and parameters).
using independent = hypothesis_weighting<independent_weights>;

}  // namespace vita::strategy
