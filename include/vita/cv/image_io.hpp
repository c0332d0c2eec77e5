#pragma once
/// @file
/// Reading and writing 8-bit and 16-bit images (PNG and whatever else OpenCV's imgcodecs reads)
/// as row-major host buffers. Needs the `vita::opencv` target.
///
/// Writes go to a temporary name in the same folder and are renamed into place, so a file under
/// its final name is always complete: batch tools can resume by skipping outputs that exist.
///
/// @code
/// auto depth = vita::cv::read_image<std::uint16_t>("depth/000001.png");   // (H, W), 1 channel
/// vita::cv::write_image("risk.png", values.data(), {H, W, 1});
/// @endcode

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <type_traits>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <vita/core/error.hpp>

namespace vita::cv {

/// The extents of an image: rows, columns and interleaved channels (BGR order for 3 channels, as OpenCV).
struct image_extent
{
    std::int64_t rows = 0, cols = 0, channels = 1;
};

/// An owning row-major image with interleaved channels.
template <class T>
struct raster
{
    image_extent extent;
    std::vector<T> values;
};

namespace detail {

template <class T>
constexpr int cv_depth()
{
    if constexpr (std::is_same_v<T, std::uint8_t>)
        return CV_8U;
    else if constexpr (std::is_same_v<T, std::uint16_t>)
        return CV_16U;
    else
        static_assert(sizeof(T) == 0, "vita: images are read and written as uint8 or uint16");
}

inline const char* depth_name(int depth)
{
    switch (depth) {
    case CV_8U: return "8-bit unsigned";
    case CV_8S: return "8-bit signed";
    case CV_16U: return "16-bit unsigned";
    case CV_16S: return "16-bit signed";
    case CV_32S: return "32-bit integer";
    case CV_32F: return "32-bit float";
    case CV_64F: return "64-bit float";
    default: return "unknown";
    }
}

}  // namespace detail

/// Reads `path` unchanged (no conversion of depth or channels). Throws `vita::io_error` when the
/// file is missing or unreadable, or its element type is not `T` (uint8 or uint16).
template <class T>
raster<T> read_image(const std::string& path)
{
    if (!std::filesystem::is_regular_file(path))
        throw io_error("cannot open image '" + path + "': no such file");
    const ::cv::Mat m = ::cv::imread(path, ::cv::IMREAD_UNCHANGED);
    if (m.empty())
        throw corrupt_file_error("cannot read image '" + path + "' (not an image format OpenCV decodes, or corrupt)");
    if (m.depth() != detail::cv_depth<T>())
        throw io_error("image '" + path + "' holds " + detail::depth_name(m.depth()) + " values; expected " +
                       detail::depth_name(detail::cv_depth<T>()));
    raster<T> out{{m.rows, m.cols, m.channels()}, {}};
    out.values.resize(static_cast<std::size_t>(m.total() * m.channels()));
    const ::cv::Mat dst(m.rows, m.cols, m.type(), out.values.data());
    m.copyTo(dst);
    return out;
}

/// Writes `rows·cols·channels` row-major values from `data` to `path` (format from the
/// extension; PNG keeps 16 bits). Atomic: a temporary file in the same folder is renamed into place.
template <class T>
void write_image(const std::string& path, const T* data, const image_extent& extent)
{
    const ::cv::Mat m(static_cast<int>(extent.rows), static_cast<int>(extent.cols),
                      CV_MAKETYPE(detail::cv_depth<T>(), static_cast<int>(extent.channels)), const_cast<T*>(data));
    const auto dot = path.find_last_of('.');
    const std::string ext = dot == std::string::npos ? std::string() : path.substr(dot);
    const std::string tmp = path + ".part" + ext;  // keeps the extension that selects the encoder
    bool ok = false;
    try {
        ok = ::cv::imwrite(tmp, m);
    } catch (const ::cv::Exception& e) {
        throw io_error("cannot write image '" + path + "': " + e.what());
    }
    if (!ok)
        throw io_error("cannot write image '" + path + "' (unwritable folder or unsupported extension)");
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
        throw io_error("cannot rename '" + tmp + "' to '" + path + "'");
}

template <class T>
void write_image(const std::string& path, const raster<T>& image)
{
    write_image(path, image.values.data(), image.extent);
}

}  // namespace vita::cv
