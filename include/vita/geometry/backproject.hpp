#pragma once
/// @file
/// Projection policies: how a pixel (row r, column c) with normalised inverse depth d becomes the
/// 3D point that normals, the ground plane and elevation are computed from. A policy's `bind(rows,
/// cols)` returns a callable `(double r, double c, double d) -> vec3` (pixel indices as doubles:
/// the per-pixel loop converts a 32-bit column counter, which vectorises, where a 64-bit one
/// does not before AVX-512).
///
/// - `pseudo_3d` (the paper, Sec. III-E): \f$\mathbf{x}_{uv} = (u', v', d)\f$ "constructed from pixel
///   coordinates and relative depth without camera intrinsics", with u', v' normalised by
///   `coordinates` (see below).
/// - `pinhole` (beyond the paper, when intrinsics are known):
///   \f$\mathbf{X} = z\,\big(\tfrac{c - c_x}{f_x}, \tfrac{r - c_y}{f_y}, 1\big)\f$ with z = 1/d, the
///   camera frame (x right, y down, z forward). Normals are then true 3D normals and 1 − |n·n_gnd|
///   is 1 − cos of the true angle to the ground. It needs depth up to scale: an affine-invariant
///   disparity whose shift is not 0 does not back-project to a plane.
///
/// Each policy also fixes which side of the fitted ground plane is "above" (`orient`): the side of
/// the camera, so that h = n·x − b > 0 for obstacles standing on the ground.

#include <cmath>
#include <cstdint>

#include <vita/core/check.hpp>
#include <vita/geometry/plane_fit.hpp>
#include <vita/geometry/vec3.hpp>

namespace vita::geometry {

/// How u, v (columns, rows) are scaled in `pseudo_3d`.
enum class coordinates
{
    /// u' = (c + ½)/S, v' = (r + ½)/S with S = max(H, W): the longer side spans [0, 1], isotropically
    /// (as a pinhole with f_x = f_y would see it). The default: finite differences of d then
    /// estimate ∂d/∂u' independently of the resolution, so slope risk is resolution-independent.
    unit,
    /// u' = c, v' = r in pixels (the literal reading). The per-pixel change of d (≈ 10⁻³ at
    /// 512 px) is tiny next to the unit pixel step, so every normal is ≈ (0, 0, 1) and slope
    /// risk vanishes, shrinking with resolution²; kept to reproduce that reading.
    pixel,
};

/// The paper's pseudo-3D points (u', v', d) without intrinsics.
///
/// \f[ \mathbf{x}_{uv} = (u', v', d_{uv}), \qquad \text{“above” the ground: } n_d > 0 \f]
/// A point nearer to the camera than the ground behind it has a larger inverse depth, so the
/// normal is oriented towards +d (the camera is at d = ∞).
///
/// @code
/// vita::geometry::pseudo_3d projection{vita::geometry::coordinates::unit};
/// @endcode
struct pseudo_3d
{
    coordinates uv = coordinates::unit;  ///< default `unit` (resolution-independent slope)

    /// The projection bound to one image size.
    struct bound
    {
        double step, origin;
        vec3 operator()(double r, double c, double d) const { return {origin + step * c, origin + step * r, d}; }
    };

    bound bind(std::int64_t rows, std::int64_t cols) const
    {
        if (uv == coordinates::pixel)
            return {1.0, 0.0};
        const double s = 1.0 / static_cast<double>(rows > cols ? rows : cols);
        return {s, 0.5 * s};
    }

    /// Flips the plane so that its normal points towards +d (the camera side).
    ground_plane orient(ground_plane p) const
    {
        if (p.normal.z < 0) {
            p.normal = -1.0 * p.normal;
            p.offset = -p.offset;
        }
        return p;
    }
};

/// Metric back-projection with pinhole intrinsics (in pixels of the image passed in).
///
/// \f[ \mathbf{X}_{rc} = \tfrac{1}{d_{rc}}\Big(\tfrac{c - c_x}{f_x},\ \tfrac{r - c_y}{f_y},\ 1\Big), \qquad
///     \text{“above”: the side of the camera centre } \mathbf{0},\ \text{i.e. } b < 0 \f]
///
/// @code
/// vita::geometry::pinhole projection{/*fx=*/525, /*fy=*/525, /*cx=*/319.5, /*cy=*/239.5};
/// @endcode
struct pinhole
{
    double fx = 0, fy = 0;  ///< focal lengths in pixels, > 0
    double cx = 0, cy = 0;  ///< principal point in pixels

    struct bound
    {
        double inv_fx, inv_fy, cx, cy;
        vec3 operator()(double r, double c, double d) const { return at_depth(r, c, 1.0 / d); }
        /// The point at z-depth `z` (metric depth from a sensor, or 1/d).
        vec3 at_depth(double r, double c, double z) const { return {(c - cx) * inv_fx * z, (r - cy) * inv_fy * z, z}; }
    };

    bound bind(std::int64_t, std::int64_t) const
    {
        check_greater(fx, 0.0, "fx");
        check_greater(fy, 0.0, "fy");
        check_arg(std::isfinite(cx) && std::isfinite(cy), "cx, cy", "must be finite");
        return {1.0 / fx, 1.0 / fy, cx, cy};
    }

    /// Flips the plane so that the camera centre lies on its positive side (n·0 − b > 0).
    ground_plane orient(ground_plane p) const
    {
        if (p.offset > 0) {
            p.normal = -1.0 * p.normal;
            p.offset = -p.offset;
        }
        return p;
    }
};

}  // namespace vita::geometry
