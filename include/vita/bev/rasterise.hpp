#pragma once
/// @file
/// One frame into a bird's-eye grid: every pixel with metric depth is back-projected, carried into
/// the grid's frame and dropped into its cell; a cell policy merges the pixels of a cell.
///
/// Per pixel (row r, column c) of z-depth z (the pinhole back-projection of
/// <vita/geometry/backproject.hpp>, then the extrinsics and pose of <vita/bev/pose.hpp>):
/// \f[ \mathbf p_c = z\Big(\tfrac{c - c_x}{f_x},\ \tfrac{r - c_y}{f_y},\ 1\Big),\qquad
///     \mathbf p_g = T_{gc}\,\mathbf p_c,\qquad \text{cell} = \big(\lfloor (p_{g,x} - o_x)/s\rfloor,\ \lfloor (p_{g,y} - o_y)/s\rfloor\big), \f]
/// with \f$T_{gc} = T_{gr}T_{rc}\f$ the camera → grid transform: the extrinsics, then the pose for
/// a world-fixed grid (identity for a robot-centred one). Pixels with depth that is not finite,
/// ≤ 0 or beyond `max_range` are skipped (sky, holes of a LiDAR-densified map), and so are points
/// higher than `max_height` above the robot's ground plane (robot z) and points outside the grid.
/// Below that height a pixel on an obstacle's side marks the cell the obstacle stands on.
///
/// Shapes: depth, traversability and the optional confidence and risk maps are (H, W) and equal.
/// Cost: one pass over the pixels and one over the cells (docs/performance.md, "Bird's-eye map").
///
/// @code
/// vita::bev::pixel_maps<float> px{{depth.data(), H, W}, {t.data(), H, W}, {c.data(), H, W}};
/// auto frame = vita::bev::rasterise(px, {intrinsics, extrinsics}, vita::bev::grid_spec::centred(20, 20, 0.05));  // robot-centred
/// @endcode

#include <cmath>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include <vita/backend/backend.hpp>
#include <vita/bev/cell_policy.hpp>
#include <vita/bev/grid.hpp>
#include <vita/bev/layers.hpp>
#include <vita/bev/pose.hpp>
#include <vita/core/check.hpp>
#include <vita/geometry/backproject.hpp>
#include <vita/geometry/image_view.hpp>

