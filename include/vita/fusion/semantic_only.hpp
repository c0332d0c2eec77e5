#pragma once
/// @file
/// Fusion without the geometric branch.

#include <vita/backend/backend.hpp>
#include <vita/config.hpp>
#include <vita/fusion/detail/check_factors.hpp>

namespace vita::fusion {

/// The uncertainty-weighted semantic score alone; the geometric risks are ignored.
///
/// \f[ \mathbf{T} = \mathbf{C}\cdot\mathbf{P} \f]
/// Paper: the ablation without geometric distillation (A2 of Table "Ablation study": semantic
/// uncertainty only), i.e. Section III-F's product with \f$\mathbf{R}_{\text{slope}} = \mathbf{R}_{\text{elev}} = 0\f$. It keeps the four-argument call of every
/// fusion policy so that it swaps in without other changes; the risks are still shape-checked.
///
/// Shapes: as `conservative_product`. No parameters.
///
/// @code
/// auto t = vita::fusion::semantic_only{}(c, p, r_slope, r_elev);
/// float ti = vita::fusion::semantic_only{}(0.9f, 0.8f, 1.0f, 1.0f);   // 0.72
/// @endcode
struct semantic_only
{
    template <class C, class P, class S, class E>
    VITA_INLINE auto operator()(const C& confidence, const P& p, const S& r_slope, const E& r_elev) const
    {
        using B = backend_for_t<C>;
        detail::check_factors(confidence, p, r_slope, r_elev);
        return B::mul(confidence, p);
    }
};

}  // namespace vita::fusion
