#pragma once
/// @file
/// Colour maps for previews: scalar maps to 8-bit BGR (OpenCV's channel order).
///
/// `turbo` is Google's perceptually smooth rainbow (A. Mikhailov, "Turbo, An Improved Rainbow
/// Colormap for Visualization", Google AI Blog, 2019), evaluated with its published polynomial
/// approximation; `gray` is linear. Both take t ∈ [0, 1] (clamped).
///
/// @code
/// auto bgr = vita::cv::colorize(risk.data(), {H, W, 1}, 0.0, 1.0, vita::cv::turbo, valid.data());
/// @endcode

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include <vita/core/check.hpp>
#include <vita/cv/image_io.hpp>

namespace vita::cv {

/// A colour as blue, green, red.
using bgr = std::array<std::uint8_t, 3>;

namespace detail {
inline std::uint8_t to_byte(double v) { return static_cast<std::uint8_t>(std::clamp(v, 0.0, 1.0) * 255.0 + 0.5); }
}  // namespace detail

/// Turbo at t ∈ [0, 1] (polynomial fit to the reference table, max error < 1/255 per channel).
inline bgr turbo(double t)
{
    t = std::clamp(t, 0.0, 1.0);
    const double r = 0.13572138 + t * (4.61539260 + t * (-42.66032258 + t * (132.13108234 + t * (-152.94239396 + t * 59.28637943))));
    const double g = 0.09140261 + t * (2.19418839 + t * (4.84296658 + t * (-14.18503333 + t * (4.27729857 + t * 2.82956604))));
    const double b = 0.10667330 + t * (12.64194608 + t * (-60.58204836 + t * (110.36276771 + t * (-89.90310912 + t * 27.34824973))));
    return {detail::to_byte(b), detail::to_byte(g), detail::to_byte(r)};
}

/// Linear gray at t ∈ [0, 1].
inline bgr gray(double t)
{
    const auto v = detail::to_byte(t);
    return {v, v, v};
}

/// Maps the single-channel `values` (extent.channels == 1) linearly from [lo, hi] to [0, 1] and
/// through `map`; pixels where `valid` (optional, same extent) is 0, or the value is not finite,
/// are black. Throws `vita::argument_error` unless lo < hi.
template <class T, class Colormap = bgr (*)(double)>
raster<std::uint8_t> colorize(const T* values, const image_extent& extent, double lo, double hi,
                              Colormap map = turbo, const T* valid = nullptr)
{
    check_arg(extent.channels == 1, "values", "must have one channel");
    check_arg(lo < hi, "lo, hi", "must satisfy lo < hi, got " + std::to_string(lo) + " and " + std::to_string(hi));
    raster<std::uint8_t> out{{extent.rows, extent.cols, 3}, {}};
    const auto n = static_cast<std::size_t>(extent.rows * extent.cols);
    out.values.assign(3 * n, 0);
    for (std::size_t i = 0; i < n; ++i) {
        const double v = static_cast<double>(values[i]);
        if ((valid && valid[i] == T(0)) || !std::isfinite(v))
            continue;
        const bgr c = map((v - lo) / (hi - lo));
        std::copy(c.begin(), c.end(), out.values.begin() + static_cast<std::ptrdiff_t>(3 * i));
    }
    return out;
}

}  // namespace vita::cv