namespace vita::bev {

/// The per-pixel maps of one frame over host memory. Optional maps are left empty (`data == nullptr`):
/// confidence then counts as 1, the risks as absent.
template <class T>
struct pixel_maps
{
    geometry::image_view<const T> depth;           ///< metric z-depth (m); invalid: ≤ 0, NaN, ±Inf
    geometry::image_view<const T> traversability;  ///< T ∈ [0, 1]
    geometry::image_view<const T> confidence{};    ///< C ∈ [0, 1], optional
    geometry::image_view<const T> slope_risk{};    ///< R_slope ∈ [0, 1], optional (with elevation_risk)
    geometry::image_view<const T> elevation_risk{};  ///< R_elev ∈ [0, 1], optional (with slope_risk)
};

/// How the pixels of a frame reach the grid.
struct projection
{
    geometry::pinhole intrinsics;     ///< in pixels of the maps
    rigid_transform camera_to_robot;  ///< the extrinsics (camera_mount)
    rigid_transform robot_to_grid{};  ///< the pose for a world-fixed grid; identity for a robot-centred one
    /// Pixels farther than this (m, z-depth) are skipped; > 0. 20 m: a 5 cm cell then still holds
    /// a few pixels of a 512-px, 90° image (one pixel spans z/f ≈ 8 cm there), and the range
    /// error of stereo or monocular depth grows as z².
    double max_range = 20.0;
    /// Points higher than this above the robot's ground plane (robot z, m) are skipped: overhangs
    /// the robot passes under (a tree's crown, a bridge), not obstacles; > 0. 2 m: Nav2's
    /// obstacle layer default `max_obstacle_height`; set it to the robot's height.
    double max_height = 2.0;
};

namespace detail {

template <class T>
void check_same_view(const geometry::image_view<const T>& v, const geometry::image_view<const T>& depth, const char* name)
{
    check_same_shape({v.rows, v.cols}, name, {depth.rows, depth.cols}, "depth");
}

/// Throws `vita::argument_error` "argument 'name' has value v at pixel (r, c) but expected a value in [0, 1]".
[[noreturn]] inline void throw_out_of_unit(const char* name, double v, std::int64_t r, std::int64_t c)
{
    throw argument_error("argument '" + std::string(name) + "' has value " + std::to_string(v) + " at pixel (" +
                         std::to_string(r) + ", " + std::to_string(c) + ") but expected a value in [0, 1]");
}

}  // namespace detail

/// Rasterises one frame into `grid` with the cell policy `Policy` (see the file comment).
/// Throws `vita::shape_error` for empty or unequal maps, `vita::argument_error` for a value of T,
/// C or a risk outside [0, 1] (NaN included) at a projected pixel, an invalid grid, intrinsics or range.
template <class Policy = confidence_weighted_mean, class T>
layers rasterise(const pixel_maps<T>& maps, const projection& p, const grid_spec& grid, const Policy& policy = {})
{
    static_assert(std::is_floating_point_v<T>, "vita: bev::rasterise reads float or double maps");
    check(grid);
    check_greater(p.max_range, 0.0, "max_range");
    const auto& depth = maps.depth;
    check_arg(depth.data != nullptr && maps.traversability.data != nullptr, "depth, traversability", "must both be given");
    check_rank({depth.rows, depth.cols}, "depth", {"H", "W"});
    detail::check_same_view(maps.traversability, depth, "traversability");
    const bool has_confidence = maps.confidence.data != nullptr;
    const bool has_risks = maps.slope_risk.data != nullptr || maps.elevation_risk.data != nullptr;
    if (has_confidence)
        detail::check_same_view(maps.confidence, depth, "confidence");
    if (has_risks) {
        check_arg(maps.slope_risk.data && maps.elevation_risk.data, "slope_risk, elevation_risk", "must be given together");
        detail::check_same_view(maps.slope_risk, depth, "slope_risk");
        detail::check_same_view(maps.elevation_risk, depth, "elevation_risk");
    }
    check_greater(p.max_height, 0.0, "max_height");
    const auto back_project = p.intrinsics.bind(depth.rows, depth.cols);
    const rigid_transform& to_robot = p.camera_to_robot;
    const rigid_transform& to_grid = p.robot_to_grid;

    std::vector<typename Policy::cell> cells(static_cast<std::size_t>(grid.cells()));
    layers out = layers::unknown(grid, has_risks);
    const T max_range = static_cast<T>(p.max_range);
    for (std::int64_t r = 0; r < depth.rows; ++r)
        for (std::int64_t c = 0; c < depth.cols; ++c) {
            const T z = depth(r, c);
            if (!(z > 0 && z <= max_range))
                continue;  // also NaN
            const vec3 b = to_robot(back_project.at_depth(static_cast<double>(r), static_cast<double>(c), static_cast<double>(z)));
            if (!(b.z <= p.max_height))
                continue;
            const vec3 q = to_grid(b);
            const std::int64_t cell = grid.index_of(q.x, q.y);
            if (cell < 0)
                continue;
            const std::int64_t i = r * depth.cols + c;
            observation o;
            o.traversability = static_cast<float>(maps.traversability.data[i]);
            if (!(o.traversability >= 0 && o.traversability <= 1))
                detail::throw_out_of_unit("traversability", o.traversability, r, c);
            if (has_confidence) {
                o.confidence = static_cast<float>(maps.confidence.data[i]);
                if (!(o.confidence >= 0 && o.confidence <= 1))
                    detail::throw_out_of_unit("confidence", o.confidence, r, c);
            }
            if (has_risks) {
                o.slope_risk = static_cast<float>(maps.slope_risk.data[i]);
                o.elevation_risk = static_cast<float>(maps.elevation_risk.data[i]);
                if (!(o.slope_risk >= 0 && o.slope_risk <= 1))
                    detail::throw_out_of_unit("slope_risk", o.slope_risk, r, c);
                if (!(o.elevation_risk >= 0 && o.elevation_risk <= 1))
                    detail::throw_out_of_unit("elevation_risk", o.elevation_risk, r, c);
            }
            policy.add(cells[static_cast<std::size_t>(cell)], o);
            ++out.count[static_cast<std::size_t>(cell)];
        }
    for (std::size_t k = 0; k < cells.size(); ++k) {
        if (out.count[k] == 0)
            continue;
        const observation v = policy.value(cells[k]);
        out.traversability[k] = v.traversability;
        out.confidence[k] = v.confidence;
        if (has_risks) {
            out.slope_risk[k] = v.slope_risk;
            out.elevation_risk[k] = v.elevation_risk;
        }
    }
    return out;
}

/// The same from backend values (any backend, (H, W) each): copied to the host (`B::to_host`) and
/// rasterised there; a scatter into a grid gains nothing from a device.
///
/// @code
/// auto frame = vita::bev::rasterise(depth, out.traversability, out.confidence, {intrinsics, extrinsics}, grid);
/// @endcode
template <class Policy = confidence_weighted_mean, class Depth, class Traversability, class Confidence,
          std::enable_if_t<has_backend_v<Depth> && has_backend_v<Traversability> && has_backend_v<Confidence>, int> = 0>
layers rasterise(const Depth& depth, const Traversability& traversability, const Confidence& confidence,
                 const projection& p, const grid_spec& grid, const Policy& policy = {})
{
    using BD = backend_for_t<Depth>;
    using BT = backend_for_t<Traversability>;
    using BC = backend_for_t<Confidence>;
    const shape_t shape = BD::shape(depth);
    check_rank(shape, "depth", {"H", "W"});
    check_same_shape(BT::shape(traversability), "traversability", shape, "depth");
    check_same_shape(BC::shape(confidence), "confidence", shape, "depth");
    const auto d = BD::template to_host<float>(depth);
    const auto t = BT::template to_host<float>(traversability);
    const auto c = BC::template to_host<float>(confidence);
    const pixel_maps<float> maps{{d.data(), shape[0], shape[1]}, {t.data(), shape[0], shape[1]}, {c.data(), shape[0], shape[1]}};
    return rasterise(maps, p, grid, policy);
}

}  // namespace vita::bev
