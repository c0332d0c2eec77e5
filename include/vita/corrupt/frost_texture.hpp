#pragma once
/// @file
/// A procedural frost texture, standing in for the six photographs of ice on glass that the
/// reference's frost corruption overlays (imagecorruptions ships them as frost1.png … frost6.jpg;
/// vita ships no images). docs/corruptions.md compares the two.
///
/// @code
/// cv::Mat ice = vita::corrupt::frost_texture(image.size(), image.channels(), seed);   // CV_8U
/// @endcode

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <vita/core/check.hpp>
#include <vita/core/noise.hpp>
#include <vita/corrupt/detail/random.hpp>

namespace vita::corrupt {

/// An icy texture of `size` with 1 or 3 (BGR) channels, `CV_8U`:
/// \f[ t = \mathrm{clip}\big(0.45 + 0.2\, n_{\mathrm{haze}} + 0.5\,(1 - |n_{\mathrm{crystal}}|)^6,\ 0, 1\big) \f]
/// with \f$n_{\mathrm{haze}}\f$ value-noise fBm (5 octaves, 6 cells across the longer side) and
/// \f$n_{\mathrm{crystal}}\f$ gradient-noise fBm (4 octaves, 12 cells), whose ridges are thin bright
/// crystal lines; blue, green, red = 255 · t · (1, 0.96, 0.9). A 1-channel texture is the luma
/// 0.2989 R + 0.587 G + 0.114 B (the reference's `rgb2gray`). The noise is evaluated on a grid of
/// a quarter of the resolution and enlarged bicubically (the reference enlarges its photographs
/// bicubically too), so the pattern scales with the image.
inline ::cv::Mat frost_texture(::cv::Size size, int channels, std::uint64_t seed)
{
    check_arg(size.width >= 1 && size.height >= 1, "size",
              "is " + std::to_string(size.width) + " x " + std::to_string(size.height) + " but must be at least 1 x 1");
    check_arg(channels == 1 || channels == 3, "channels", "is " + std::to_string(channels) + " but must be 1 or 3");
    const std::uint64_t haze_key = detail::stream_key(seed, 0), crystal_key = detail::stream_key(seed, 1);
    const ::cv::Size coarse((size.width + 3) / 4, (size.height + 3) / 4);
    const double cells = 1.0 / std::max(coarse.width, coarse.height);
    ::cv::Mat t(coarse, CV_32F);
    for (int r = 0; r < coarse.height; ++r)
        for (int c = 0; c < coarse.width; ++c) {
            const double u = c * cells, v = r * cells;
            const double haze = vita::fbm_value(haze_key, 6.0 * u, 6.0 * v, {5, 2.0, 0.5});
            const double ridge = 1.0 - std::abs(vita::fbm(crystal_key, 12.0 * u, 12.0 * v, {4, 2.0, 0.5}));
            t.at<float>(r, c) = static_cast<float>(std::clamp(0.45 + 0.2 * haze + 0.5 * std::pow(ridge, 6.0), 0.0, 1.0));
        }
    ::cv::Mat fine;
    ::cv::resize(t, fine, size, 0, 0, ::cv::INTER_CUBIC);
    const ::cv::Scalar tint = channels == 3 ? ::cv::Scalar(255.0, 0.96 * 255.0, 0.9 * 255.0)
                                            : ::cv::Scalar(255.0 * (0.2989 * 0.9 + 0.587 * 0.96 + 0.114));
    ::cv::Mat out;
    if (channels == 3) {
        ::cv::Mat bgr;
        ::cv::merge(std::vector<::cv::Mat>{fine, fine, fine}, bgr);
        ::cv::multiply(bgr, tint, bgr);
        bgr.convertTo(out, CV_8U);
    } else {
        fine.convertTo(out, CV_8U, tint[0]);
    }
    return out;
}

}  // namespace vita::corrupt
