#pragma once
/// @file
/// The paper's fusion of semantic confidence and geometric risk.

#include <vita/backend/backend.hpp>
#include <vita/config.hpp>
#include <vita/fusion/detail/check_factors.hpp>

namespace vita::fusion {

/// Conservative probability multiplication (the paper's traversability score).
///
/// \f[ \mathbf{T} = \mathbf{C}\cdot\mathbf{P}\cdot\Bigl(1 - \frac{\mathbf{R}_{\text{slope}} + \mathbf{R}_{\text{elev}}}{2}\Bigr) \f]
/// Paper: Section III-F, "Traversability Score Fusion". T is high only when the semantic branch
/// predicts traversable (P), the tokens agree (C) and the geometric risk is small.
///
/// A fusion policy is an element-wise call `T = policy(confidence, p, r_slope, r_elev)` written with
/// `B::` primitives, so it runs on tensors of any backend and on single `float`/`double` pixels
/// (the fused pass of <vita/pipeline/postprocess.hpp>). `min_of_factors`,
/// `weighted_geometric_mean` and `semantic_only` are the alternatives; any struct with this call
/// operator is one too (examples/02_custom_fusion_policy.cpp).
///
/// Shapes: the four arguments have one shape, (H, W) or (B, H, W) or scalars, values in [0, 1];
/// returns that shape, values in [0, 1]. Throws `vita::shape_error` naming a mismatched argument.
/// No parameters.
///
/// @code
/// auto t = vita::fusion::conservative_product{}(c, p, r_slope, r_elev);
/// float ti = vita::fusion::conservative_product{}(0.9f, 0.8f, 0.2f, 0.0f);   // 0.648
/// @endcode
struct conservative_product
{
    template <class C, class P, class S, class E>
    VITA_INLINE auto operator()(const C& confidence, const P& p, const S& r_slope, const E& r_elev) const
    {
        using B = backend_for_t<C>;
        detail::check_factors(confidence, p, r_slope, r_elev);
        const auto geometric = B::sub(1.0, B::mul(B::add(r_slope, r_elev), 0.5));
        return B::mul(B::mul(confidence, p), geometric);
    }
};

}  // namespace vita::fusion
