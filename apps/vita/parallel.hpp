#pragma once
// parallel_for over an index range with a fixed number of worker threads pulling indices from a
// shared counter (dynamic scheduling: images of uneven cost balance themselves). An exception in
// `body` is the caller's to handle: wrap per-item work in try/catch to report and skip failures.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace vita::app {

/// Number of worker threads for `requested` (0 = all hardware threads).
inline unsigned worker_count(unsigned requested)
{
    return requested ? requested : std::max(1u, std::thread::hardware_concurrency());
}

/// Calls body(i) for every i in [0, n) on `threads` workers (0 = all hardware threads).
template <class Body>
void parallel_for(std::size_t n, unsigned threads, Body&& body)
{
    const unsigned workers = std::min<std::size_t>(worker_count(threads), std::max<std::size_t>(n, 1));
    std::atomic<std::size_t> next{0};
    auto work = [&] {
        for (std::size_t i = next++; i < n; i = next++)
            body(i);
    };
    std::vector<std::thread> pool;
    for (unsigned t = 1; t < workers; ++t)
        pool.emplace_back(work);
    work();
    for (auto& t : pool)
        t.join();
}

/// `parallel_for` that lets every item run and then rethrows the first exception a body threw
/// (for work where one failure fails the whole command). `after(i)` runs for every item, failed or not.
template <class Body, class After>
void parallel_for_rethrow_first(std::size_t n, unsigned threads, Body&& body, After&& after)
{
    std::exception_ptr failure;
    std::mutex failure_mutex;
    parallel_for(n, threads, [&](std::size_t i) {
        try {
            body(i);
        } catch (...) {
            std::lock_guard<std::mutex> lock(failure_mutex);
            if (!failure)
                failure = std::current_exception();
        }
        after(i);
    });
    if (failure)
        std::rethrow_exception(failure);
}

}  // namespace vita::app
