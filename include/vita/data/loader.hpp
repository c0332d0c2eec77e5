#pragma once
/// @file
/// Batches of a dataset, decoded and transformed ahead of the consumer by worker threads.
///
/// An epoch's order is `epoch_order(n, seed, epoch, shuffle)` (or an order given by the caller,
/// e.g. one shard of a distributed run); batch b holds the samples at positions
/// [b·batch_size, (b+1)·batch_size) of it, each transformed with
/// `sample_seed(seed, epoch, index)`. Workers build whole batches, at most `prefetch` batches
/// ahead of the consumer (a bounded queue), and `next()` hands them out in batch order, so the
/// batches are the same bytes for any number of workers and any thread timing. A worker's
/// exception is rethrown by the `next()` that reaches its batch.
///
/// @code
/// vita::data::loader l(*train, {/*batch_size=*/8, /*workers=*/4}, [&](const vita::data::sample& s, std::uint64_t seed) {
///     return vita::data::augment(s, aug, seed);
/// });
/// l.start_epoch(epoch);
/// while (auto batch = l.next()) { ... }
/// @endcode

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include <vita/core/error.hpp>
#include <vita/data/dataset.hpp>
#include <vita/data/order.hpp>

namespace vita::data {

/// How a `loader` batches.
struct loader_options
{
    std::size_t batch_size = 4;  ///< > 0
    unsigned workers = 2;        ///< worker threads; 0: batches are built by `next()` on the calling thread
    std::size_t prefetch = 4;    ///< batches built ahead of the consumer; > 0
    bool shuffle = true;         ///< shuffle every epoch (`epoch_order`)
    bool drop_last = true;       ///< drop a last, incomplete batch
    std::uint64_t seed = 0;      ///< seeds the order and every sample's transform
};

/// Batches of a dataset (see the file comment). The dataset must outlive the loader.
class loader
{
public:
    /// `sample → sample` given the sample's seed, e.g. `augment` or `resize_to`.
    using transform = std::function<sample(const sample&, std::uint64_t seed)>;

    loader(const dataset& d, loader_options o, transform t) : d_(d), o_(o), t_(std::move(t))
    {
        if (o_.batch_size == 0)
            throw argument_error("loader option 'batch_size' is 0 but must be > 0");
        if (o_.prefetch == 0)
            throw argument_error("loader option 'prefetch' is 0 but must be > 0");
        if (!t_)
            throw argument_error("loader needs a transform (e.g. vita::data::resize_to)");
        order_ = epoch_order(d_.size(), o_.seed, 0, false);
    }

    loader(const loader&) = delete;
    loader& operator=(const loader&) = delete;
    ~loader() { stop(); }

    /// Starts epoch `epoch` in the order `epoch_order(size, seed, epoch, shuffle)`, skipping its
    /// first `skip_batches` batches (resuming mid-epoch).
    void start_epoch(std::uint64_t epoch, std::size_t skip_batches = 0)
    {
        start_epoch(epoch_order(d_.size(), o_.seed, epoch, o_.shuffle), epoch, skip_batches);
    }

    /// Starts epoch `epoch` in the given order of dataset indices (each < size), e.g. a shard.
    void start_epoch(std::vector<std::size_t> order, std::uint64_t epoch, std::size_t skip_batches = 0)
    {
        stop();
        for (std::size_t i : order)
            if (i >= d_.size())
                throw argument_error("loader order holds index " + std::to_string(i) + " but dataset '" + d_.name() +
                                     "' has " + std::to_string(d_.size()) + " samples");
        order_ = std::move(order);
        epoch_ = epoch;
        const std::size_t batches = batches_per_epoch();
        next_to_take_ = next_to_build_ = std::min(skip_batches, batches);
        end_ = batches;
        ready_.clear();
        stopping_ = false;
        started_ = true;
        for (unsigned w = 0; w < o_.workers; ++w)
            workers_.emplace_back([this] { work(); });
    }

    /// The next batch of the epoch, or none at its end. Rethrows a worker's exception.
    std::optional<std::vector<sample>> next()
    {
        if (!started_)
            throw argument_error("loader::next() called before start_epoch()");
        if (o_.workers == 0) {
            if (next_to_take_ >= end_)
                return std::nullopt;
            return build(next_to_take_++);
        }
        std::unique_lock<std::mutex> lock(mutex_);
        if (next_to_take_ >= end_)
            return std::nullopt;
        const std::size_t b = next_to_take_;
        ready_cv_.wait(lock, [&] { return ready_.count(b) != 0; });
        auto node = ready_.extract(b);
        ++next_to_take_;
        space_cv_.notify_all();
        if (node.mapped().error)
            std::rethrow_exception(node.mapped().error);
        return std::move(node.mapped().samples);
    }

    /// Batches in an epoch of the current order (the dataset's size before any `start_epoch`).
    std::size_t batches_per_epoch() const
    {
        const std::size_t n = order_.size(), b = o_.batch_size;
        return o_.drop_last ? n / b : (n + b - 1) / b;
    }

private:
    struct result
    {
        std::vector<sample> samples;
        std::exception_ptr error;
    };

    std::vector<sample> build(std::size_t b) const
    {
        std::vector<sample> out;
        const std::size_t first = b * o_.batch_size, last = std::min(first + o_.batch_size, order_.size());
        for (std::size_t k = first; k < last; ++k) {
            const std::size_t i = order_[k];
            out.push_back(t_(d_.load(i), sample_seed(o_.seed, epoch_, i)));
        }
        return out;
    }

    void work()
    {
        for (;;) {
            std::size_t b = 0;
            {
                std::unique_lock<std::mutex> lock(mutex_);
                space_cv_.wait(lock, [&] { return stopping_ || next_to_build_ >= end_ || next_to_build_ < next_to_take_ + o_.prefetch; });
                if (stopping_ || next_to_build_ >= end_)
                    return;
                b = next_to_build_++;
            }
            result r;
            try {
                r.samples = build(b);
            } catch (...) {
                r.error = std::current_exception();
            }
            std::lock_guard<std::mutex> lock(mutex_);
            ready_.emplace(b, std::move(r));
            ready_cv_.notify_all();
        }
    }

    void stop()
    {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            stopping_ = true;
        }
        space_cv_.notify_all();
        for (auto& t : workers_)
            t.join();
        workers_.clear();
    }

    const dataset& d_;
    loader_options o_;
    transform t_;
    std::vector<std::size_t> order_;
    std::uint64_t epoch_ = 0;
    bool started_ = false;

    std::mutex mutex_;
    std::condition_variable ready_cv_, space_cv_;
    std::map<std::size_t, result> ready_;
    std::size_t next_to_take_ = 0, next_to_build_ = 0, end_ = 0;
    bool stopping_ = false;
    std::vector<std::thread> workers_;
};

}  // namespace vita::data
