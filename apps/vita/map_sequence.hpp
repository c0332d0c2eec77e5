#pragma once
// The folder of a frame sequence that `vita synth --sequence` writes and `vita map` reads
// (docs/bev.md, "The sequence folder"):
//   images/<id>.png       RGB (optional for vita map)
//   depth/<id>.npy        metric z-depth (m), float32 (H, W), 0 = none; or depth/<id>.png, 16-bit, metres × scale
//   labels/<id>.png       semantic classes (synth only); eval/<id>.png: the evaluation label (0/255)
//   intrinsics.txt        one line: fx fy cx cy (pixels of the depth maps)
//   extrinsics.txt        one line: the row-major 3 × 4 [R | t] of camera → robot (REP 103)
//   poses.txt             the robot in the world, TUM (or KITTI camera poses, `--pose-format kitti`)
//   truth/labels.npy      uint8 (rows, cols): 1 traversable, 0 not, 255 unlabelled; truth/grid.txt its grid
#include <algorithm>
#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <vita/bev/picture.hpp>
#include <vita/bev/pose.hpp>
#include <vita/core/error.hpp>
#include <vita/cv/image_io.hpp>
#include <vita/geometry/backproject.hpp>
#include <vita/geometry/image_view.hpp>
#include <vita/io/npy.hpp>

namespace vita::app {

/// The `count` numbers of the first line of `path`, or throws `vita::corrupt_file_error`.
template <std::size_t N>
std::array<double, N> read_number_line(const std::string& path, const char* what)
{
    std::ifstream f(path);
    if (!f)
        throw io_error("cannot read '" + path + "' (" + what + ")");
    std::array<double, N> v{};
    for (auto& x : v)
        f >> x;
    if (f.fail())
        throw corrupt_file_error("'" + path + "' does not start with " + std::to_string(N) + " numbers (" + what + ")");
    return v;
}

inline geometry::pinhole read_intrinsics(const std::string& path)
{
    const auto v = read_number_line<4>(path, "fx fy cx cy");
    return {v[0], v[1], v[2], v[3]};
}

inline void write_intrinsics(const std::string& path, const geometry::pinhole& k)
{
    std::ofstream f(path);
    f.precision(17);
    f << k.fx << " " << k.fy << " " << k.cx << " " << k.cy << "\n";
    if (!f)
        throw io_error("cannot write '" + path + "'");
}

inline bev::rigid_transform read_extrinsics(const std::string& path)
{
    const auto v = read_number_line<12>(path, "the 3 x 4 camera -> robot matrix");
    try {
        return bev::from_matrix_3x4(v);
    } catch (const argument_error& e) {
        throw corrupt_file_error("'" + path + "': " + e.what());
    }
}

inline void write_extrinsics(const std::string& path, const bev::rigid_transform& e)
{
    std::ofstream f(path);
    f.precision(17);
    const auto& r = e.rotation;
    f << r[0] << " " << r[1] << " " << r[2] << " " << e.translation.x << " " << r[3] << " " << r[4] << " " << r[5] << " "
      << e.translation.y << " " << r[6] << " " << r[7] << " " << r[8] << " " << e.translation.z << "\n";
    if (!f)
        throw io_error("cannot write '" + path + "'");
}

/// The sorted stems of the `.npy` and `.png` files of `dir`. Throws `vita::io_error` when there is none.
inline std::vector<std::string> frame_stems(const std::string& dir)
{
    std::vector<std::string> out;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec))
        if (e.is_regular_file() && (e.path().extension() == ".npy" || e.path().extension() == ".png"))
            out.push_back(e.path().stem().string());
    if (ec)
        throw io_error("cannot list '" + dir + "': " + ec.message());
    if (out.empty())
        throw io_error("folder '" + dir + "' holds no depth map (.npy or .png)");
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

/// A float (H, W) map from `<dir>/<stem>.npy`, or from a 16-bit `<dir>/<stem>.png` divided by `png_scale`.
inline geometry::image<float> read_map(const std::string& dir, const std::string& stem, double png_scale = 1.0)
{
    const auto npy = std::filesystem::path(dir) / (stem + ".npy");
    if (std::filesystem::exists(npy)) {
        auto a = io::read_npy<float>(npy.string());
        if (a.shape.size() != 2)
            throw corrupt_file_error("'" + npy.string() + "' has shape " + to_string(a.shape) + " but expected (H, W)");
        geometry::image<float> out;
        out.rows = a.shape[0];
        out.cols = a.shape[1];
        out.values = std::move(a.values);
        return out;
    }
    const auto png = (std::filesystem::path(dir) / (stem + ".png")).string();
    const auto r = cv::read_image<std::uint16_t>(png);
    if (r.extent.channels != 1)
        throw corrupt_file_error("'" + png + "' has " + std::to_string(r.extent.channels) + " channels but expected one");
    geometry::image<float> out(r.extent.rows, r.extent.cols);
    for (std::size_t i = 0; i < out.values.size(); ++i)
        out.values[i] = static_cast<float>(r.values[i] / png_scale);
    return out;
}

/// Writes an RGB picture (bev::picture) as a PNG (OpenCV's BGR order).
inline void write_picture(const std::string& path, const bev::rgb_image& pic)
{
    std::vector<std::uint8_t> bgr(pic.values.size());
    for (std::size_t i = 0; i < bgr.size(); i += 3) {
        bgr[i] = pic.values[i + 2];
        bgr[i + 1] = pic.values[i + 1];
        bgr[i + 2] = pic.values[i];
    }
    cv::write_image(path, bgr.data(), {pic.rows, pic.cols, 3});
}

}  // namespace vita::app
