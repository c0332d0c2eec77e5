#pragma once
/// @file
/// Elevation risk of one pixel (paper Sec. III-E, Eq. for \f$h_{uv}\f$ and \f$g^{\text{elev}}\f$).

#include <limits>

#include <vita/geometry/branchless.hpp>

namespace vita::geometry {

/// \f[ h_{uv} = (\mathbf x_{uv}\cdot\mathbf n_{\text{gnd}} - b)^+,\qquad g^{\text{elev}}_{uv} = 1 - e^{-\beta h_{uv}} \in [0, 1) \f]
/// `signed_height` is \f$\mathbf x\cdot\mathbf n_{\text{gnd}} - b\f$ with the plane oriented so that
/// "above" is the camera side (<vita/geometry/backproject.hpp>); points below the plane get 0.
/// `beta` > 0, the paper's sensitivity β = 3. h is in the units of the points, which the median
/// scale normalisation fixes (<vita/geometry/pseudo_labels.hpp>): for `pseudo_3d` the d-axis unit
/// is the median inverse depth, for `pinhole` the length unit is 1/median(1/z). β = 3 gives
/// g = 0.26 at h = 0.1, 0.78 at h = 0.5 and 0.95 at h = 1. Branch-free (<vita/geometry/branchless.hpp>).
///
/// @code
/// double g = vita::geometry::elevation_risk(plane.signed_distance(x), 3.0);
/// @endcode
template <class T>
VITA_INLINE T elevation_risk(T signed_height, T beta)
{
    return detail::one_minus_exp_neg(beta * detail::clamp(signed_height, T(0), std::numeric_limits<T>::max()));
}

}  // namespace vita::geometry
