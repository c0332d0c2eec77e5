#pragma once
/// @file
/// The paper's uncertainty measure: the inter-token variance itself.

#include <vita/backend/backend.hpp>
#include <vita/config.hpp>

namespace vita::uncertainty {

/// Inter-token variance as the uncertainty (the paper's choice).
///
/// \f[ u = \mathbf{p}_{\text{var}} = \frac{1}{K}\sum_k \bigl(\sigma(\mathbf{M}_k) - \mathbf{P}\bigr)^2
///     \in [0, \tfrac14] \f]
/// Paper: Section III-D, "Uncertainty Estimation" — regions where the conservative and aggressive
/// tokens disagree produce high variance.
///
/// An uncertainty measure is an element-wise policy of the two hypothesis moments
/// (<vita/uncertainty/moments.hpp>): `u = measure(mean, variance)`, written with `B::` primitives, so
/// that it runs on tensors of any backend and on single `float`/`double` pixels (the fused pass of
/// <vita/pipeline/postprocess.hpp>). `stddev` and `entropy` are the alternatives; any struct with
/// this call operator is one too.
///
/// Shapes: `mean` and `variance` are (H, W) or (B, H, W) (or scalars); returns the same shape.
/// No parameters.
///
/// @code
/// auto m = vita::uncertainty::moments_of_logits(logits);
/// auto u = vita::uncertainty::variance{}(m.mean, m.variance);
/// @endcode
struct variance
{
    template <class Mean, class Variance>
    VITA_INLINE auto operator()(const Mean&, const Variance& var) const
    {
        using B = backend_for_t<Variance>;
        return B::eval(var);
    }
};

}  // namespace vita::uncertainty
