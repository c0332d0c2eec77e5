#pragma once
/// @file
/// Counter-based randomness and seeded noise for the synthetic world.
///
/// Every random number of the world is a pure function of (seed, counter), computed with 64-bit
/// integer arithmetic (the SplitMix64 finaliser), so a seed gives the same world on any machine
/// and compiler. No `std::*_distribution` is used anywhere: their output is
/// implementation-defined.
///
/// @code
/// vita::synth::random_stream rng{seed};
/// double h = vita::synth::fbm(seed, x / 20.0, y / 20.0, {/*octaves=*/4});
/// @endcode
///
/// References: G. Steele, D. Lea, C. Flood, "Fast splittable pseudorandom number generators",
/// OOPSLA 2014 (SplitMix64); K. Perlin, "Improving noise", SIGGRAPH 2002 (gradient noise, quintic fade).

#include <cmath>
#include <cstdint>

namespace vita::synth {

/// SplitMix64 finaliser: a bijective avalanche mix of 64 bits.
constexpr std::uint64_t mix64(std::uint64_t z)
{
    z += 0x9e3779b97f4a7c15ull;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

/// Hash of a seed and up to three integer coordinates (lattice points, counters, stream ids).
constexpr std::uint64_t hash(std::uint64_t seed, std::uint64_t a, std::uint64_t b = 0, std::uint64_t c = 0)
{
    return mix64(mix64(mix64(seed ^ mix64(a)) + b) + c);
}

/// A cheap hash of a lattice point (i, j) for noise: one SplitMix64 finalisation of a Weyl-style
/// combination (i and j are wrapped to 64 bits, so negative coordinates are fine).
constexpr std::uint64_t lattice_hash(std::uint64_t seed, std::int64_t i, std::int64_t j)
{
    return mix64(seed + static_cast<std::uint64_t>(i) * 0x9e3779b97f4a7c15ull + static_cast<std::uint64_t>(j) * 0xc2b2ae3d27d4eb4full);
}

/// The top 53 bits of `h` as a double in [0, 1).
constexpr double to_unit(std::uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

/// A counter-based stream of random numbers: value n is `hash(seed, n)`.
///
/// Sub-streams (`fork`) are independent of each other, so drawing more numbers in one part of the
/// generator (more rocks) never changes another part (the terrain).
class random_stream
{
public:
    explicit random_stream(std::uint64_t seed) : seed_(seed) {}

    /// The next 64 random bits.
    std::uint64_t next() { return hash(seed_, counter_++); }
    /// Uniform in [lo, hi).
    double uniform(double lo = 0.0, double hi = 1.0) { return lo + (hi - lo) * to_unit(next()); }
    /// Uniform integer in [lo, hi] (multiply-shift; bias below 2^-32).
    long integer(long lo, long hi)
    {
        const auto range = static_cast<std::uint64_t>(hi - lo) + 1;
        return lo + static_cast<long>(((next() >> 32) * range) >> 32);
    }
    /// True with probability p.
    bool bernoulli(double p) { return uniform() < p; }
    /// +1 or -1 with equal probability.
    int sign() { return (next() >> 63) ? 1 : -1; }
    /// Approximately standard normal: the Irwin–Hall sum of four uniforms, rescaled to unit
    /// variance (support ±3.46); basic arithmetic only, hence bit-exact everywhere.
    double normal()
    {
        const double s = uniform() + uniform() + uniform() + uniform();
        return (s - 2.0) * 1.7320508075688772;
    }
    /// An independent stream identified by `id`.
    random_stream fork(std::uint64_t id) const { return random_stream(hash(seed_, 0x5eedull, id)); }

    std::uint64_t seed() const { return seed_; }

private:
    std::uint64_t seed_;
    std::uint64_t counter_ = 0;
};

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

}  // namespace vita::synth
