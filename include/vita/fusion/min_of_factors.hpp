#pragma once
/// @file
/// Fusion by the weakest factor.

#include <vita/backend/backend.hpp>
#include <vita/config.hpp>
#include <vita/fusion/detail/check_factors.hpp>

namespace vita::fusion {

/// The smallest of the four safety factors.
///
/// \f[ \mathbf{T} = \min\bigl(\mathbf{C},\ \mathbf{P},\ 1 - \mathbf{R}_{\text{slope}},\ 1 - \mathbf{R}_{\text{elev}}\bigr) \f]
/// Not in the paper: an alternative to its conservative product (Section III-F) that takes "a
/// single source of hazard suffices to suppress the overall score" literally. The two risks are
/// kept apart rather than averaged, so one risk of 1 gives T = 0 (the product only halves it),
/// while agreeing factors are not compounded (0.9 and 0.9 give 0.9, the product 0.81).
///
/// Shapes: as `conservative_product`. No parameters.
///
/// @code
/// auto t = vita::fusion::min_of_factors{}(c, p, r_slope, r_elev);
/// float ti = vita::fusion::min_of_factors{}(0.9f, 0.8f, 0.3f, 0.0f);   // 0.7
/// @endcode
struct min_of_factors
{
    template <class C, class P, class S, class E>
    VITA_INLINE auto operator()(const C& confidence, const P& p, const S& r_slope, const E& r_elev) const
    {
        using B = backend_for_t<C>;
        detail::check_factors(confidence, p, r_slope, r_elev);
        const auto semantic = B::minimum(confidence, p);
        const auto geometric = B::sub(1.0, B::maximum(r_slope, r_elev));
        return B::minimum(semantic, geometric);
    }
};

}  // namespace vita::fusion
