#pragma once
/// @file
/// Counter-based random numbers for the corruptions: element n of a stream is a pure function of
/// (key, n), so every pixel's draw is independent of the order of computation and of threads.
///
/// A stream's key is `synth::hash(seed, stream_id)`; element n is the n-th SplitMix64 output
/// `synth::mix64(key + n·γ)`, γ = 0x9e3779b97f4a7c15 (Steele, Lea & Flood, OOPSLA 2014).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>

#include <vita/synth/noise.hpp>

namespace vita::corrupt::detail {

/// The key of stream `id` of a corruption seeded with `seed`.
constexpr std::uint64_t stream_key(std::uint64_t seed, std::uint64_t id) { return synth::hash(seed, id); }

/// Element n of the stream `key`.
constexpr std::uint64_t bits_at(std::uint64_t key, std::uint64_t n) { return synth::mix64(key + n * 0x9e3779b97f4a7c15ull); }

/// Uniform in [0, 1) (53 bits) at element n.
constexpr double uniform_at(std::uint64_t key, std::uint64_t n) { return synth::to_unit(bits_at(key, n)); }

/// Uniform integer in [lo, hi) from 32 random bits (multiply-shift; bias below 2^-32 · (hi - lo)).
constexpr long integer_from(std::uint32_t bits, long lo, long hi)
{
    return lo + static_cast<long>((static_cast<std::uint64_t>(bits) * static_cast<std::uint64_t>(hi - lo)) >> 32);
}

/// Normal deviates 2k and 2k + 1 of the stream `key`, by Marsaglia's polar method:
/// \f$ (z_{2k}, z_{2k+1}) = (u, v)\sqrt{-2\ln q / q},\ q = u^2 + v^2 \f$ for the first candidate
/// (u, v) in [−1, 1)² with 0 < q < 1; candidate j is built from the 32-bit halves of element
/// 4k + j (j < 4), then of `synth::hash(key, k, j)` (G. Marsaglia, T. Bray, SIAM Review 1964).
inline std::pair<float, float> normal_pair(std::uint64_t key, std::uint64_t k)
{
    float u = 0.0f, v = 0.0f, q = 0.0f;
    for (std::uint64_t j = 0;; ++j) {
        const std::uint64_t h = j < 4 ? bits_at(key, 4 * k + j) : synth::hash(key, k, j);
        u = static_cast<float>(static_cast<std::int64_t>(h >> 32) - 0x80000000ll) * 0x1.0p-31f;
        v = static_cast<float>(static_cast<std::int64_t>(h & 0xffffffffull) - 0x80000000ll) * 0x1.0p-31f;
        q = u * u + v * v;
        if (q > 0.0f && q < 1.0f)
            break;
    }
    const float f = std::sqrt(-2.0f * std::log(q) / q);
    return {u * f, v * f};
}

/// Fills `out[0..n)` with mean + stddev · z, z element i of the normal deviates of `key` (`normal_pair`).
inline void fill_normal(float* out, std::size_t n, std::uint64_t key, double mean, double stddev)
{
    const auto m = static_cast<float>(mean), s = static_cast<float>(stddev);
    for (std::size_t k = 0; 2 * k < n; ++k) {
        const auto [z0, z1] = normal_pair(key, k);
        out[2 * k] = m + s * z0;
        if (2 * k + 1 < n)
            out[2 * k + 1] = m + s * z1;
    }
}

}  // namespace vita::corrupt::detail
