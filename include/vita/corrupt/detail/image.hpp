#pragma once
/// @file
/// The image contract shared by every corruption (8-bit, 1 or 3 channels, any size) and the two
/// conversions around the float working copy: uint8 → [0, 1] and back, clipped and rounded.

#include <cstdint>
#include <limits>
#include <string>

#include <opencv2/core.hpp>

#include <vita/config.hpp>
#include <vita/core/error.hpp>
#include <vita/cv/depth_name.hpp>

namespace vita::corrupt::detail {

/// Throws `vita::argument_error` naming `name` unless `image` is a non-empty 2-D `CV_8UC1` or
/// `CV_8UC3` matrix (3 channels are read in OpenCV's BGR order).
inline void check_image(const ::cv::Mat& image, const char* name = "image")
{
    const std::string arg = "argument '" + std::string(name) + "' ";
    if (image.empty())
        throw argument_error(arg + "is empty; expected an 8-bit image with 1 or 3 channels");
    if (image.dims != 2)
        throw argument_error(arg + "has " + std::to_string(image.dims) + " dimensions; expected a 2-D image");
    if (image.depth() != CV_8U)
        throw argument_error(arg + "holds " + cv::depth_name(image.depth()) +
                             " values; expected 8-bit unsigned (CV_8U)");
    if (image.channels() != 1 && image.channels() != 3)
        throw argument_error(arg + "has " + std::to_string(image.channels()) + " channels; expected 1 or 3");
}

/// The image as `CV_32F` in [0, 1]: x / 255.
inline ::cv::Mat to_unit(const ::cv::Mat& image)
{
    ::cv::Mat f;
    image.convertTo(f, CV_32F, 1.0 / 255.0);
    return f;
}

/// Back to uint8: round(clip(255 · x, 0, 255)), rounding half to even (`cv::saturate_cast`, the
/// default floating-point rounding mode). ImageNet-C's `np.uint8` truncates instead (docs/corruptions.md).
inline ::cv::Mat from_unit(const ::cv::Mat& unit)
{
    ::cv::Mat out;
    unit.convertTo(out, CV_8U, 255.0);
    return out;
}

/// round(clip(v, 0, 255)) as uint8, half to even, for float or double v:
/// `cv::saturate_cast<std::uint8_t>(v)` for any v but NaN, in a form that vectorises at every
/// instruction-set level: adding and subtracting 1.5 · 2^(p − 1) (p the bits of the significand)
/// rounds |v| < 2^(p − 2) to an integer in the default rounding mode and leaves larger values beyond the clip.
/// Pass a value read from memory, not a product: an instruction-set copy with FMA may fuse a
/// product a · b with the shift into one multiply-add, which rounds a · b + shift unrounded.
template <class Real>
VITA_INLINE std::uint8_t round_to_u8(Real v)
{
    constexpr Real shift = Real(1.5) * static_cast<Real>(std::uint64_t{1} << (std::numeric_limits<Real>::digits - 1));
    Real r = (v + shift) - shift;
    r = r < Real(0) ? Real(0) : r;
    r = r > Real(255) ? Real(255) : r;
    return static_cast<std::uint8_t>(static_cast<int>(r));
}

}  // namespace vita::corrupt::detail
