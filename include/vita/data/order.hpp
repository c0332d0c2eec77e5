#pragma once
/// @file
/// Deterministic epoch orders and per-sample augmentation seeds. Both are pure functions of
/// (seed, epoch[, index]) through the SplitMix64 hashing of `vita::synth` (noise.hpp), so a run
/// gives the same bytes on any machine, compiler and thread count, and a resumed run the same
/// order as the interrupted one.
///
/// @code
/// auto order = vita::data::epoch_order(d.size(), seed, epoch, /*shuffle=*/true);
/// auto s = vita::data::augment(d.load(order[k]), {}, vita::data::sample_seed(seed, epoch, order[k]));
/// @endcode

#include <cstddef>
#include <cstdint>
#include <numeric>
#include <utility>
#include <vector>

#include <vita/core/random.hpp>

namespace vita::data {

/// The order of the n samples in epoch `epoch`: 0, 1, …, n−1 without `shuffle`; with it the
/// Fisher–Yates shuffle driven by `vita::random_stream(hash(seed, epoch, 0xe90c))`, a different
/// permutation in every epoch.
inline std::vector<std::size_t> epoch_order(std::size_t n, std::uint64_t seed, std::uint64_t epoch, bool shuffle)
{
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t{0});
    if (!shuffle || n < 2)
        return order;
    vita::random_stream rng(vita::hash(seed, epoch, 0xe90cull));
    for (std::size_t i = n - 1; i > 0; --i) {
        // uniform in [0, i]: multiply-shift of 64 random bits (bias < 2^-32 for i < 2^32)
        const auto j = static_cast<std::size_t>(rng.integer(0, static_cast<long>(i)));
        std::swap(order[i], order[j]);
    }
    return order;
}

/// The augmentation seed of dataset sample `index` in epoch `epoch`: `hash(seed, epoch, index, 0xa096)`.
/// Keyed by the dataset index, not the position in the order, so a sample's augmentation does not
/// depend on how the epoch is ordered or sharded.
inline std::uint64_t sample_seed(std::uint64_t seed, std::uint64_t epoch, std::size_t index)
{
    return vita::hash(seed, epoch, static_cast<std::uint64_t>(index), 0xa096ull);
}

}  // namespace vita::data
