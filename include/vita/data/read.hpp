#pragma once
/// @file
/// Decoding the files of a sample into the maps of `sample`: RGB image, raw label, depth. Every
/// failure names the file; its type says whose fault it is (vita/core/error.hpp):
/// - `vita::corrupt_file_error` (a `vita::io_error`): the bytes are not a valid file of their
///   format: an image or label that does not decode (truncated, not an image), a PNG whose header
///   declares more pixels than it holds, a `.npy` depth map with a bad magic or header or
///   truncated data;
/// - `vita::io_error`: the file is missing, or of a kind the readers do not take (a `.npy` in
///   Fortran order or of an element type `io::read_npy` does not convert, an image over OpenCV's
///   pixel limit);
/// - `vita::argument_error`: the file decodes but its content is not what a sample needs (a label
///   that is not 1-channel 8/16-bit, a depth PNG that is not 16-bit, a depth array that is not
///   (H, W)), or `depth_scale` is not > 0.
///
/// The first two are `std::runtime_error`s, not `vita::error`s: a `catch (const vita::argument_error&)`
/// does not catch a missing or corrupt file; `catch (const vita::io_error&)` catches both.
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

/// The 8-bit RGB image (CV_8UC3) in `file`; grey and 16-bit images are converted by OpenCV.
inline ::cv::Mat read_rgb(const std::filesystem::path& file)
{
    ::cv::Mat bgr = cv::detail::imread_bounded(file.string(), ::cv::IMREAD_COLOR, "image");
    ::cv::Mat rgb;
    ::cv::cvtColor(bgr, rgb, ::cv::COLOR_BGR2RGB);
    return rgb;
}

/// The raw label in `file`, unchanged: a 1-channel 8- or 16-bit image.
inline ::cv::Mat read_raw_label(const std::filesystem::path& file)
{
    ::cv::Mat m = cv::detail::imread_bounded(file.string(), ::cv::IMREAD_UNCHANGED, "label");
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
        const io::npy_array<float> a = io::read_npy<float>(file.string());
        if (a.shape.size() != 2 || a.shape[0] <= 0 || a.shape[1] <= 0)
            throw argument_error("depth map '" + file.string() + "' has shape " + to_string(a.shape) + "; expected (H, W)");
        ::cv::Mat out(static_cast<int>(a.shape[0]), static_cast<int>(a.shape[1]), CV_32FC1);
        std::copy(a.values.begin(), a.values.end(), out.ptr<float>(0));
        return out;
    }
    const ::cv::Mat png = cv::detail::imread_bounded(file.string(), ::cv::IMREAD_UNCHANGED, "depth map");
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
