#pragma once
/// @file
/// What a depth map holds (depth or inverse depth) and the conversion to the inverse depth that
/// the pseudo-label geometry works in.
///
/// The pseudo-3D points of the paper (Sec. III-E, "Geometric Pseudo-label Generation") are
/// \f$\mathbf{x}_{uv} = (u, v, D_{uv})\f$ and the ground is a plane fitted to them. For a pinhole
/// camera, any 3D plane \f$\mathbf{N}\cdot\mathbf{X} = e\f$ images to
/// \f[ \frac{1}{z(u,v)} = \frac{1}{e}\,\mathbf{N}\cdot K^{-1}(u, v, 1)^\top, \f]
/// an affine function of (u, v): flat ground, ramps and box faces are exact planes in
/// (u, v, 1/z), also after the affine change a/z + b that relative (affine-invariant) teachers
/// leave unknown. In (u, v, z) they are not: z is a hyperbola in v, so a plane fitted in depth space
/// leaves a perfectly flat floor with large residuals, i.e. false elevation risk. The paper's
/// remark that D/D̃ "downweights distant regions" also only holds for inverse depth. vita therefore
/// always builds the points from inverse depth d and converts depth input with d = 1/z.
///
/// Invalid values (0, negative, NaN, ±Inf, and depths so small that 1/z overflows) are masked
/// out: `to_inverse_depth` returns 0 for them and `is_valid_inverse_depth(0)` is false.

#include <cmath>

namespace vita::geometry {

/// The quantity a depth map holds.
enum class depth_kind
{
    depth,          ///< z (metric or relative, up to scale): converted with d = 1/z
    inverse_depth,  ///< d = 1/z or an affine-invariant disparity (Depth Anything relative models): used as is
};

/// Whether `d` is a usable inverse depth (finite and > 0).
inline bool is_valid_inverse_depth(double d) { return std::isfinite(d) && d > 0; }

/// Inverse depth of one stored `value` of the given kind, or 0 when the value is invalid.
inline double to_inverse_depth(double value, depth_kind kind)
{
    if (!(std::isfinite(value) && value > 0))
        return 0.0;
    const double d = kind == depth_kind::depth ? 1.0 / value : value;
    return is_valid_inverse_depth(d) ? d : 0.0;
}

/// "depth" / "inverse_depth".
inline const char* to_string(depth_kind kind) { return kind == depth_kind::depth ? "depth" : "inverse_depth"; }

}  // namespace vita::geometry
