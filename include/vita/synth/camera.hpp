#pragma once
/// @file
/// The pinhole camera of the synthetic world, mounted at robot height on the trail with pitch,
/// roll and yaw jitter.
///
/// Projection (OpenCV convention, pixel centres at integer coordinates):
/// \f[ u = f_x \frac{X}{Z} + c_x, \qquad v = f_y \frac{Y}{Z} + c_y \f]
/// for a point (X, Y, Z) in the camera frame (x right, y down, z forward). Depth maps hold Z.
///
/// @code
/// auto k = vita::synth::pinhole_from_fov(256, 256, 90.0);
/// auto cam = vita::synth::place_camera(land, k, {}, rng);
/// @endcode

#include <cmath>
#include <string>

#include <vita/core/check.hpp>
#include <vita/core/random.hpp>
#include <vita/synth/math.hpp>
#include <vita/synth/terrain.hpp>

namespace vita::synth {

/// Pinhole intrinsics in pixels and the image size.
struct pinhole
{
    double fx = 128.0, fy = 128.0;  ///< focal lengths (px), > 0
    double cx = 127.5, cy = 127.5;  ///< principal point (px)
    int width = 256, height = 256;  ///< image size (px), > 0
};

inline void check(const pinhole& k)
{
    check_arg(k.width > 0 && k.height > 0, "size",
              "is " + std::to_string(k.width) + "x" + std::to_string(k.height) + " but both extents must be > 0");
    check_arg(k.width <= 8192 && k.height <= 8192, "size",
              "is " + std::to_string(k.width) + "x" + std::to_string(k.height) + " but at most 8192 per side is supported");
    check_greater(k.fx, 0.0, "fx");
    check_greater(k.fy, 0.0, "fy");
}

/// Square pixels, centred principal point and horizontal field of view `hfov_deg` in (0, 180).
inline pinhole pinhole_from_fov(int width, int height, double hfov_deg)
{
    check(pinhole{1.0, 1.0, 0.0, 0.0, width, height});
    check_arg(hfov_deg > 0.0 && hfov_deg < 180.0, "hfov_deg", "is " + std::to_string(hfov_deg) + " but must be in (0, 180)");
    constexpr double deg = 3.14159265358979323846 / 180.0;
    const double f = 0.5 * width / std::tan(0.5 * hfov_deg * deg);
    return {f, f, 0.5 * (width - 1), 0.5 * (height - 1), width, height};
}

/// Mounting of the camera on the robot; angles in degrees, jitters are half-ranges of uniform draws.
struct camera_options
{
    double mount_height = 1.0;       ///< height of the optical centre above the trail (m); > 0
    double height_jitter = 0.15;     ///< (m); >= 0
    double pitch_deg = 6.0;          ///< downward pitch; in (−60, 60)
    double pitch_jitter_deg = 3.0;   ///< >= 0
    double roll_jitter_deg = 3.0;    ///< >= 0
    double yaw_jitter_deg = 8.0;     ///< about the trail's heading; >= 0
    double lateral_jitter = 0.5;     ///< offset from the trail's centre line, as a fraction of its half-width; in [0, 1]
};

inline void check(const camera_options& o)
{
    check_greater(o.mount_height, 0.0, "camera.mount_height");
    check_at_least(o.height_jitter, 0.0, "camera.height_jitter");
    check_arg(o.height_jitter < o.mount_height, "camera.height_jitter", "must be smaller than camera.mount_height");
    check_arg(std::abs(o.pitch_deg) < 60.0, "camera.pitch_deg", "is " + std::to_string(o.pitch_deg) + " but must be in (-60, 60)");
    check_at_least(o.pitch_jitter_deg, 0.0, "camera.pitch_jitter_deg");
    check_at_least(o.roll_jitter_deg, 0.0, "camera.roll_jitter_deg");
    check_at_least(o.yaw_jitter_deg, 0.0, "camera.yaw_jitter_deg");
    check_arg(o.lateral_jitter >= 0.0 && o.lateral_jitter <= 1.0, "camera.lateral_jitter",
              "is " + std::to_string(o.lateral_jitter) + " but must be in [0, 1]");
}

/// A posed pinhole camera: the world-frame axes of the camera frame and the optical centre.
struct camera
{
    pinhole k;
    vec3 position;                                 ///< optical centre (world, m)
    vec3 right{1, 0, 0}, down{0, 0, -1}, forward{0, 1, 0};  ///< camera x, y, z axes in the world frame
    double pitch_deg = 0.0, roll_deg = 0.0, yaw_deg = 0.0;  ///< the drawn pose (yaw from north, clockwise)

    /// World direction through pixel (u, v), scaled so that its camera-frame z is 1.
    vec3 ray(double u, double v) const { return right * ((u - k.cx) / k.fx) + down * ((v - k.cy) / k.fy) + forward; }
    /// A world-frame vector expressed in the camera frame.
    vec3 to_camera(vec3 w) const { return {dot(w, right), dot(w, down), dot(w, forward)}; }
};

/// Places the camera on the trail near y = 0, looking along it, with jittered pose.
inline camera place_camera(const terrain& land, const pinhole& k, const camera_options& o, random_stream rng)
{
    check(k);
    check(o);
    constexpr double deg = 3.14159265358979323846 / 180.0;
    const auto& trail = land.trail();
    camera cam;
    cam.k = k;
    const double x = trail.centre(0.0) + rng.uniform(-1.0, 1.0) * o.lateral_jitter * trail.half_width;
    cam.position = {x, 0.0, land.height(x, 0.0) + o.mount_height + rng.uniform(-1.0, 1.0) * o.height_jitter};
    cam.yaw_deg = std::atan(trail.centre_slope(0.0)) / deg + rng.uniform(-1.0, 1.0) * o.yaw_jitter_deg;
    cam.pitch_deg = o.pitch_deg + rng.uniform(-1.0, 1.0) * o.pitch_jitter_deg;
    cam.roll_deg = rng.uniform(-1.0, 1.0) * o.roll_jitter_deg;
    const double yaw = cam.yaw_deg * deg, pitch = cam.pitch_deg * deg, roll = cam.roll_deg * deg;
    cam.forward = {std::cos(pitch) * std::sin(yaw), std::cos(pitch) * std::cos(yaw), -std::sin(pitch)};
    const vec3 right0{std::cos(yaw), -std::sin(yaw), 0.0};
    const vec3 up0 = cross(right0, cam.forward);
    cam.right = right0 * std::cos(roll) + up0 * std::sin(roll);
    cam.down = -(up0 * std::cos(roll) - right0 * std::sin(roll));
    return cam;
}

}  // namespace vita::synth
