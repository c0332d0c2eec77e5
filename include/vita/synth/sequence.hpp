#pragma once
/// @file
/// A synthetic drive: the robot follows the trail's centre line, frame after frame, with exact
/// poses; and the world's true traversability rasterised into a bird's-eye grid, to measure maps
/// against (include/vita/bev/).
///
/// Frames of the drive (REP 103 frames, <vita/bev/pose.hpp>): the robot's origin is on the trail's
/// centre line at y_k = `start` + k · `step`, on the surface (z = height there), its x axis along
/// the trail's heading and its z axis the world's up (a gravity-aligned base frame, as ROS's
/// `base_footprint`). The camera is mounted by `drive_options::mount`.
/// The synthetic world's frame (x east, y north, z up) is the bev world frame.
///
/// The true grid applies the evaluation label's rule (labels.hpp: traversable class, slope <
/// 15°, height above the local ground < 0.2 m) to the topmost surface above points of each cell —
/// an object, the pond's water or the terrain — as a vertical ray from above meets it, and takes
/// the majority over the cell: 1 traversable, 0 not, 255 outside the terrain.
///
/// @code
/// auto scene = vita::synth::generate_scene(seed, options);
/// auto poses = vita::synth::plan_drive(scene, {/*frames=*/20, /*step=*/0.5});
/// auto f = vita::synth::render(vita::synth::at_pose(scene, poses[k]));           // frame k
/// auto truth = vita::synth::true_traversability(scene, grid);                      // one label per cell
/// @endcode

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <vita/bev/grid.hpp>
#include <vita/bev/pose.hpp>
#include <vita/core/check.hpp>
#include <vita/synth/classes.hpp>
#include <vita/synth/labels.hpp>
#include <vita/synth/scene.hpp>

