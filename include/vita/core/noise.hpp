#pragma once
/// @file
/// Seeded 2-D noise: value noise, gradient (Perlin) noise and their fractal sums (fBm).
///
/// Pure functions of (seed, x, y) over the lattice hash of `<vita/core/random.hpp>`, with basic
/// arithmetic only (no library call, no trigonometry at run time), hence the same values on any
/// machine. Used by the synthetic world's terrain and textures (`vita/synth/`) and the frost
/// texture of the corruptions (`vita/corrupt/`); `tests/core/test_noise.cpp` pins values.
///
/// @code
/// double h = vita::fbm(seed, x / 20.0, y / 20.0, {/*octaves=*/4});
/// double t = vita::fbm_value(seed, x, y, {5, 2.0, 0.6});  // cheaper, for textures
/// @endcode
///
/// Reference: K. Perlin, "Improving noise", SIGGRAPH 2002 (gradient noise, quintic fade).

#include <cstdint>

#include <vita/core/random.hpp>

namespace vita {

namespace detail {

/// floor(x) for |x| < 2^62, without a library call (exact: truncation, then one correction).
inline double floor_fast(double x)
{
    const double t = static_cast<double>(static_cast<std::int64_t>(x));
    return t > x ? t - 1.0 : t;
}

constexpr double quintic(double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }

/// Unit gradients at 22.5° steps (exact constants, no trigonometry at run time).
constexpr double gradient_table[16][2] = {
    {1.0, 0.0},
    {0.9238795325112867, 0.3826834323650898},
    {0.7071067811865476, 0.7071067811865476},
    {0.3826834323650898, 0.9238795325112867},
    {0.0, 1.0},
    {-0.3826834323650898, 0.9238795325112867},
    {-0.7071067811865476, 0.7071067811865476},
    {-0.9238795325112867, 0.3826834323650898},
    {-1.0, 0.0},
    {-0.9238795325112867, -0.3826834323650898},
    {-0.7071067811865476, -0.7071067811865476},
    {-0.3826834323650898, -0.9238795325112867},
    {0.0, -1.0},
    {0.3826834323650898, -0.9238795325112867},
    {0.7071067811865476, -0.7071067811865476},
    {0.9238795325112867, -0.3826834323650898},
};

inline double corner(std::uint64_t seed, std::int64_t i, std::int64_t j, double fx, double fy)
{
    const auto& g = gradient_table[lattice_hash(seed, i, j) >> 60];
    return g[0] * fx + g[1] * fy;
}

}  // namespace detail

/// Value noise: hashed lattice values in [-1, 1] blended with the quintic fade; C² smooth.
/// Wavelength 1 (one lattice cell per unit of x and y).
inline double value_noise(std::uint64_t seed, double x, double y)
{
    const double fx = detail::floor_fast(x), fy = detail::floor_fast(y);
    const auto i = static_cast<std::int64_t>(fx), j = static_cast<std::int64_t>(fy);
    const double u = detail::quintic(x - fx), v = detail::quintic(y - fy);
    auto at = [&](std::int64_t a, std::int64_t b) { return 2.0 * to_unit(lattice_hash(seed, a, b)) - 1.0; };
    const double a = at(i, j), b = at(i + 1, j), c = at(i, j + 1), d = at(i + 1, j + 1);
    return a + u * (b - a) + v * (c - a) + u * v * (a - b - c + d);
}

/// Gradient (Perlin) noise in [-1, 1] (the 2-D maximum √2/2 rescaled to 1); zero on the lattice.
inline double gradient_noise(std::uint64_t seed, double x, double y)
{
    const double fx = detail::floor_fast(x), fy = detail::floor_fast(y);
    const auto i = static_cast<std::int64_t>(fx), j = static_cast<std::int64_t>(fy);
    const double rx = x - fx, ry = y - fy;
    const double u = detail::quintic(rx), v = detail::quintic(ry);
    const double a = detail::corner(seed, i, j, rx, ry);
    const double b = detail::corner(seed, i + 1, j, rx - 1.0, ry);
    const double c = detail::corner(seed, i, j + 1, rx, ry - 1.0);
    const double d = detail::corner(seed, i + 1, j + 1, rx - 1.0, ry - 1.0);
    return 1.4142135623730951 * (a + u * (b - a) + v * (c - a) + u * v * (a - b - c + d));
}

/// Fractal Brownian motion parameters.
struct fbm_options
{
    int octaves = 4;          ///< number of summed octaves, >= 1
    double lacunarity = 2.0;  ///< frequency ratio between octaves (typically 2)
    double gain = 0.5;        ///< amplitude ratio between octaves, in (0, 1)
};

namespace detail {

/// \f$\sum_{k<K} g^k\, n_k(\lambda^k x, \lambda^k y) / \sum_{k<K} g^k\f$ for a noise `n(seed, x, y)`.
template <class Noise>
double fractal_sum(Noise noise, std::uint64_t seed, double x, double y, const fbm_options& o)
{
    double sum = 0.0, norm = 0.0, amplitude = 1.0, frequency = 1.0;
    for (int k = 0; k < o.octaves; ++k) {
        sum += amplitude * noise(mix64(seed + static_cast<std::uint64_t>(k)), x * frequency, y * frequency);
        norm += amplitude;
        amplitude *= o.gain;
        frequency *= o.lacunarity;
    }
    return sum / norm;
}

}  // namespace detail

/// Fractal Brownian motion of gradient noise, normalised to [-1, 1]:
/// \f[ f(x, y) = \frac{\sum_{k<K} g^k\, n_k(\lambda^k x, \lambda^k y)}{\sum_{k<K} g^k} \f]
/// with \f$n_k\f$ gradient noise of seed `mix64(seed + k)`.
inline double fbm(std::uint64_t seed, double x, double y, const fbm_options& o = {})
{
    return detail::fractal_sum([](std::uint64_t s, double u, double v) { return gradient_noise(s, u, v); }, seed, x, y, o);
}

/// The same sum over value noise (cheaper; used for textures).
inline double fbm_value(std::uint64_t seed, double x, double y, const fbm_options& o = {})
{
    return detail::fractal_sum([](std::uint64_t s, double u, double v) { return value_noise(s, u, v); }, seed, x, y, o);
}

}  // namespace vita
