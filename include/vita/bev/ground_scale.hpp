#pragma once
/// @file
/// Metric depth from relative depth: the scale and shift that fit a relative (affine-invariant)
/// depth map to the ground near the robot, seen by a camera at a known height and pitch.
///
/// With the camera → robot extrinsics (camera_mount) the ground z_r = 0 is known in the camera
/// frame: a pixel's ray \f$\mathbf d = R_{rc} K^{-1}(c, r, 1)^\top\f$ meets it at z-depth
/// \f[ z_g(r, c) = -\,t_{rc,z} / d_z \qquad (d_z < 0). \f]
/// Over the pixels whose ground point lies between `min_distance` and `max_distance` of the robot
/// (horizontally) and that `mask` marks as ground, the relative value x is fitted to the
/// ground's value y in the same kind (inverse depth 1/z_g for a disparity, z_g for a relative
/// depth) by least squares, \f$\min_{s,t}\sum (s x + t - y)^2\f$: exactly the closed form of
/// `loss::ssi_depth_formula::scale_and_shift` (MiDaS's alignment), which this calls. Then
/// \f$z = 1/(s x + t)\f$ (inverse depth) or \f$z = s x + t\f$ (depth); non-positive results are
/// invalid (0).
///
/// Defaults: `min_distance` = 1 m (closer ground is often the robot's own body or out of view),
/// `max_distance` = 8 m (the ground is locally planar there; beyond, terrain relief breaks the
/// flat-ground model). The mask should be the traversable pixels (the label, or T ≥ ½): an
/// obstacle inside the band pulls the fit.
///
/// Shapes: relative (B, H, W) of any backend, mask the same (1 = ground); the result holds B alignments.
///
/// @code
/// auto fit = vita::bev::fit_to_ground(relative, ground_mask, k, mount.extrinsics());   // fit[b].scale, .shift
/// auto depth = vita::bev::metric_depth(host_relative_view, fit[0], vita::geometry::depth_kind::inverse_depth);
/// @endcode

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <vita/backend/backend.hpp>
#include <vita/bev/pose.hpp>
#include <vita/core/check.hpp>
#include <vita/geometry/backproject.hpp>
#include <vita/geometry/depth_kind.hpp>
#include <vita/geometry/image_view.hpp>
#include <vita/loss/ssi_depth.hpp>

