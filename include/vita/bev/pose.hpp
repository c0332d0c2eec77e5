#pragma once
/// @file
/// Rigid transforms and the frame conventions of the bird's-eye map: camera → robot → world.
///
/// - **Camera** (OpenCV optical frame): x right, y down, z forward (`geometry::pinhole`).
/// - **Robot** (ROS REP 103 body frame, `base_link`): x forward, y left, z up; its origin on the
///   ground below the robot's centre, so that the ground is z = 0.
/// - **World**: any right-handed frame with z up (ENU, REP 103 `map`/`odom`); poses give the robot
///   in it.
///
/// A `rigid_transform` T maps points of its source frame into its target frame,
/// \f$T(\mathbf p) = R\,\mathbf p + \mathbf t\f$; `a * b` applies b first. The camera's extrinsics
/// are the camera → robot transform, a pose is robot → world, so a pixel's point is
/// \f$\mathbf p_w = T_{wr}\,T_{rc}\,\mathbf p_c\f$.
///
/// @code
/// auto extrinsics = vita::bev::camera_mount{/*height=*/1.2, /*pitch_deg=*/10}.extrinsics();  // camera → robot
/// vita::geometry::vec3 p_world = (pose * extrinsics)(p_camera);
/// @endcode

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include <vita/core/check.hpp>
#include <vita/geometry/vec3.hpp>

namespace vita::bev {

using geometry::vec3;

/// A rotation and translation, \f$\mathbf p \mapsto R\,\mathbf p + \mathbf t\f$ (R row-major).
struct rigid_transform
{
    std::array<double, 9> rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};  ///< R, row-major, orthonormal with det +1
    vec3 translation{};                                        ///< t (m)

    /// R p (a direction).
    vec3 rotate(const vec3& p) const
    {
        const auto& r = rotation;
        return {r[0] * p.x + r[1] * p.y + r[2] * p.z, r[3] * p.x + r[4] * p.y + r[5] * p.z,
                r[6] * p.x + r[7] * p.y + r[8] * p.z};
    }
    /// R p + t (a point).
    vec3 operator()(const vec3& p) const { return rotate(p) + translation; }
    /// The heading of the source frame's x axis in the target's xy plane (rad, counter-clockwise from +x).
    double yaw() const { return std::atan2(rotation[3], rotation[0]); }
};

/// a ∘ b: applies `b`, then `a`.
inline rigid_transform operator*(const rigid_transform& a, const rigid_transform& b)
{
    rigid_transform out;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            out.rotation[3 * i + j] = a.rotation[3 * i] * b.rotation[j] + a.rotation[3 * i + 1] * b.rotation[3 + j] +
                                      a.rotation[3 * i + 2] * b.rotation[6 + j];
    out.translation = a(b.translation);
    return out;
}

/// T⁻¹: \f$(R^\top, -R^\top\mathbf t)\f$.
inline rigid_transform inverse(const rigid_transform& a)
{
    rigid_transform out;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            out.rotation[3 * i + j] = a.rotation[3 * j + i];
    out.translation = -1.0 * out.rotate(a.translation);
    return out;
}

/// The rotation of `angle` radians about the unit `axis` (Rodrigues).
inline rigid_transform axis_angle(const vec3& axis, double angle)
{
    const double c = std::cos(angle), s = std::sin(angle), k = 1 - c;
    const double x = axis.x, y = axis.y, z = axis.z;
    return {{c + x * x * k, x * y * k - z * s, x * z * k + y * s,  //
             y * x * k + z * s, c + y * y * k, y * z * k - x * s,  //
             z * x * k - y * s, z * y * k + x * s, c + z * z * k},
            {}};
}

/// A pure translation.
inline rigid_transform translation(const vec3& t) { return {{1, 0, 0, 0, 1, 0, 0, 0, 1}, t}; }

/// The transform of a unit quaternion (x, y, z, w) and a translation: TUM's `tx ty tz qx qy qz qw`.
/// The quaternion is normalised; throws `vita::argument_error` when it is not finite or its norm
/// is not in [0.9, 1.1] (a file whose columns are in another order).
inline rigid_transform from_quaternion(const vec3& t, double qx, double qy, double qz, double qw)
{
    const double n = std::sqrt(qx * qx + qy * qy + qz * qz + qw * qw);
    check_arg(std::isfinite(n) && std::abs(n - 1) <= 0.1, "quaternion",
              "has norm " + std::to_string(n) + " but expected a unit quaternion (qx, qy, qz, qw)");
    check_arg(std::isfinite(t.x) && std::isfinite(t.y) && std::isfinite(t.z), "translation", "must be finite");
    qx /= n, qy /= n, qz /= n, qw /= n;
    return {{1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw),  //
             2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw),  //
             2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)},
            t};
}

