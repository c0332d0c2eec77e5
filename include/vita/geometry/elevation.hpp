#pragma once
/// @file
/// Elevation risk of one pixel (paper Sec. III-D, Eq. for \f$h_{uv}\f$ and \f$g^{\text{elev}}\f$).

#include <cmath>

namespace vita::geometry {

/// \f[ h_{uv} = (\mathbf x_{uv}\cdot\mathbf n_{\text{gnd}} - b)^+,\qquad g^{\text{elev}}_{uv} = 1 - e^{-\beta h_{uv}} \in [0, 1) \f]
/// `signed_height` is \f$\mathbf x\cdot\mathbf n_{\text{gnd}} - b\f$ with the plane oriented so that
/// "above" is the camera side (<vita/geometry/backproject.hpp>); points below the plane get 0.
/// `beta` > 0, the paper's sensitivity β = 3. h is in the units of the points, which the median
/// scale normalisation fixes (<vita/geometry/pseudo_labels.hpp>): for `pseudo_3d` the d-axis unit
/// is the median inverse depth, for `pinhole` the length unit is 1/median(1/z). β = 3 gives
/// g = 0.26 at h = 0.1, 0.78 at h = 0.5 and 0.95 at h = 1.
///
/// @code
/// double g = vita::geometry::elevation_risk(plane.signed_distance(x), 3.0);
/// @endcode
template <class T>
T elevation_risk(T signed_height, T beta)
{
    const T x = beta * signed_height;
    if (!(x > T(0)))
        return T(0);
    // Ground pixels sit at h ≈ 0 up to rounding; there 1 − e^{−x} = x − x²/2 + x³/6 to within
    // x⁴/24 < 5·10⁻¹⁴, which spares the library call for about half of all ground pixels.
    if (x < T(1e-3))
        return x * (T(1) - x * (T(0.5) - x * T(1.0 / 6)));
    return -std::expm1(-x);
}

}  // namespace vita::geometry
