#pragma once
/// @file
/// The plasma fractal of ImageNet-C's fog: a toroidal diamond-square height map.
///
/// @code
/// cv::Mat p = vita::corrupt::plasma_fractal(256, /*decay=*/2.0, seed);   // 256 x 256, CV_32F in [0, 1]
/// @endcode
///
/// References: A. Fournier, D. Fussell, L. Carpenter, "Computer rendering of stochastic models",
/// CACM 1982 (midpoint displacement); the reference's `plasma_fractal` (imagecorruptions, itself
/// from github.com/FLHerne/mapgen), whose wrap-around neighbours and "wibble" schedule this follows.

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include <vita/core/check.hpp>
#include <vita/corrupt/detail/random.hpp>

namespace vita::corrupt {

/// A size × size diamond-square height map, wrapped at the edges, normalised to [0, 1] (`CV_32F`).
///
/// Starting from m(0, 0) = 0 and step = size, while step >= 2 (h = step / 2):
/// squares  \f$ m(r{+}h, c{+}h) = \tfrac14 \sum_{\text{4 corners}} m + w\,U(-w, w) \f$ for r, c multiples of step;
/// diamonds \f$ m(r, c{+}h), m(r{+}h, c) = \tfrac14 \sum_{\text{4 neighbours at distance } h} m + w\,U(-w, w) \f$;
/// then step /= 2 and w /= decay, with w = 100 at first. Indices wrap modulo size.
/// Every point is drawn once, from element (row · size + column) of stream 0 of `seed`.
///
/// `size` must be a power of two (>= 1); `decay` > 0 (larger = smoother; fog uses 1.4–2).
inline ::cv::Mat plasma_fractal(int size, double decay, std::uint64_t seed)
{
    check_arg(size >= 1 && (size & (size - 1)) == 0, "size", "is " + std::to_string(size) + " but must be a power of two");
    check_greater(decay, 0.0, "decay");
    const std::uint64_t key = detail::stream_key(seed, 0);
    const int mask = size - 1;
    ::cv::Mat out = ::cv::Mat::zeros(size, size, CV_32F);
    float* m = out.ptr<float>();
    auto at = [&](int r, int c) -> float& { return m[static_cast<std::size_t>(r & mask) * size + (c & mask)]; };
    double wibble = 100.0;
    auto jitter = [&](int r, int c) {
        return static_cast<float>(wibble * wibble *
                                  (2.0 * detail::uniform_at(key, static_cast<std::uint64_t>(r) * size + c) - 1.0));
    };
    for (int step = size; step >= 2; step /= 2, wibble /= decay) {
        const int h = step / 2;
        for (int r = 0; r < size; r += step)
            for (int c = 0; c < size; c += step)
                at(r + h, c + h) = (at(r, c) + at(r + step, c) + at(r, c + step) + at(r + step, c + step)) / 4.0f +
                                   jitter(r + h, c + h);
        for (int r = 0; r < size; r += step)
            for (int c = 0; c < size; c += step) {
                at(r, c + h) = (at(r - h, c + h) + at(r + h, c + h) + at(r, c) + at(r, c + step)) / 4.0f + jitter(r, c + h);
                at(r + h, c) = (at(r + h, c - h) + at(r + h, c + h) + at(r, c) + at(r + step, c)) / 4.0f + jitter(r + h, c);
            }
    }
    double lo = 0.0, hi = 0.0;
    ::cv::minMaxLoc(out, &lo, &hi);
    for (std::size_t i = 0; i < out.total(); ++i)
        m[i] = hi > lo ? static_cast<float>((m[i] - lo) / (hi - lo)) : 0.0f;  // exactly 0 and 1 at the extremes
    return out;
}

}  // namespace vita::corrupt