/// The unit quaternion (qx, qy, qz, qw) of `a`'s rotation, with qw ≥ 0 (Shepperd's method: the
/// largest of the four squared components is taken first, so no division is by a small number).
inline std::array<double, 4> to_quaternion(const rigid_transform& a)
{
    const auto& r = a.rotation;
    const double t = r[0] + r[4] + r[8];
    std::array<double, 4> q{};
    if (t > std::max({r[0], r[4], r[8]})) {
        const double w = 0.5 * std::sqrt(1 + t);
        q = {(r[7] - r[5]) / (4 * w), (r[2] - r[6]) / (4 * w), (r[3] - r[1]) / (4 * w), w};
    } else if (r[0] >= r[4] && r[0] >= r[8]) {
        const double x = 0.5 * std::sqrt(1 + r[0] - r[4] - r[8]);
        q = {x, (r[1] + r[3]) / (4 * x), (r[2] + r[6]) / (4 * x), (r[7] - r[5]) / (4 * x)};
    } else if (r[4] >= r[8]) {
        const double y = 0.5 * std::sqrt(1 - r[0] + r[4] - r[8]);
        q = {(r[1] + r[3]) / (4 * y), y, (r[5] + r[7]) / (4 * y), (r[2] - r[6]) / (4 * y)};
    } else {
        const double z = 0.5 * std::sqrt(1 - r[0] - r[4] + r[8]);
        q = {(r[2] + r[6]) / (4 * z), (r[5] + r[7]) / (4 * z), z, (r[3] - r[1]) / (4 * z)};
    }
    if (q[3] < 0)
        for (double& v : q)
            v = -v;
    return q;
}

/// The transform of a row-major 3 × 4 matrix [R | t] (KITTI's pose line). Throws
/// `vita::argument_error` unless R is a rotation to 1e-4 (RᵀR = I, det R = +1) and all finite.
inline rigid_transform from_matrix_3x4(const std::array<double, 12>& m)
{
    rigid_transform out{{m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]}, {m[3], m[7], m[11]}};
    double error = 0;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            double d = 0;
            for (int k = 0; k < 3; ++k)
                d += out.rotation[3 * k + i] * out.rotation[3 * k + j];
            error = std::max(error, std::abs(d - (i == j)));
        }
    const auto& r = out.rotation;
    const double det = r[0] * (r[4] * r[8] - r[5] * r[7]) - r[1] * (r[3] * r[8] - r[5] * r[6]) + r[2] * (r[3] * r[7] - r[4] * r[6]);
    check_arg(std::isfinite(error) && error <= 1e-4 && det > 0, "pose matrix",
              "is not [R | t] with R a rotation (|RᵀR − I| = " + std::to_string(error) + ", det R = " + std::to_string(det) + ")");
    check_arg(std::isfinite(m[3]) && std::isfinite(m[7]) && std::isfinite(m[11]), "pose matrix", "has a non-finite translation");
    return out;
}

/// The axes of the OpenCV camera frame in REP 103's body frame: \f$x_b = z_c,\ y_b = -x_c,\ z_b = -y_c\f$
/// (a camera looking along the robot's x axis, level, at its origin).
inline rigid_transform optical_to_body() { return {{0, 0, 1, -1, 0, 0, 0, -1, 0}, {}}; }

/// Where a camera is mounted on the robot: the camera → robot transform from its height and angles.
///
/// \f[ T_{rc} = \mathrm{Trans}(x, y, h)\ R_z(\psi)\ R_y(\theta)\ R_x(\phi)\ T_{\text{optical}\to\text{body}} \f]
/// with pitch θ > 0 looking down (a rotation about the robot's y axis, left), roll φ about its
/// forward axis (φ > 0 tilts the camera's right side down) and yaw ψ > 0 turning left.
///
/// @code
/// vita::bev::camera_mount mount{/*height=*/1.0, /*pitch_deg=*/6};   // 1 m above the ground, 6° down
/// @endcode
struct camera_mount
{
    double height = 1.0;     ///< optical centre above the ground (m); > 0
    double pitch_deg = 0.0;  ///< downward pitch (degrees); in (−90, 90)
    double roll_deg = 0.0;   ///< about the forward axis (degrees)
    double yaw_deg = 0.0;    ///< about the up axis, left positive (degrees)
    double forward = 0.0;    ///< offset of the optical centre along the robot's x (m)
    double left = 0.0;       ///< offset along the robot's y (m)

    /// The camera → robot transform. Throws `vita::argument_error` for a height ≤ 0 or |pitch| ≥ 90°.
    rigid_transform extrinsics() const
    {
        check_greater(height, 0.0, "camera_mount.height");
        check_arg(std::abs(pitch_deg) < 90.0, "camera_mount.pitch_deg", "is " + std::to_string(pitch_deg) + " but must be in (-90, 90)");
        constexpr double deg = 3.14159265358979323846 / 180.0;
        return translation({forward, left, height}) * axis_angle({0, 0, 1}, yaw_deg * deg) *
               axis_angle({0, 1, 0}, pitch_deg * deg) * axis_angle({1, 0, 0}, roll_deg * deg) * optical_to_body();
    }
};

}  // namespace vita::bev
