#pragma once
/// @file
/// Reading and writing 8-bit and 16-bit images (PNG, JPEG, TIFF, BMP, WebP and PNM, through
/// OpenCV's imgcodecs) as row-major host buffers. Needs the `vita::opencv` target.
///
/// Reads refuse a file whose first bytes are not the signature of one of those formats (OpenCV
/// would pick any decoder it has from the bytes, and some abort the process on malformed input),
/// and, before OpenCV allocates anything, a PNG whose header declares more pixels than
/// its bytes can hold (deflate compresses at most 1032:1, so a 67-byte file that declares
/// 30000 × 30000 pixels is corrupt, not a 900 MB image), and turn OpenCV's own refusals (an image
/// over its 2^30-pixel limit) into `vita::io_error`s that name the file.
///
/// Writes go to a temporary name in the same folder and are renamed into place, so a file under
/// its final name is always complete: batch tools can resume by skipping outputs that exist.
///
/// @code
/// auto depth = vita::cv::read_image<std::uint16_t>("depth/000001.png");   // (H, W), 1 channel
/// vita::cv::write_image("risk.png", values.data(), {H, W, 1});
/// @endcode

#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <type_traits>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <vita/core/error.hpp>
#include <vita/cv/depth_name.hpp>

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

/// Why the PNG at `path` cannot hold the image its header declares, or "" (also for a file that is
/// not a PNG: its decoder checks it). The filtered image data — one filter byte per row and the
/// packed samples — is deflated, and deflate's best ratio is 1032:1, so a file of S bytes holds at
/// most 1032·S bytes of it.
inline std::string png_size_problem(const std::string& path)
{
    unsigned char h[26];  // signature (8), IHDR length (4) and type (4), width, height (4 + 4), bit depth, colour type
    std::ifstream in(path, std::ios::binary);
    if (!in.read(reinterpret_cast<char*>(h), sizeof h) || std::memcmp(h, "\x89PNG\r\n\x1a\n", 8) != 0 ||
        std::memcmp(h + 12, "IHDR", 4) != 0)
        return {};
    const auto be32 = [&](int at) {
        return std::uint32_t{h[at]} << 24 | std::uint32_t{h[at + 1]} << 16 | std::uint32_t{h[at + 2]} << 8 | h[at + 3];
    };
    const double width = be32(16), height = be32(20), bits = h[24];
    const int colour = h[25];
    const double samples = colour == 2 ? 3 : colour == 4 ? 2 : colour == 6 ? 4 : 1;  // RGB, grey+alpha, RGBA
    const double data = height * (1 + std::ceil(width * samples * bits / 8));
    std::error_code ec;
    const auto size = static_cast<double>(std::filesystem::file_size(path, ec));
    if (ec || data <= 1032 * size)
        return {};
    char data_bytes[32];  // up to 2^32 rows of 2^32 · 4 · 255 bits: beyond 64-bit integers, so printed from the double
    std::snprintf(data_bytes, sizeof data_bytes, "%.0f", data);
    return "its header declares " + std::to_string(be32(16)) + " x " + std::to_string(be32(20)) + " pixels (" +
           data_bytes + " bytes of image data) but a PNG of " +
           std::to_string(static_cast<std::uint64_t>(size)) + " bytes holds at most 1032 times its size";
}

/// The name of the image format whose signature starts `path`, among those vita hands to OpenCV
/// (PNG, JPEG, TIFF, BMP, WebP, PNM/PFM), or "" for any other file. OpenCV picks its decoder from
/// the bytes, not the name, and some of its decoders abort the process on malformed input instead
/// of failing: a file with "DICM" at byte 128 went to GDCM, whose assertion killed the program
/// (docs/fuzzing.md #16). The datasets vita reads are PNG and JPEG.
inline std::string image_signature(const std::string& path)
{
    unsigned char h[12] = {};
    std::ifstream in(path, std::ios::binary);
    in.read(reinterpret_cast<char*>(h), sizeof h);
    const auto n = in.gcount();
    const auto starts = [&](const char* magic, std::size_t length, std::size_t at = 0) {
        return static_cast<std::size_t>(n) >= at + length && std::memcmp(h + at, magic, length) == 0;
    };
    if (starts("\x89PNG\r\n\x1a\n", 8))
        return "PNG";
    if (starts("\xff\xd8\xff", 3))
        return "JPEG";
    if (starts("II*\0", 4) || starts("MM\0*", 4))
        return "TIFF";
    if (starts("BM", 2))
        return "BMP";
    if (starts("RIFF", 4) && starts("WEBP", 4, 8))
        return "WebP";
    if (n >= 3 && (h[0] == 'P') && ((h[1] >= '1' && h[1] <= '7') || h[1] == 'F' || h[1] == 'f') &&
        std::isspace(h[2]))
        return "PNM";
    return {};
}

/// `cv::imread(path, flags)` after the checks of the file comment, never empty. Throws, naming
/// `what` and the file, `vita::corrupt_file_error` for a PNG whose header declares more pixels than
/// its bytes can hold and for a file OpenCV does not decode (truncated, not an image), and
/// `vita::io_error` for a missing file and for OpenCV's own refusals (its pixel limit).
inline ::cv::Mat imread_bounded(const std::string& path, int flags, const std::string& what)
{
    if (!std::filesystem::is_regular_file(path))
        throw io_error("cannot open " + what + " '" + path + "': no such file");
    if (image_signature(path).empty())
        throw corrupt_file_error("cannot read " + what + " '" + path +
                                 "': not a PNG, JPEG, TIFF, BMP, WebP or PNM file (its first bytes are no image "
                                 "signature that vita hands to OpenCV)");
    if (const auto problem = png_size_problem(path); !problem.empty())
        throw corrupt_file_error("cannot read " + what + " '" + path + "': " + problem);
    ::cv::Mat m;
    try {
        m = ::cv::imread(path, flags);
    } catch (const ::cv::Exception& e) {
        throw io_error("cannot read " + what + " '" + path + "': " + e.what());
    }
    if (m.empty())
        throw corrupt_file_error("cannot read " + what + " '" + path + "' (not an image format OpenCV decodes, or corrupt)");
    return m;
}

}  // namespace detail

/// Reads `path` unchanged (no conversion of depth or channels). Throws `vita::corrupt_file_error`
/// when its bytes do not decode, `vita::io_error` when it is missing or its element type is not
/// `T` (uint8 or uint16).
template <class T>
raster<T> read_image(const std::string& path)
{
    const ::cv::Mat m = detail::imread_bounded(path, ::cv::IMREAD_UNCHANGED, "image");
    if (m.depth() != detail::cv_depth<T>())
        throw io_error("image '" + path + "' holds " + depth_name(m.depth()) + " values; expected " +
                       depth_name(detail::cv_depth<T>()));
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
