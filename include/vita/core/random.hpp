#pragma once
/// @file
/// Counter-based randomness: every random number is a pure function of (seed, counter).
///
/// The numbers are computed with 64-bit integer arithmetic (the SplitMix64 finaliser), so a seed
/// gives the same values on any machine and compiler; no `std::*_distribution` is used, whose
/// output is implementation-defined. Shared by every module that draws: the synthetic world
/// (`vita/synth/`), the corruptions (`vita/corrupt/`) and the data pipeline's augmentation and
/// epoch order (`vita/data/`); `tests/core/test_random.cpp` pins values of each function, so that
/// a change to them (which would change every seeded output) shows.
///
/// @code
/// vita::random_stream rng{seed};
/// const double u = rng.uniform(-1.0, 1.0), n = rng.fork(3).normal();
/// @endcode
///
/// Reference: G. Steele, D. Lea, C. Flood, "Fast splittable pseudorandom number generators",
/// OOPSLA 2014 (SplitMix64).

#include <cstdint>

namespace vita {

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

}  // namespace vita
