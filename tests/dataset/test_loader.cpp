// Epoch orders and the prefetching loader: deterministic batches for any number of workers,
// resumable mid-epoch, and a worker's exception delivered to the consumer.
#ifdef VITA_WITH_OPENCV
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <thread>

#include <vita/data/augment.hpp>
#include <vita/data/loader.hpp>
#include <vita/data/order.hpp>

#include "fixtures.hpp"

using namespace vita::data;

namespace {

/// n in-memory samples (image colour from the index); sample `fail_at` throws; every third
/// sample loads slowly, so that workers finish their batches out of order.
class memory_dataset : public dataset
{
public:
    explicit memory_dataset(std::size_t n, std::size_t fail_at = static_cast<std::size_t>(-1)) : fail_at_(fail_at)
    {
        for (std::size_t i = 0; i < n; ++i)
            files_.push_back({"m/" + std::to_string(i), "", "", ""});
    }
    std::string name() const override { return "memory"; }
    std::size_t size() const override { return files_.size(); }
    const sample_files& files(std::size_t i) const override { return files_.at(i); }
    std::optional<vita::geometry::depth_kind> depth_kind() const override { return std::nullopt; }
    sample load(std::size_t i) const override
    {
        if (i == fail_at_)
            throw vita::corrupt_file_error("cannot read image 'm/" + std::to_string(i) + ".png'");
        if (i % 3 == 0)  // slow samples: batches holding them finish after later ones
            std::this_thread::sleep_for(std::chrono::milliseconds(4));
        sample s;
        s.id = files_[i].id;
        s.image = vita::test::colourful(12, 10, static_cast<int>(i));
        s.label = vita::test::gray(12, 10, [&](int r, int c) { return (r + c + static_cast<int>(i)) % 2; });
        return s;
    }

private:
    std::vector<sample_files> files_;
    std::size_t fail_at_;
};

loader::transform augmenting()
{
    augment_options o;
    o.size = 8;
    return [o](const sample& s, std::uint64_t seed) { return augment(s, o, seed); };
}

std::vector<std::vector<sample>> epoch(loader& l, std::uint64_t e, std::size_t skip = 0)
{
    l.start_epoch(e, skip);
    std::vector<std::vector<sample>> out;
    while (auto b = l.next())
        out.push_back(std::move(*b));
    return out;
}

bool same_batches(const std::vector<std::vector<sample>>& a, const std::vector<std::vector<sample>>& b)
{
    if (a.size() != b.size())
        return false;
    for (std::size_t k = 0; k < a.size(); ++k) {
        if (a[k].size() != b[k].size())
            return false;
        for (std::size_t j = 0; j < a[k].size(); ++j)
            if (a[k][j].id != b[k][j].id || !vita::test::same_bytes(a[k][j].image, b[k][j].image) ||
                !vita::test::same_bytes(a[k][j].label, b[k][j].label))
                return false;
    }
    return true;
}

}  // namespace

TEST_CASE("epoch_order is a deterministic permutation that changes between epochs", "[dataset][order]")
{
    const auto a = epoch_order(100, 7, 0, true), b = epoch_order(100, 7, 0, true), c = epoch_order(100, 7, 1, true);
    CHECK(a == b);
    CHECK(a != c);
    CHECK(a != epoch_order(100, 8, 0, true));
    auto sorted = a;
    std::sort(sorted.begin(), sorted.end());
    CHECK(sorted == epoch_order(100, 7, 0, false));  // a permutation of 0..99
    CHECK(sorted.front() == 0);
    CHECK(sorted.back() == 99);
    CHECK(a != sorted);
    CHECK(epoch_order(1, 7, 0, true) == std::vector<std::size_t>{0});
    CHECK(epoch_order(0, 7, 0, true).empty());
    CHECK(sample_seed(1, 2, 3) == sample_seed(1, 2, 3));
    CHECK(sample_seed(1, 2, 3) != sample_seed(1, 3, 3));
    CHECK(sample_seed(1, 2, 3) != sample_seed(1, 2, 4));
}

TEST_CASE("epoch_order and sample_seed give the pinned values (a change here changes every run's batches)", "[dataset][order]")
{
    CHECK(epoch_order(10, 7, 0, true) == std::vector<std::size_t>{0, 7, 3, 9, 4, 1, 5, 8, 6, 2});
    CHECK(sample_seed(1, 2, 3) == 0x9f3515333c63077dull);
}

TEST_CASE("The loader gives the same batches with 0, 1 and 3 workers", "[dataset][loader]")
{
    memory_dataset d(23);
    loader_options o;
    o.batch_size = 4;
    o.seed = 11;
    std::vector<std::vector<std::vector<sample>>> runs;
    for (unsigned workers : {0u, 1u, 3u}) {
        o.workers = workers;
        loader l(d, o, augmenting());
        CHECK(l.batches_per_epoch() == 5);  // drop_last: 23 / 4
        runs.push_back(epoch(l, 2));
        CHECK(same_batches(epoch(l, 2), runs.back()));  // the same epoch again
        CHECK_FALSE(same_batches(epoch(l, 3), runs.back()));
    }
    REQUIRE(runs[0].size() == 5);
    CHECK(same_batches(runs[0], runs[1]));
    CHECK(same_batches(runs[0], runs[2]));
    // the batches follow epoch_order
    const auto order = epoch_order(23, 11, 2, true);
    for (std::size_t k = 0; k < 20; ++k)
        CHECK(runs[0][k / 4][k % 4].id == "m/" + std::to_string(order[k]));

    o.drop_last = false;
    loader all(d, o, augmenting());
    const auto full = epoch(all, 0);
    REQUIRE(full.size() == 6);
    CHECK(full.back().size() == 3);
}

TEST_CASE("skip_batches resumes an epoch where it stopped, and a given order is followed", "[dataset][loader]")
{
    memory_dataset d(20);
    loader_options o;
    o.batch_size = 3;
    o.workers = 2;
    o.prefetch = 2;
    loader l(d, o, augmenting());
    const auto full = epoch(l, 4);
    const auto resumed = epoch(l, 4, 2);
    REQUIRE(resumed.size() == full.size() - 2);
    CHECK(same_batches(resumed, {full.begin() + 2, full.end()}));
    CHECK(epoch(l, 4, 100).empty());

    l.start_epoch({5, 1, 9, 2, 0, 7, 3}, 4);
    CHECK(l.batches_per_epoch() == 2);
    const auto b = l.next();
    REQUIRE(b);
    CHECK((*b)[0].id == "m/5");
    CHECK((*b)[2].id == "m/9");
    CHECK(l.next());
    CHECK_FALSE(l.next());
    CHECK_THROWS_AS(l.start_epoch({3, 20}, 0), vita::argument_error);
}

TEST_CASE("A worker's exception reaches next() at its batch", "[dataset][loader]")
{
    memory_dataset d(12, /*fail_at=*/7);
    loader_options o;
    o.batch_size = 2;
    o.shuffle = false;
    for (unsigned workers : {0u, 3u}) {
        o.workers = workers;
        loader l(d, o, augmenting());
        l.start_epoch(0);
        for (int k = 0; k < 3; ++k)
            CHECK(l.next());  // samples 0–5
        CHECK_THROWS_MATCHES(l.next(), vita::corrupt_file_error,  // batch 3 holds sample 7; its type is kept
                             Catch::Matchers::Message("vita: cannot read image 'm/7.png'"));
        l.start_epoch(1, 4);  // a new epoch after the failure works
        CHECK(l.next());
    }
    CHECK_THROWS_AS(loader(d, {0}, augmenting()), vita::argument_error);
}
#endif
