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

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include <vita/config.hpp>
#include <vita/core/check.hpp>
#include <vita/core/isa.hpp>
#include <vita/corrupt/detail/random.hpp>

namespace vita::corrupt {
namespace detail {

/// The heights of `plasma_fractal` before normalisation, with their extremes.
struct plasma_heights
{
    ::cv::Mat values;  ///< size × size, `CV_32F`
    float lo = 0.0f;   ///< the smallest height (<= 0: m(0, 0) = 0)
    float hi = 0.0f;   ///< the largest height (>= 0)
};

/// Running extremes in 8 lanes, so that the loops that fold values into them vectorise.
struct lane_extremes
{
    float lo[8] = {};
    float hi[8] = {};
};

/// One line of `count` points of a diamond-square step, j < count, s = `stride`:
/// line[j] = (p0[j s] + p1[j s] + p2[j s] + p3[j s]) / 4 + (float) w² (2 u_{n0 + j s} − 1),
/// u_n = `uniform_at(key, n)`; folds the points into `e`.
VITA_INLINE void jittered_means(const float* p0, const float* p1, const float* p2, const float* p3, int stride, int count,
                                std::uint64_t key, std::uint64_t n0, double w2, float* __restrict line, lane_extremes& e)
{
    for (int j = 0; j < count; ++j) {
        const auto o = static_cast<std::size_t>(j) * static_cast<std::size_t>(stride);
        line[j] = (p0[o] + p1[o] + p2[o] + p3[o]) / 4.0f + static_cast<float>(w2 * (2.0 * uniform_at(key, n0 + o) - 1.0));
    }
    float lo[8], hi[8];
    for (int k = 0; k < 8; ++k) {
        lo[k] = e.lo[k];
        hi[k] = e.hi[k];
    }
    int j = 0;
    for (; j + 8 <= count; j += 8)
        for (int k = 0; k < 8; ++k) {
            lo[k] = line[j + k] < lo[k] ? line[j + k] : lo[k];
            hi[k] = hi[k] < line[j + k] ? line[j + k] : hi[k];
        }
    for (; j < count; ++j) {
        lo[0] = line[j] < lo[0] ? line[j] : lo[0];
        hi[0] = hi[0] < line[j] ? line[j] : hi[0];
    }
    for (int k = 0; k < 8; ++k) {
        e.lo[k] = lo[k];
        e.hi[k] = hi[k];
    }
}

/// The diamond-square map of `plasma_fractal`, not normalised. Each step computes its squares,
/// then its two kinds of diamonds (which read only corners and square centres, never each other)
/// a line at a time with `jittered_means`, so the order of the points differs from a scan but
/// every point is the same float expression of the same values.
inline plasma_heights diamond_square(int size, double decay, std::uint64_t seed)
{
    plasma_heights out;
    out.values.create(size, size, CV_32F);
    float* m = out.values.ptr<float>();
    m[0] = 0.0f;
    const std::uint64_t key = stream_key(seed, 0);
    const int mask = size - 1;
    auto row = [&](int r) { return m + static_cast<std::size_t>(r & mask) * size; };
    std::vector<float> buffer(static_cast<std::size_t>(size));
    lane_extremes e;
    isa::run([&]() VITA_INLINE_LAMBDA {
        float* line = buffer.data();
        auto scatter = [&](float* to, int count, int step) {
            for (int j = 0; j < count; ++j)
                to[static_cast<std::size_t>(j) * step] = line[j];
        };
        double wibble = 100.0;
        for (int step = size; step >= 2; step /= 2, wibble /= decay) {
            const int h = step / 2, count = size / step, last = size - step;
            const double w2 = wibble * wibble;
            // squares (r + h, c + h), c = j step: the corners in rows r and r + step; the last line wraps to column 0
            for (int r = 0; r < size; r += step) {
                const float *a = row(r), *b = row(r + step);
                const std::uint64_t n0 = static_cast<std::uint64_t>(r + h) * size + h;
                jittered_means(a, b, a + step, b + step, step, count - 1, key, n0, w2, line, e);
                jittered_means(a + last, b + last, a, b, step, 1, key, n0 + last, w2, line + count - 1, e);
                scatter(row(r + h) + h, count, step);
            }
            // diamonds (r, c + h): the square centres above and below, the corners left and right (the last wraps)
            for (int r = 0; r < size; r += step) {
                const float *up = row(r - h) + h, *down = row(r + h) + h, *mid = row(r);
                const std::uint64_t n0 = static_cast<std::uint64_t>(r) * size + h;
                jittered_means(up, down, mid, mid + step, step, count - 1, key, n0, w2, line, e);
                jittered_means(up + last, down + last, mid + last, mid, step, 1, key, n0 + last, w2, line + count - 1, e);
                scatter(row(r) + h, count, step);
            }
            // diamonds (r + h, c): the square centres left and right (the first wraps), the corners above and below
            for (int r = 0; r < size; r += step) {
                const float *mid = row(r + h), *a = row(r), *b = row(r + step);
                const std::uint64_t n0 = static_cast<std::uint64_t>(r + h) * size;
                jittered_means(mid + size - h, mid + h, a, b, step, 1, key, n0, w2, line, e);
                jittered_means(mid + step - h, mid + step + h, a + step, b + step, step, count - 1, key, n0 + step, w2,
                               line + 1, e);
                scatter(row(r + h), count, step);
            }
        }
    });
    for (int k = 0; k < 8; ++k) {
        out.lo = e.lo[k] < out.lo ? e.lo[k] : out.lo;
        out.hi = out.hi < e.hi[k] ? e.hi[k] : out.hi;
    }
    return out;
}

}  // namespace detail

/// A size × size diamond-square height map, wrapped at the edges, normalised to [0, 1] (`CV_32F`).
///
/// Starting from m(0, 0) = 0 and step = size, while step >= 2 (h = step / 2):
/// squares  \f$ m(r{+}h, c{+}h) = \tfrac14 \sum_{\text{4 corners}} m + w\,U(-w, w) \f$ for r, c multiples of step;
/// diamonds \f$ m(r, c{+}h), m(r{+}h, c) = \tfrac14 \sum_{\text{4 neighbours at distance } h} m + w\,U(-w, w) \f$;
/// then step /= 2 and w /= decay, with w = 100 at first. Indices wrap modulo size.
/// Every point is drawn once, from element (row · size + column) of stream 0 of `seed`; the map is
/// computed in float, normalised in double: (m − min) / (max − min).
///
/// `size` must be a power of two (>= 1); `decay` > 0 (larger = smoother; fog uses 1.4–2).
inline ::cv::Mat plasma_fractal(int size, double decay, std::uint64_t seed)
{
    check_arg(size >= 1 && (size & (size - 1)) == 0, "size", "is " + std::to_string(size) + " but must be a power of two");
    check_greater(decay, 0.0, "decay");
    detail::plasma_heights heights = detail::diamond_square(size, decay, seed);
    float* m = heights.values.ptr<float>();
    const double lo = heights.lo, range = static_cast<double>(heights.hi) - lo;
    const std::size_t n = heights.values.total();
    isa::run([&]() VITA_INLINE_LAMBDA {
        for (std::size_t i = 0; i < n; ++i)
            m[i] = range > 0.0 ? static_cast<float>((m[i] - lo) / range) : 0.0f;  // exactly 0 and 1 at the extremes
    });
    return heights.values;
}

}  // namespace vita::corrupt
