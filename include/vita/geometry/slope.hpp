#pragma once
/// @file
/// Slope risk of one pixel (paper Sec. III-E, Eq. for \f$g^{\text{slope}}\f$).

#include <cmath>

#include <vita/geometry/branchless.hpp>
#include <vita/geometry/vec3.hpp>

namespace vita::geometry {

/// \f[ g^{\text{slope}}_{uv} = \operatorname{clamp}\Big(\big(1 - |\hat{\mathbf n}_{uv}\cdot\mathbf n_{\text{gnd}}|\big)\,
///     \frac{D_{uv}}{\tilde D},\ 0,\ 1\Big) \f]
/// with \f$\hat{\mathbf n} = \mathbf n / \|\mathbf n\|\f$ (`normal` need not be unit; it must be
/// non-zero), `ground_normal` unit, and `depth_ratio` = D/D̃ computed on inverse depth (so that it
/// "downweights distant regions" as the paper intends; see <vita/geometry/depth_kind.hpp>).
/// The absolute value makes the risk independent of the normals' orientation. Branch-free
/// (<vita/geometry/branchless.hpp>).
///
/// @code
/// double g = vita::geometry::slope_risk(n, plane.normal, d / median_d);
/// @endcode
template <class T>
VITA_INLINE T slope_risk(const basic_vec3<T>& normal, const basic_vec3<T>& ground_normal, T depth_ratio)
{
    const T cosine = std::abs(dot(normal, ground_normal)) * detail::reciprocal_sqrt(squared_norm(normal));
    return detail::clamp((T(1) - cosine) * depth_ratio, T(0), T(1));
}

}  // namespace vita::geometry
