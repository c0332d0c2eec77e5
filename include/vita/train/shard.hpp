#pragma once
/// @file
/// Data-parallel sharding of an epoch: every rank draws the same shuffled order of the data set
/// (from the seed and the epoch), then takes a disjoint, equally long part of it — the semantics
/// of torch's `DistributedSampler`. No LibTorch here: the order is a vector of sample indices.
///
/// @code
/// const auto order = vita::data::epoch_order(dataset_size, seed, epoch, true);          // same on every rank
/// const auto mine = vita::train::shard(order, rank, world_size);                    // positions rank, rank+W, …
/// const auto batch = vita::train::local_batch(order, step, global_batch, rank, world_size);  // = a slice of `mine`
/// @endcode

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <vita/core/check.hpp>

namespace vita::train {

/// What to do with the last N mod W samples when the N samples of an epoch do not split evenly
/// over W ranks.
///  - `pad`: repeat samples from the start of the order until the length is a multiple of W
///    (⌈N/W⌉ per rank; torch's `DistributedSampler(drop_last=False)`, the default). A few
///    samples are then seen twice in that epoch.
///  - `drop`: truncate the order to a multiple of W (⌊N/W⌋ per rank;
///    `DistributedSampler(drop_last=True)`). A few samples are then not seen in that epoch; the
///    next epoch's shuffle drops others.
enum class shard_remainder
{
    pad,
    drop
};

/// The samples that one rank reads in an epoch.
///
/// The order is first padded or truncated to a length L that is a multiple of `world_size` (see
/// `shard_remainder`); rank r then takes the positions r, r + W, r + 2W, … of it, so that
/// \f[ \text{shard}_r[i] = \text{order}[r + iW],\quad 0 \le i < L/W. \f]
/// Strided rather than contiguous blocks, as `DistributedSampler`: the b-th local batch of every
/// rank together are exactly positions [bB, (b+1)B) of the order for the global batch B = W·b_local,
/// so a step sees the same samples whatever W is, and one process with batch B reproduces W
/// processes with batch B/W (the data-parallel equivalence the tests check).
///
/// Shards of different ranks are disjoint as positions; with `drop` their union is the truncated
/// order, with `pad` the whole order plus the repeated head. Padding repeats the order cyclically,
/// so it works even when N < W (each rank then still gets one sample).
///
/// @param epoch_order the epoch's order of sample indices, the same on every rank (`vita::data::epoch_order`);
///        must not be empty.
/// @param rank in [0, world_size).
/// @param world_size W >= 1; with `drop`, W <= N.
/// @throws vita::argument_error naming the argument otherwise.
inline std::vector<std::size_t> shard(const std::vector<std::size_t>& epoch_order, std::size_t rank,
                                      std::size_t world_size, shard_remainder r = shard_remainder::pad)
{
    check_arg(!epoch_order.empty(), "epoch_order", "is empty; expected the sample indices of an epoch");
    check_arg(world_size >= 1, "world_size", "is 0; expected at least 1 rank");
    check_arg(rank < world_size, "rank",
              "is " + std::to_string(rank) + "; expected a rank in [0, world_size = " + std::to_string(world_size) + ")");
    const std::size_t n = epoch_order.size();
    if (r == shard_remainder::drop)
        check_arg(n >= world_size, "epoch_order",
                  "has " + std::to_string(n) + " samples; dropping the remainder needs at least world_size = " +
                      std::to_string(world_size) + " (use shard_remainder::pad)");
    const std::size_t per_rank = r == shard_remainder::pad ? (n + world_size - 1) / world_size : n / world_size;
    std::vector<std::size_t> mine(per_rank);
    for (std::size_t i = 0; i < per_rank; ++i)
        mine[i] = epoch_order[(rank + i * world_size) % n];  // % n: the padded tail wraps to the head
    return mine;
}

/// The samples that `rank` reads at step `step` of an epoch with global batch B:
/// \f[ \text{order}[(sB + r + jW) \bmod N],\quad 0 \le j < B/W, \f]
/// which is `shard(order, rank, W, pad)[s·B/W + j]` without building the shard. A step is thus
/// fixed by the global batch and the epoch's positions alone, whatever W: a run resumed from
/// its global step with another world size reads the same samples from there on (a checkpoint
/// needs the global step, the global batch and the seed, not the old W). Positions past N wrap
/// to the head, as `shard_remainder::pad`.
/// @param global_batch B, a multiple of world_size (the local batch is B/W).
/// @throws vita::argument_error for an empty order, B not a positive multiple of W, or rank >= W.
inline std::vector<std::size_t> local_batch(const std::vector<std::size_t>& epoch_order, std::size_t step,
                                            std::size_t global_batch, std::size_t rank, std::size_t world_size)
{
    check_arg(!epoch_order.empty(), "epoch_order", "is empty; expected the sample indices of an epoch");
    check_arg(world_size >= 1, "world_size", "is 0; expected at least 1 rank");
    check_arg(rank < world_size, "rank",
              "is " + std::to_string(rank) + "; expected a rank in [0, world_size = " + std::to_string(world_size) + ")");
    check_arg(global_batch > 0 && global_batch % world_size == 0, "global_batch",
              "is " + std::to_string(global_batch) + "; expected a positive multiple of world_size = " +
                  std::to_string(world_size));
    const std::size_t n = epoch_order.size(), local = global_batch / world_size;
    std::vector<std::size_t> mine(local);
    for (std::size_t j = 0; j < local; ++j)
        mine[j] = epoch_order[(step * global_batch + rank + j * world_size) % n];
    return mine;
}

}  // namespace vita::train