namespace vita::synth {

/// Where the drive goes.
struct drive_options
{
    std::size_t frames = 20;  ///< number of frames; > 0
    double step = 0.5;        ///< metres along the trail (in y) between frames; > 0. 0.5 m: 5 Hz at a walking robot's 2.5 m/s
    double start = 0.0;       ///< y of the first frame (m); the camera of a scene stands near y = 0
    /// The camera on the robot: `camera_options`' defaults without jitter (1 m high, 6° down).
    bev::camera_mount mount{1.0, 6.0};
};

/// One frame's exact poses.
struct drive_pose
{
    bev::rigid_transform robot_to_world;   ///< the robot's pose
    bev::rigid_transform camera_to_robot;  ///< the extrinsics (the same for every frame)
};

/// The robot's and camera's poses along the trail (see the file comment). Throws
/// `vita::argument_error` for no frames, a step ≤ 0 or a drive leaving the terrain.
inline std::vector<drive_pose> plan_drive(const scene& s, const drive_options& o)
{
    check_arg(o.frames > 0, "frames", "is 0 but must be > 0");
    check_greater(o.step, 0.0, "step");
    const double last = o.start + o.step * static_cast<double>(o.frames - 1);
    check_arg(o.start >= s.land.y_min() && last <= s.land.y_max() - 10.0, "step",
              "takes the drive from y = " + std::to_string(o.start) + " to " + std::to_string(last) +
                  " m, beyond the terrain's y range [" + std::to_string(s.land.y_min()) + ", " +
                  std::to_string(s.land.y_max() - 10.0) + "] (10 m before its end)");
    const bev::rigid_transform extrinsics = o.mount.extrinsics();
    std::vector<drive_pose> out;
    for (std::size_t k = 0; k < o.frames; ++k) {
        const double y = o.start + o.step * static_cast<double>(k);
        const double x = s.land.trail().centre(y);
        const double yaw = std::atan2(1.0, s.land.trail().centre_slope(y));  // heading (dx/dy, 1), from +x
        bev::rigid_transform pose = bev::axis_angle({0, 0, 1}, yaw);
        pose.translation = {x, y, s.land.height(x, y)};
        out.push_back({pose, extrinsics});
    }
    return out;
}

/// The scene seen from the camera of `pose` (the scene's own camera replaced; intrinsics kept).
inline scene at_pose(const scene& s, const drive_pose& pose)
{
    scene out = s;
    const bev::rigid_transform world = pose.robot_to_world * pose.camera_to_robot;
    const auto column = [&](int j) { return vec3{world.rotation[j], world.rotation[3 + j], world.rotation[6 + j]}; };
    out.camera.position = {world.translation.x, world.translation.y, world.translation.z};
    out.camera.right = column(0);
    out.camera.down = column(1);
    out.camera.forward = column(2);
    out.camera.yaw_deg = 90.0 - pose.robot_to_world.yaw() * (180.0 / 3.14159265358979323846);  // from north, clockwise
    out.camera.pitch_deg = std::asin(-out.camera.forward.z) * (180.0 / 3.14159265358979323846);
    out.camera.roll_deg = 0.0;
    return out;
}

/// Whether the topmost surface above (x, y) is traversable by the evaluation label's rule (see the
/// file comment); (x, y) must lie on the terrain.
inline bool traversable_from_above(const scene& s, double x, double y, double clearance, const evaluation_policy& p = {})
{
    constexpr double rad_to_deg = 180.0 / 3.14159265358979323846;
    const terrain& land = s.land;
    const pond& water = land.pond();
    const surface_sample sm = land.sample(x, y);
    double z = sm.height;
    semantic_class cls = land.classify(x, y, s.traits().cover);
    double slope = std::acos(1.0 / std::sqrt(1.0 + sm.dx * sm.dx + sm.dy * sm.dy)) * rad_to_deg;
    if (water.radius > 0 && (x - water.x) * (x - water.x) + (y - water.y) * (y - water.y) < water.radius * water.radius &&
        z < water.level) {
        z = water.level;
        cls = semantic_class::water;
        slope = 0;
    }
    const double ground = land.ground(x, y), top = std::max(z, ground + clearance);
    for (const primitive& prim : s.objects) {
        const sphere b = bounding_sphere(prim);
        if ((x - b.centre.x) * (x - b.centre.x) + (y - b.centre.y) * (y - b.centre.y) > b.radius * b.radius)
            continue;
        const double t = intersect(prim, {x, y, top}, {0, 0, -1}, 0.0);
        if (t < HUGE_VAL && top - t > z) {  // from inside (a crown through the clearance): its underside
            z = top - t;
            cls = prim.label;
            const vec3 n = normal_at(prim, {x, y, z});
            slope = std::acos(std::min(1.0, std::abs(n.z))) * rad_to_deg;
        }
    }
    return info(static_cast<std::uint8_t>(cls)).traversable && slope < p.max_slope_deg && z - ground < p.max_elevation;
}

/// The true traversability of every cell of `grid` (world frame): 1 where at least half of the
/// cell's area is traversable from above (`traversable_from_above` on `samples` × `samples`
/// points, the centres of equal sub-cells), 0 elsewhere, 255 for a cell not wholly on the terrain.
/// `samples` ∈ [1, 16]; 4: the majority over the cell matches what a mean of the pixels falling
/// into it decides, where one sample at the centre would disagree with it along every boundary.
inline std::vector<std::uint8_t> true_traversability(const scene& s, const bev::grid_spec& grid, double clearance = 2.0,
                                                     const evaluation_policy& p = {}, int samples = 4)
{
    bev::check(grid);
    check(p);
    check_greater(clearance, 0.0, "clearance");
    check_arg(samples >= 1 && samples <= 16, "samples", "is " + std::to_string(samples) + " but must be in [1, 16]");
    const terrain& land = s.land;
    std::vector<std::uint8_t> out(static_cast<std::size_t>(grid.cells()), 255);
    const double h = grid.resolution / samples;
    for (std::int64_t r = 0; r < grid.rows; ++r)
        for (std::int64_t c = 0; c < grid.cols; ++c) {
            const double x0 = grid.origin_x + static_cast<double>(c) * grid.resolution;
            const double y0 = grid.origin_y + static_cast<double>(r) * grid.resolution;
            if (x0 < land.x_min() || x0 + grid.resolution > land.x_max() || y0 < land.y_min() || y0 + grid.resolution > land.y_max())
                continue;
            int yes = 0;
            for (int j = 0; j < samples; ++j)
                for (int i = 0; i < samples; ++i)
                    yes += traversable_from_above(s, x0 + (i + 0.5) * h, y0 + (j + 0.5) * h, clearance, p);
            out[static_cast<std::size_t>(r * grid.cols + c)] = 2 * yes >= samples * samples ? 1 : 0;
        }
    return out;
}

}  // namespace vita::synth