namespace vita::bev {

/// The affine map from relative to metric values of one image (y = scale · x + shift).
struct depth_alignment
{
    double scale = 1, shift = 0;
    std::int64_t support = 0;  ///< ground pixels the fit used
};

/// Where the ground is taken from.
struct ground_fit_options
{
    double min_distance = 1.0;  ///< nearest ground used (m, horizontal, from the robot's origin); >= 0
    double max_distance = 8.0;  ///< farthest (m); > min_distance
    geometry::depth_kind kind = geometry::depth_kind::inverse_depth;  ///< what the relative map holds
};

/// The ground's z-depth at every pixel of an (rows, cols) image, 0 where the ray misses the
/// ground or its point lies outside [min_distance, max_distance].
inline std::vector<double> ground_depth(const geometry::pinhole& k, const rigid_transform& camera_to_robot,
                                        std::int64_t rows, std::int64_t cols, const ground_fit_options& o)
{
    check_at_least(o.min_distance, 0.0, "min_distance");
    check_greater(o.max_distance, o.min_distance, "max_distance");
    const auto ray = k.bind(rows, cols);
    std::vector<double> z(static_cast<std::size_t>(rows * cols), 0.0);
    for (std::int64_t r = 0; r < rows; ++r)
        for (std::int64_t c = 0; c < cols; ++c) {
            const vec3 d = camera_to_robot.rotate(ray.at_depth(static_cast<double>(r), static_cast<double>(c), 1.0));
            if (!(d.z < 0))
                continue;
            const double depth = -camera_to_robot.translation.z / d.z;
            const vec3 g = camera_to_robot(ray.at_depth(static_cast<double>(r), static_cast<double>(c), depth));
            const double distance = std::sqrt(g.x * g.x + g.y * g.y);
            if (depth > 0 && distance >= o.min_distance && distance <= o.max_distance)
                z[static_cast<std::size_t>(r * cols + c)] = depth;
        }
    return z;
}

/// Fits each image of `relative` (B, H, W) to the ground (see the file comment). `mask` is (B, H, W)
/// with 1 on ground pixels. Throws `vita::degenerate_ground_plane_error` for an image with fewer
/// than 16 ground pixels in the band, `vita::shape_error` for bad shapes.
template <class Relative, class Mask>
std::vector<depth_alignment> fit_to_ground(const Relative& relative, const Mask& mask, const geometry::pinhole& k,
                                           const rigid_transform& camera_to_robot, const ground_fit_options& o = {})
{
    using B = backend_for_t<Relative>;
    using BM = backend_for_t<Mask>;
    const shape_t shape = B::shape(relative);
    check_rank(shape, "relative", {"B", "H", "W"});
    check_same_shape(BM::shape(mask), "mask", shape, "relative");
    const std::int64_t n = shape[0], plane = shape[1] * shape[2];
    const auto z = ground_depth(k, camera_to_robot, shape[1], shape[2], o);
    const auto host_mask = BM::template to_host<double>(mask);
    const auto host_relative = B::template to_host<double>(relative);
    std::vector<double> target(static_cast<std::size_t>(n * plane)), valid(target.size());
    std::vector<depth_alignment> out(static_cast<std::size_t>(n));
    for (std::int64_t b = 0; b < n; ++b) {
        for (std::int64_t i = 0; i < plane; ++i) {
            const auto j = static_cast<std::size_t>(b * plane + i);
            const double zg = z[static_cast<std::size_t>(i)];
            const bool use = zg > 0 && host_mask[j] > 0.5 && std::isfinite(host_relative[j]);
            valid[j] = use;
            target[j] = use ? (o.kind == geometry::depth_kind::inverse_depth ? 1.0 / zg : zg) : 0.0;
            out[static_cast<std::size_t>(b)].support += use;
        }
        if (out[static_cast<std::size_t>(b)].support < 16)
            throw degenerate_ground_plane_error("argument 'mask' leaves " + std::to_string(out[static_cast<std::size_t>(b)].support) +
                                                " ground pixels between " + std::to_string(o.min_distance) + " and " +
                                                std::to_string(o.max_distance) + " m in image " + std::to_string(b) +
                                                " but the scale and shift need at least 16");
    }
    std::vector<double> clean(host_relative);
    for (std::size_t j = 0; j < clean.size(); ++j)
        if (!valid[j])
            clean[j] = 0.0;  // NaN where unused would poison the masked sums
    const auto x = B::from_host(clean, shape, relative);
    const auto [scale, shift] = loss::ssi_depth_formula{}.scale_and_shift(x, B::from_host(target, shape, relative),
                                                                          B::from_host(valid, shape, relative));
    const auto s = B::template to_host<double>(scale), t = B::template to_host<double>(shift);
    for (std::int64_t b = 0; b < n; ++b) {
        out[static_cast<std::size_t>(b)].scale = s[static_cast<std::size_t>(b)];
        out[static_cast<std::size_t>(b)].shift = t[static_cast<std::size_t>(b)];
    }
    return out;
}

/// Metric z-depth from one relative map and its alignment (0 where the result is not positive and finite).
template <class T>
geometry::image<float> metric_depth(geometry::image_view<const T> relative, const depth_alignment& a, geometry::depth_kind kind)
{
    geometry::image<float> out(relative.rows, relative.cols, 0.0f);
    for (std::int64_t i = 0; i < relative.size(); ++i) {
        const double y = a.scale * static_cast<double>(relative.data[i]) + a.shift;
        const double z = kind == geometry::depth_kind::inverse_depth ? 1.0 / y : y;
        out.values[static_cast<std::size_t>(i)] = std::isfinite(z) && z > 0 ? static_cast<float>(z) : 0.0f;
    }
    return out;
}

}  // namespace vita::bev
