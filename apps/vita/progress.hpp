#pragma once
// A thread-safe progress bar for long batch work on stderr: count, percentage, rate and ETA,
// redrawn at most ten times a second (and a plain line per 10% when stderr is not a terminal).
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>

namespace vita::app {

/// A duration in seconds as "h:mm:ss".
inline std::string format_duration(double s)
{
    char buf[32];
    const long t = static_cast<long>(s + 0.5);
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
    return buf;
}

class progress_bar
{
public:
    progress_bar(std::string label, std::size_t total)
        : label_(std::move(label)), total_(total), start_(clock::now()), tty_(isatty(fileno(stderr)) != 0)
    {
    }

    /// Marks `n` more items done (safe to call from any thread).
    void advance(std::size_t n = 1)
    {
        const std::size_t done = done_.fetch_add(n) + n;
        std::lock_guard<std::mutex> lock(mutex_);
        const auto now = clock::now();
        const bool last = done >= total_;
        if (tty_) {
            if (!last && now - last_draw_ < std::chrono::milliseconds(100))
                return;
        } else {
            const std::size_t decile = total_ ? done * 10 / total_ : 10;
            if (!last && decile == last_decile_)
                return;
            last_decile_ = decile;
        }
        last_draw_ = now;
        draw(done, now, last);
    }

    std::size_t done() const { return done_.load(); }
    double elapsed_seconds() const { return std::chrono::duration<double>(clock::now() - start_).count(); }

private:
    using clock = std::chrono::steady_clock;

    void draw(std::size_t done, clock::time_point now, bool last)
    {
        const double secs = std::chrono::duration<double>(now - start_).count();
        const double rate = secs > 0 ? done / secs : 0.0;
        const double eta = rate > 0 && total_ > done ? (total_ - done) / rate : 0.0;
        const double frac = total_ ? double(done) / total_ : 1.0;
        constexpr int width = 30;
        const int fill = static_cast<int>(frac * width);
        std::string bar(fill, '#');
        bar.resize(width, '.');
        std::fprintf(stderr, "%s%s [%s] %zu/%zu %5.1f%% %.1f/s ETA %s%s", tty_ ? "\r" : "", label_.c_str(),
                     bar.c_str(), done, total_, 100.0 * frac, rate, format_duration(eta).c_str(),
                     (last || !tty_) ? "\n" : "");
        std::fflush(stderr);
    }

    std::string label_;
    std::size_t total_;
    clock::time_point start_;
    clock::time_point last_draw_{};
    bool tty_;
    std::size_t last_decile_ = 0;
    std::atomic<std::size_t> done_{0};
    std::mutex mutex_;
};

}  // namespace vita::app
