#pragma once
/// @file
/// Decoding the files of a sample into the maps of `sample`: RGB image, raw label, depth. Every
/// failure is a `vita::argument_error` that names the file and what was expected.
///
/// Depth: float `.npy` (H, W) as stored (NaN = missing), or a 1-channel 16-bit PNG whose value
/// × `depth_scale` is the depth and whose 0 means missing (read as NaN).
///
/// @code
/// cv::Mat rgb = vita::data::read_rgb("images/000001.png");          // CV_8UC3, RGB
/// cv::Mat depth = vita::data::read_depth("depth/000001.npy", 1.0);  // CV_32FC1
/// @endcode

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <vita/core/error.hpp>
#include <vita/core/shape.hpp>
#include <vita/cv/image_io.hpp>
#include <vita/io/npy.hpp>

namespace vita::data {

namespace detail {

/// `cv::imread(file, flags)`, or an `argument_error` naming `what` and the file.
inline ::cv::Mat imread_checked(const std::filesystem::path& file, int flags, const char* what)
{
    if (!std::filesystem::is_regular_file(file))
        throw argument_error(std::string("cannot open ") + what + " '" + file.string() + "': no such file");
    if (const auto problem = cv::detail::png_size_problem(file.string()); !problem.empty())
        throw argument_error(std::string("cannot decode ") + what + " '" + file.string() + "': " + problem);
    ::cv::Mat m;
    try {
        m = ::cv::imread(file.string(), flags);
    } catch (const ::cv::Exception& e) {
        throw argument_error(std::string("cannot decode ") + what + " '" + file.string() + "': " + e.what());
    }
    if (m.empty())
        throw argument_error(std::string("cannot decode ") + what + " '" + file.string() +
                             "' (not an image format OpenCV reads, or corrupt)");
    return m;
}

}  // namespace detail

/// The 8-bit RGB image (CV_8UC3) in `file`; grey and 16-bit images are converted by OpenCV.
inline ::cv::Mat read_rgb(const std::filesystem::path& file)
{
    ::cv::Mat bgr = detail::imread_checked(file, ::cv::IMREAD_COLOR, "image");
    ::cv::Mat rgb;
    ::cv::cvtColor(bgr, rgb, ::cv::COLOR_BGR2RGB);
    return rgb;
}

/// The raw label in `file`, unchanged: a 1-channel 8- or 16-bit image.
inline ::cv::Mat read_raw_label(const std::filesystem::path& file)
{
    ::cv::Mat m = detail::imread_checked(file, ::cv::IMREAD_UNCHANGED, "label");
    if (m.channels() != 1 || (m.depth() != CV_8U && m.depth() != CV_16U))
        throw argument_error("label '" + file.string() + "' has " + std::to_string(m.channels()) +
                             " channels; expected a 1-channel 8- or 16-bit image of label values");
    return m;
}

/// The depth map (CV_32FC1) in `file`: float `.npy` (H, W) or 16-bit PNG × `depth_scale` (0 → NaN).
inline ::cv::Mat read_depth(const std::filesystem::path& file, double depth_scale)
{
    if (!(depth_scale > 0) || !std::isfinite(depth_scale))
        throw argument_error("argument 'depth_scale' is " + std::to_string(depth_scale) + " but must be > 0");
    if (file.extension() == ".npy") {
        io::npy_array<float> a;
        try {
            a = io::read_npy<float>(file.string());
        } catch (const std::exception& e) {
            throw argument_error("cannot read depth map '" + file.string() + "': " + e.what());
        }
        if (a.shape.size() != 2 || a.shape[0] <= 0 || a.shape[1] <= 0)
            throw argument_error("depth map '" + file.string() + "' has shape " + to_string(a.shape) + "; expected (H, W)");
        ::cv::Mat out(static_cast<int>(a.shape[0]), static_cast<int>(a.shape[1]), CV_32FC1);
        std::copy(a.values.begin(), a.values.end(), out.ptr<float>(0));
        return out;
    }
    const ::cv::Mat png = detail::imread_checked(file, ::cv::IMREAD_UNCHANGED, "depth map");
    if (png.channels() != 1 || png.depth() != CV_16U)
        throw argument_error("depth map '" + file.string() + "' must be a float .npy or a 1-channel 16-bit PNG");
    ::cv::Mat out(png.rows, png.cols, CV_32FC1);
    for (int r = 0; r < png.rows; ++r)
        for (int c = 0; c < png.cols; ++c) {
            const std::uint16_t v = png.at<std::uint16_t>(r, c);
            out.at<float>(r, c) = v == 0 ? std::numeric_limits<float>::quiet_NaN() : static_cast<float>(v * depth_scale);
        }
    return out;
}

}  // namespace vita::data
