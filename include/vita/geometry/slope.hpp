#pragma once
/// @file
/// Slope risk of one pixel (paper Sec. III-D, Eq. for \f$g^{\text{slope}}\f$).

#include <algorithm>
#include <cmath>

#include <vita/geometry/vec3.hpp>

namespace vita::geometry {

/// \f[ g^{\text{slope}}_{uv} = \operatorname{clamp}\Big(\big(1 - |\hat{\mathbf n}_{uv}\cdot\mathbf n_{\text{gnd}}|\big)\,
///     \frac{D_{uv}}{\tilde D},\ 0,\ 1\Big) \f]
/// with \f$\hat{\mathbf n} = \mathbf n / \|\mathbf n\|\f$ (`normal` need not be unit; it must be
/// non-zero), `ground_normal` unit, and `depth_ratio` = D/D̃ computed on inverse depth (so that it
/// "downweights distant regions" as the paper intends; see <vita/geometry/depth_kind.hpp>).
/// The absolute value makes the risk independent of the normals' orientation.
///
/// @code
/// double g = vita::geometry::slope_risk(n, plane.normal, d / median_d);
/// @endcode
inline double slope_risk(const vec3& normal, const vec3& ground_normal, double depth_ratio)
{
    const double cosine = std::abs(dot(normal, ground_normal)) / norm(normal);
    return std::clamp((1.0 - cosine) * depth_ratio, 0.0, 1.0);
}

}  // namespace vita::geometry
