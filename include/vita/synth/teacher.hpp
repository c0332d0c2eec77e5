#pragma once
/// @file
/// A simulated monocular depth teacher standing in for DepthAnything 3 (the paper's frozen
/// geometry teacher, Sec. III-E): relative inverse depth, known only up to scale and shift, with
/// smooth large-scale errors, blurred edges, fine noise and optionally missing pixels.
///
/// \f[ d = B^{k} * \Big( (s\, Z^{-1} + t)\,\big(1 + a\, n(p)\big) + \sigma\, s\, \max_q Z^{-1}(q)\; \epsilon(p) \Big) \f]
/// with true z-depth Z (sky: Z⁻¹ = 0), scale s and shift t drawn per image, n smooth value noise
/// (wavelength W/4) for the teacher's low-frequency distortion of amplitude a, ε approximately
/// standard normal per pixel, and B the binomial kernel [1 2 1]/4 applied k = round(2 σ_b²) times
/// per axis (a Gaussian of standard deviation ≈ σ_b px), so the output is smooth like a network's.
/// Missing pixels (NaN) come in smooth blobs. With a = σ = σ_b = 0, d is exactly affine in Z⁻¹,
/// which is what the scale–shift-invariant loss of the paper assumes.
///
/// @code
/// auto t = vita::synth::simulate_teacher(f, {}, seed);   // t.inverse_depth, t.scale, t.shift
/// @endcode

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <vita/core/check.hpp>
#include <vita/core/noise.hpp>
#include <vita/core/random.hpp>
#include <vita/synth/render.hpp>

namespace vita::synth {

/// Parameters of the teacher.
struct teacher_options
{
    double scale_min = 0.5;         ///< range of s; 0 < min <= max
    double scale_max = 2.0;
    double shift_min = 0.0;         ///< range of t; min <= max
    double shift_max = 0.3;
    double distortion = 0.03;       ///< a, relative amplitude of the smooth distortion; in [0, 1)
    double noise = 0.005;           ///< σ, relative to the map's range, before the blur; >= 0
    double blur_sigma = 1.0;        ///< σ_b (px); >= 0
    double missing_fraction = 0.0;  ///< fraction of pixels set to NaN; in [0, 1)
};

inline void check(const teacher_options& o)
{
    check_greater(o.scale_min, 0.0, "teacher.scale_min");
    check_at_least(o.scale_max, o.scale_min, "teacher.scale_max");
    check_at_least(o.shift_max, o.shift_min, "teacher.shift_max");
    check_arg(o.distortion >= 0.0 && o.distortion < 1.0, "teacher.distortion",
              "is " + std::to_string(o.distortion) + " but must be in [0, 1)");
    check_at_least(o.noise, 0.0, "teacher.noise");
    check_at_least(o.blur_sigma, 0.0, "teacher.blur_sigma");
    check_arg(o.missing_fraction >= 0.0 && o.missing_fraction < 1.0, "teacher.missing_fraction",
              "is " + std::to_string(o.missing_fraction) + " but must be in [0, 1)");
}

/// The teacher's prediction for one frame.
struct teacher_output
{
    std::vector<float> inverse_depth;  ///< H × W relative inverse depth; NaN where missing
    double scale = 1.0;                ///< the drawn s
    double shift = 0.0;                ///< the drawn t
};

inline teacher_output simulate_teacher(const frame& f, const teacher_options& o, std::uint64_t seed)
{
    check(o);
    random_stream rng{seed};
    teacher_output out;
    out.scale = rng.uniform(o.scale_min, o.scale_max);
    out.shift = rng.uniform(o.shift_min, o.shift_max);
    const int W = f.width, H = f.height;
    std::vector<double> d(f.pixels());
    double max_inverse = 0.0;
    for (float v : f.inverse_depth)
        max_inverse = std::max(max_inverse, static_cast<double>(v));
    const double sigma = o.noise * out.scale * max_inverse;
    const std::uint64_t warp = rng.next(), grain = rng.next();
    const double wavelength = W / 4.0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * W + x;
            double v = out.scale * f.inverse_depth[i] + out.shift;
            if (o.distortion > 0.0)
                v *= 1.0 + o.distortion * value_noise(warp, x / wavelength, y / wavelength);
            if (sigma > 0.0) {
                random_stream e{hash(grain, i)};
                v += sigma * e.normal();
            }
            d[i] = v;
        }
    const int passes = static_cast<int>(std::lround(2.0 * o.blur_sigma * o.blur_sigma));
    std::vector<double> tmp(d.size());
    for (int k = 0; k < passes; ++k) {
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                const std::size_t i = static_cast<std::size_t>(y) * W + x;
                tmp[i] = 0.25 * (d[i - (x > 0)] + 2.0 * d[i] + d[i + (x + 1 < W)]);
            }
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                const std::size_t i = static_cast<std::size_t>(y) * W + x;
                d[i] = 0.25 * (tmp[i - (y > 0 ? W : 0)] + 2.0 * tmp[i] + tmp[i + (y + 1 < H ? W : 0)]);
            }
    }
    out.inverse_depth.assign(d.begin(), d.end());
    if (o.missing_fraction > 0.0) {
        const std::uint64_t blobs = rng.next();
        const double wavelength = W / 10.0;
        std::vector<double> field(d.size());
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x)
                field[static_cast<std::size_t>(y) * W + x] = value_noise(blobs, x / wavelength, y / wavelength);
        std::vector<double> sorted = field;
        const auto k = static_cast<std::size_t>(std::floor((1.0 - o.missing_fraction) * (sorted.size() - 1)));
        std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(k), sorted.end());
        const double threshold = sorted[k];
        for (std::size_t i = 0; i < d.size(); ++i)
            if (field[i] > threshold)
                out.inverse_depth[i] = std::numeric_limits<float>::quiet_NaN();
    }
    return out;
}

}  // namespace vita::synth
