// Data-parallel sharding: hand-computed shards, disjointness and union, padding and dropping, the
// equivalence of W local batches with one global batch, the epoch order, and the errors.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstddef>
#include <numeric>
#include <vector>

#include <vita/data/order.hpp>
#include <vita/train/shard.hpp>


using vita::train::local_batch;
using vita::train::shard;
using vita::train::shard_remainder;

namespace {

std::vector<std::size_t> iota(std::size_t n, std::size_t first = 0)
{
    std::vector<std::size_t> v(n);
    std::iota(v.begin(), v.end(), first);
    return v;
}

}  // namespace

TEST_CASE("shard takes the positions r, r + W, r + 2W of the order", "[train][shard]")
{
    const std::vector<std::size_t> order{7, 3, 9, 0, 5, 1, 8, 2};  // N = 8, W = 3
    // padded to 9 with the head (7): rank 0 → positions 0, 3, 6; rank 1 → 1, 4, 7; rank 2 → 2, 5, 8 ≡ 0
    REQUIRE(shard(order, 0, 3) == std::vector<std::size_t>{7, 0, 8});
    REQUIRE(shard(order, 1, 3) == std::vector<std::size_t>{3, 5, 2});
    REQUIRE(shard(order, 2, 3) == std::vector<std::size_t>{9, 1, 7});
    // dropped to 6: positions 0..5
    REQUIRE(shard(order, 0, 3, shard_remainder::drop) == std::vector<std::size_t>{7, 0});
    REQUIRE(shard(order, 1, 3, shard_remainder::drop) == std::vector<std::size_t>{3, 5});
    REQUIRE(shard(order, 2, 3, shard_remainder::drop) == std::vector<std::size_t>{9, 1});
    // one rank reads the whole order
    REQUIRE(shard(order, 0, 1) == order);
    REQUIRE(shard(order, 0, 1, shard_remainder::drop) == order);
}

TEST_CASE("shards are disjoint and their union is the epoch", "[train][shard]")
{
    for (std::size_t n : {1u, 5u, 12u, 13u, 31u})
        for (std::size_t w : {1u, 2u, 3u, 4u, 8u}) {
            CAPTURE(n, w);
            const auto order = vita::data::epoch_order(n, 42, 3, true);
            // pad: every rank gets ceil(N/W); the union covers every sample; only the padded
            // positions (the first ceil(N/W)·W − N of the order) appear twice.
            std::vector<std::size_t> seen(n, 0);
            const std::size_t per_rank = (n + w - 1) / w;
            for (std::size_t r = 0; r < w; ++r) {
                const auto s = shard(order, r, w);
                REQUIRE(s.size() == per_rank);
                for (auto i : s)
                    ++seen[i];
            }
            const std::size_t padded = per_rank * w - n;
            for (std::size_t p = 0; p < n; ++p)
                REQUIRE(seen[order[p]] == 1 + (p < padded ? (padded + n - 1 - p) / n : 0));
            if (n >= w) {
                // drop: disjoint, and together exactly the first floor(N/W)·W positions.
                std::vector<std::size_t> all;
                for (std::size_t r = 0; r < w; ++r) {
                    const auto s = shard(order, r, w, shard_remainder::drop);
                    REQUIRE(s.size() == n / w);
                    all.insert(all.end(), s.begin(), s.end());
                }
                std::sort(all.begin(), all.end());
                std::vector<std::size_t> head(order.begin(), order.begin() + static_cast<long>(n / w * w));
                std::sort(head.begin(), head.end());
                REQUIRE(all == head);
            }
        }
}

TEST_CASE("the b-th local batches of W ranks are the b-th global batch of one process", "[train][shard]")
{
    const std::size_t n = 24, w = 3, local = 2, global = w * local;
    const auto order = vita::data::epoch_order(n, 7, 0, true);
    for (std::size_t b = 0; b < n / global; ++b) {
        std::vector<std::size_t> union_of_ranks;
        for (std::size_t r = 0; r < w; ++r) {
            const auto s = shard(order, r, w);
            union_of_ranks.insert(union_of_ranks.end(), s.begin() + static_cast<long>(b * local),
                                  s.begin() + static_cast<long>((b + 1) * local));
        }
        std::vector<std::size_t> one_process(order.begin() + static_cast<long>(b * global),
                                             order.begin() + static_cast<long>((b + 1) * global));
        std::sort(union_of_ranks.begin(), union_of_ranks.end());
        std::sort(one_process.begin(), one_process.end());
        REQUIRE(union_of_ranks == one_process);
    }
}

TEST_CASE("local_batch is the slice of the shard, and a step reads the same samples for any W", "[train][shard]")
{
    for (std::size_t n : {12u, 13u}) {
        const auto order = vita::data::epoch_order(n, 11, 1, true);
        const std::size_t global = 4;
        for (std::size_t w : {1u, 2u, 4u})
            for (std::size_t r = 0; r < w; ++r) {
                const auto s = shard(order, r, w);
                const std::size_t local = global / w;
                for (std::size_t step = 0; step * local + local <= s.size(); ++step) {
                    CAPTURE(n, w, r, step);
                    REQUIRE(local_batch(order, step, global, r, w) ==
                            std::vector<std::size_t>(s.begin() + static_cast<long>(step * local),
                                                     s.begin() + static_cast<long>((step + 1) * local)));
                }
            }
        // Resuming at step 2 with W = 4 instead of W = 1 or 2: the same samples.
        for (std::size_t step = 0; step < 3; ++step) {
            std::vector<std::size_t> by_w[3];
            const std::size_t ws[3] = {1, 2, 4};
            for (int k = 0; k < 3; ++k) {
                for (std::size_t r = 0; r < ws[k]; ++r) {
                    const auto b = local_batch(order, step, global, r, ws[k]);
                    by_w[k].insert(by_w[k].end(), b.begin(), b.end());
                }
                std::sort(by_w[k].begin(), by_w[k].end());
            }
            REQUIRE(by_w[0] == by_w[1]);
            REQUIRE(by_w[0] == by_w[2]);
        }
    }
    using Catch::Matchers::Contains;
    REQUIRE_THROWS_WITH(local_batch(iota(8), 0, 6, 0, 4), Contains("'global_batch' is 6; expected a positive multiple of world_size = 4"));
    REQUIRE_THROWS_WITH(local_batch(iota(8), 0, 0, 0, 1), Contains("'global_batch' is 0"));
    REQUIRE_THROWS_WITH(local_batch(iota(8), 0, 4, 4, 4), Contains("'rank' is 4"));
    REQUIRE_THROWS_WITH(local_batch({}, 0, 4, 0, 4), Contains("'epoch_order' is empty"));
}

TEST_CASE("shard and local_batch reject what they cannot split", "[train][shard]")
{
    using Catch::Matchers::Contains;
    const auto order = iota(4);
    REQUIRE_THROWS_WITH(shard({}, 0, 1), Contains("'epoch_order' is empty"));
    REQUIRE_THROWS_WITH(shard(order, 0, 0), Contains("'world_size' is 0"));
    REQUIRE_THROWS_WITH(shard(order, 2, 2), Contains("'rank' is 2; expected a rank in [0, world_size = 2)"));
    REQUIRE_THROWS_WITH(shard(order, 0, 5, shard_remainder::drop), Contains("has 4 samples"));
    REQUIRE(shard(order, 4, 5) == std::vector<std::size_t>{0});  // pad wraps: N < W still works
}
