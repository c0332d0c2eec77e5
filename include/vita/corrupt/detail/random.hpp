#pragma once
/// @file
/// Counter-based random numbers for the corruptions: element n of a stream is a pure function of
/// (key, n), so every pixel's draw is independent of the order of computation and of threads.
///
/// A stream's key is `vita::hash(seed, stream_id)`; element n is the n-th SplitMix64 output
/// `vita::mix64(key + n·γ)`, γ = 0x9e3779b97f4a7c15 (Steele, Lea & Flood, OOPSLA 2014).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include <vita/config.hpp>
#include <vita/core/bits.hpp>
#include <vita/core/isa.hpp>
#include <vita/core/random.hpp>

namespace vita::corrupt::detail {

/// The key of stream `id` of a corruption seeded with `seed`.
constexpr std::uint64_t stream_key(std::uint64_t seed, std::uint64_t id) { return vita::hash(seed, id); }

/// Element n of the stream `key`.
constexpr std::uint64_t bits_at(std::uint64_t key, std::uint64_t n) { return vita::mix64(key + n * 0x9e3779b97f4a7c15ull); }

/// Uniform in [0, 1) (53 bits) at element n.
constexpr double uniform_at(std::uint64_t key, std::uint64_t n) { return vita::to_unit(bits_at(key, n)); }

/// Uniform integer in [lo, hi) from 32 random bits (multiply-shift; bias below 2^-32 · (hi - lo)).
constexpr long integer_from(std::uint32_t bits, long lo, long hi)
{
    return lo + static_cast<long>((static_cast<std::uint64_t>(bits) * static_cast<std::uint64_t>(hi - lo)) >> 32);
}

/// The 128-layer ziggurat of the standard normal (G. Marsaglia, W. W. Tsang, "The Ziggurat Method
/// for Generating Random Variables", J. Statistical Software 5(8), 2000): layer boundaries x_i with
/// equal areas v = 9.91256303526217e-3, the base strip ending at r = 3.442619855899.
/// k[i] = the acceptance bound of layer i for a 31-bit magnitude (an integer, held as a double so
/// that the vectorised test of `scaled_normals` compares doubles only), w[i] = x_i / 2^31,
/// f[i] = e^{-x_i²/2}.
struct ziggurat_tables
{
    double k[128], w[128], f[128];

    ziggurat_tables()
    {
        constexpr double m = 2147483648.0, v = 9.91256303526217e-3;
        double d = 3.442619855899, t = d;
        const double q = v / std::exp(-0.5 * d * d);
        k[0] = std::floor(d / q * m);
        k[1] = 0;
        w[0] = q / m;
        w[127] = d / m;
        f[0] = 1.0;
        f[127] = std::exp(-0.5 * d * d);
        for (int i = 126; i >= 1; --i) {
            d = std::sqrt(-2.0 * std::log(v / d + std::exp(-0.5 * d * d)));
            k[i + 1] = std::floor(d / t * m);
            t = d;
            f[i] = std::exp(-0.5 * d * d);
            w[i] = d / m;
        }
    }

    static const ziggurat_tables& get()
    {
        static const ziggurat_tables tables;  // immutable once built (thread-safe initialisation)
        return tables;
    }
};

/// Standard normal deviate n of the stream `key` by the ziggurat (see `ziggurat_tables`): the layer
/// from the low 7 bits and a signed 32-bit value from the high half of element n; outside the
/// layer's rectangle (2.75 % of draws: the top layer's always) the wedge or tail test draws from `vita::hash(key, n, j)`,
/// j = 1, 2, …, and the tail uses Marsaglia's exponential method beyond r.
///
/// Not inlined: `scaled_normals` calls it from every instruction-set copy of its kernel for the
/// rare draws, and one copy compiled with the translation unit's flags keeps the wedge test's
/// arithmetic (no fused multiply-add) the same at every level.
VITA_NOINLINE inline double normal_at(const ziggurat_tables& z, std::uint64_t key, std::uint64_t n)
{
    constexpr double r = 3.442619855899;
    std::uint64_t h = bits_at(key, n);
    for (std::uint64_t j = 1;; ++j) {
        const auto layer = static_cast<int>(h & 127u);
        const auto value = static_cast<std::int64_t>(h >> 32) - 0x80000000ll;  // in [-2^31, 2^31)
        const double x = static_cast<double>(value) * z.w[layer];
        if (std::abs(static_cast<double>(value)) < z.k[layer])
            return x;
        auto uniform = [&] { return (static_cast<double>(vita::hash(key, n, j++) >> 11) + 1.0) * 0x1.0p-53; };  // (0, 1]
        if (layer == 0) {  // the tail beyond r
            double tx = 0.0, ty = 0.0;
            do {
                tx = -std::log(uniform()) / r;
                ty = -std::log(uniform());
            } while (ty + ty < tx * tx);
            return value > 0 ? r + tx : -r - tx;
        }
        if (z.f[layer] + uniform() * (z.f[layer - 1] - z.f[layer]) < std::exp(-0.5 * x * x))
            return x;
        h = vita::hash(key, n, j);
    }
}

/// The most values `scaled_normals` writes per call.
constexpr std::size_t normal_block = 256;

/// Writes `out[i]` = scale · z_{first + i} for i < count <= `normal_block`, z_n = `normal_at(z, key, n)`
/// bit for bit: the ziggurat's rectangle test, which accepts 97.25 % of the draws, runs as one
/// vectorisable loop over the block, and the rest are redrawn by `normal_at`. The product is rounded
/// before any addition, so a caller's sum with it is not fused into a multiply-add at any level.
VITA_INLINE void scaled_normals(const ziggurat_tables& z, std::uint64_t key, std::uint64_t first, std::size_t count,
                                double scale, double* out)
{
    std::uint64_t outside[normal_block];  // 64-bit flags, as wide as the doubles: one vector shape
    for (std::size_t i = 0; i < count; ++i) {
        const std::uint64_t h = bits_at(key, first + i);
        const std::uint64_t layer = h & 127u;
        const auto value = static_cast<double>(static_cast<std::int32_t>(static_cast<std::uint32_t>(h >> 32) ^ 0x80000000u));  // (h >> 32) - 2^31
        out[i] = scale * (value * z.w[layer]);
        outside[i] = !(std::abs(value) < z.k[layer]);
    }
    for (std::size_t word = 0; word * 64 < count; ++word) {
        const std::size_t begin = word * 64, end = std::min(begin + 64, count);
        std::uint64_t mask = 0;
        for (std::size_t i = begin; i < end; ++i)
            mask |= outside[i] << (i - begin);
        for (; mask != 0; mask &= mask - 1) {
            const std::size_t i = begin + static_cast<std::size_t>(vita::detail::lowest_set_bit(mask));
            out[i] = scale * normal_at(z, key, first + i);
        }
    }
}

/// Fills `out[0..n)` with mean + stddev · z_i, z_i = `normal_at(key, i)`.
inline void fill_normal(float* out, std::size_t n, std::uint64_t key, double mean, double stddev)
{
    const ziggurat_tables& z = ziggurat_tables::get();
    isa::run([&]() VITA_INLINE_LAMBDA {
        double noise[normal_block];
        for (std::size_t first = 0; first < n; first += normal_block) {
            const std::size_t count = std::min(normal_block, n - first);
            scaled_normals(z, key, first, count, stddev, noise);
            for (std::size_t i = 0; i < count; ++i)
                out[first + i] = static_cast<float>(mean + noise[i]);
        }
    });
}

}  // namespace vita::corrupt::detail
