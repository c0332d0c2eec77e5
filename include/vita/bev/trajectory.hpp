#pragma once
/// @file
/// Pose files: the TUM RGB-D and the KITTI odometry trajectory formats.
///
/// - **TUM** (`timestamp tx ty tz qx qy qz qw` per line, `#` comments): read as the *robot's*
///   pose in the world (REP 103 frames; the format's own convention is the sensor's pose, so a
///   TUM file of camera poses is first turned into robot poses with the extrinsics).
/// - **KITTI** (12 numbers per line, the row-major 3 × 4 [R | t] of camera i in camera 0's frame,
///   both OpenCV optical frames): converted to robot poses in the frame of the robot at the first
///   frame, \f$T_{wr,i} = E\,P_i\,E^{-1}\f$ with E the camera → robot extrinsics, so that the
///   world's z is up as the map needs.
///
/// @code
/// auto poses = vita::bev::read_tum("poses.txt");                       // poses[k].pose: robot → world
/// auto kitti = vita::bev::read_kitti("00.txt", mount.extrinsics());    // the same, from camera poses
/// @endcode

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <vita/bev/pose.hpp>
#include <vita/core/error.hpp>

namespace vita::bev {

/// A pose with its time stamp (s; KITTI files have none: the line index).
struct timed_pose
{
    double time = 0;
    rigid_transform pose;  ///< robot → world
};

namespace detail {

/// The non-empty, non-comment lines of `path` with their line numbers. Throws `vita::io_error`.
inline std::vector<std::pair<int, std::string>> pose_lines(const std::string& path)
{
    std::ifstream f(path);
    if (!f)
        throw io_error("cannot read '" + path + "'");
    std::vector<std::pair<int, std::string>> out;
    int n = 0;
    for (std::string line; std::getline(f, line);) {
        ++n;
        const auto b = line.find_first_not_of(" \t\r");
        if (b == std::string::npos || line[b] == '#')
            continue;
        out.push_back({n, line});
    }
    if (out.empty())
        throw corrupt_file_error("'" + path + "' holds no pose");
    return out;
}

/// The `count` numbers of `line`, or throws `vita::corrupt_file_error` naming the file and line.
template <std::size_t N>
std::array<double, N> numbers(const std::string& line, const std::string& path, int number, const char* format)
{
    std::istringstream in(line);
    std::array<double, N> v{};
    for (auto& x : v)
        in >> x;
    std::string rest;
    if (in.fail() || (in >> rest))
        throw corrupt_file_error("'" + path + "' line " + std::to_string(number) + " is not a " + format + " pose (" +
                                 std::to_string(N) + " numbers): '" + line + "'");
    return v;
}

/// Runs `make` and turns a `vita::argument_error` (not a rotation) into a `corrupt_file_error` at the line.
template <class Make>
rigid_transform checked(const Make& make, const std::string& path, int number)
{
    try {
        return make();
    } catch (const argument_error& e) {
        throw corrupt_file_error("'" + path + "' line " + std::to_string(number) + ": " + e.what());
    }
}

}  // namespace detail

/// Reads a TUM trajectory (see the file comment). Throws `vita::io_error` for an unreadable file,
/// `vita::corrupt_file_error` for a malformed line or a quaternion that is not of unit norm.
inline std::vector<timed_pose> read_tum(const std::string& path)
{
    std::vector<timed_pose> out;
    for (const auto& [number, line] : detail::pose_lines(path)) {
        const auto v = detail::numbers<8>(line, path, number, "TUM");
        out.push_back({v[0], detail::checked([&] { return from_quaternion({v[1], v[2], v[3]}, v[4], v[5], v[6], v[7]); }, path, number)});
    }
    return out;
}

/// Reads a KITTI trajectory of camera poses and converts them to robot poses (see the file comment).
inline std::vector<timed_pose> read_kitti(const std::string& path, const rigid_transform& camera_to_robot)
{
    const rigid_transform to_camera = inverse(camera_to_robot);
    std::vector<timed_pose> out;
    for (const auto& [number, line] : detail::pose_lines(path)) {
        const auto v = detail::numbers<12>(line, path, number, "KITTI");
        const rigid_transform p = detail::checked([&] { return from_matrix_3x4(v); }, path, number);
        out.push_back({static_cast<double>(out.size()), camera_to_robot * p * to_camera});
    }
    return out;
}

/// Writes robot poses as a TUM trajectory. Throws `vita::io_error` on failure.
inline void write_tum(const std::string& path, const std::vector<timed_pose>& poses)
{
    std::ofstream f(path);
    f << "# timestamp tx ty tz qx qy qz qw: the robot (REP 103 base frame) in the world, vita\n";
    char line[256];
    for (const auto& p : poses) {
        const auto q = to_quaternion(p.pose);
        const auto& t = p.pose.translation;
        std::snprintf(line, sizeof line, "%.6f %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", p.time, t.x, t.y, t.z, q[0], q[1], q[2], q[3]);
        f << line;
    }
    if (!f)
        throw io_error("cannot write '" + path + "'");
}

}  // namespace vita::bev
