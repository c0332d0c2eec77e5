#pragma once
/// @file
/// Timing and memory of the GPU check: CUDA events and the caching allocator's peak where the
/// CUDA headers are there (a LibTorch with CUDA), the steady clock on the CPU; and a profile of
/// the top operators or kernels through torch's Kineto profiler.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <torch/torch.h>

// VITA_GPU_CHECK_NO_PROFILER builds without the profile (scripts/gpu-check.sh's last fallback).
#if !defined(VITA_GPU_CHECK_NO_PROFILER)
#include <torch/csrc/autograd/profiler_kineto.h>
#endif

#include <c10/core/Event.h>
#include <c10/core/impl/VirtualGuardImpl.h>

// The caching allocator's statistics need the CUDA runtime's headers (a LibTorch with CUDA and
// the toolkit); VITA_GPU_CHECK_NO_CUDA_HEADERS builds without them (scripts/gpu-check.sh retries so).
#if !defined(VITA_GPU_CHECK_NO_CUDA_HEADERS) && __has_include(<cuda_runtime_api.h>) && \
    __has_include(<c10/cuda/CUDACachingAllocator.h>)
#define VITA_GPU_CHECK_CUDA_HEADERS 1
#include <c10/cuda/CUDACachingAllocator.h>
#else
#define VITA_GPU_CHECK_CUDA_HEADERS 0
#endif

#include "report.hpp"

namespace vita::gpu_check {

/// The median of `v` (not empty).
inline double median(std::vector<double> v)
{
    std::sort(v.begin(), v.end());
    const auto n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

namespace detail {

// c10::Event, the device-generic event, has elapsedTime() from LibTorch 2.4 on; before, no timing.
template <class Event, class = void>
struct has_elapsed_time : std::false_type
{
};
template <class Event>
struct has_elapsed_time<Event, std::void_t<decltype(std::declval<const Event&>().elapsedTime(std::declval<const Event&>()))>>
    : std::true_type
{
};

template <class Event>
auto event_ms(const Event& start, const Event& stop, int) -> decltype(start.elapsedTime(stop))
{
    return start.elapsedTime(stop);
}
template <class Event>
double event_ms(const Event&, const Event&, long)
{
    return std::nan("");
}

}  // namespace detail

/// True where CUDA calls are timed with CUDA events (c10::Event with elapsedTime, LibTorch >= 2.4).
constexpr bool timed_with_events() { return detail::has_elapsed_time<c10::Event>::value; }

/// Seconds per call of `f` on `device`: `warmup` untimed calls, then the median of `iterations`
/// timed ones. On CUDA each call sits between two CUDA events (timing-enabled, on the current
/// stream) where the LibTorch has them, else between two device synchronisations and the steady clock.
inline double seconds_per_call(const torch::Device& device, int warmup, int iterations, const std::function<void()>& f)
{
    for (int i = 0; i < warmup; ++i)
        f();
    std::vector<double> seconds;
    if (device.is_cuda() && timed_with_events()) {
        const c10::impl::VirtualGuardImpl guard(c10::DeviceType::CUDA);
        const auto stream = guard.getStream(device);
        std::vector<c10::Event> start, stop;
        for (int i = 0; i < iterations; ++i) {
            start.emplace_back(c10::DeviceType::CUDA, c10::EventFlag::BACKEND_DEFAULT);  // PYTORCH_DEFAULT: no timing
            stop.emplace_back(c10::DeviceType::CUDA, c10::EventFlag::BACKEND_DEFAULT);
        }
        for (int i = 0; i < iterations; ++i) {
            start[static_cast<std::size_t>(i)].record(stream);
            f();
            stop[static_cast<std::size_t>(i)].record(stream);
        }
        torch::cuda::synchronize();
        for (int i = 0; i < iterations; ++i)
            seconds.push_back(1e-3 * detail::event_ms(start[static_cast<std::size_t>(i)], stop[static_cast<std::size_t>(i)], 0));
        return median(seconds);
    }
    for (int i = 0; i < iterations; ++i) {
        if (device.is_cuda())
            torch::cuda::synchronize();
        const auto t0 = std::chrono::steady_clock::now();
        f();
        if (device.is_cuda())
            torch::cuda::synchronize();
        seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    return median(seconds);
}

/// True where this build can read the CUDA caching allocator's peak.
constexpr bool has_peak_memory() { return VITA_GPU_CHECK_CUDA_HEADERS != 0; }

/// Resets the peak of allocated bytes on `device` (CUDA with the CUDA headers; else nothing).
inline void reset_peak_memory(const torch::Device& device)
{
#if VITA_GPU_CHECK_CUDA_HEADERS
    if (device.is_cuda())
        c10::cuda::CUDACachingAllocator::resetPeakStats(device.has_index() ? device.index() : 0);
#else
    (void)device;
#endif
}

/// The peak of allocated bytes on `device` since the last reset, in MiB; NaN where unknown.
inline double peak_memory_mib(const torch::Device& device)
{
#if VITA_GPU_CHECK_CUDA_HEADERS
    if (device.is_cuda()) {
        const auto stats = c10::cuda::CUDACachingAllocator::getDeviceStats(device.has_index() ? device.index() : 0);
        return static_cast<double>(stats.allocated_bytes[0].peak) / (1024.0 * 1024.0);  // [0]: StatType::AGGREGATE
    }
#else
    (void)device;
#endif
    return std::nan("");
}

namespace detail {

// KinetoEvent's duration: durationUs() in LibTorch 1.13 to 2.0, durationNs() later.
template <class Event>
auto duration_ms(const Event& e, int) -> decltype(static_cast<double>(e.durationNs()))
{
    return static_cast<double>(e.durationNs()) * 1e-6;
}
template <class Event>
auto duration_ms(const Event& e, long) -> decltype(static_cast<double>(e.durationUs()))
{
    return static_cast<double>(e.durationUs()) * 1e-3;
}

}  // namespace detail

/// What one profiled run spent: the top `top` operators (CPU) or kernels (CUDA) by summed time,
/// and the sum over all of that device's events.
struct profile_summary
{
    std::vector<profile_row> rows;
    double total_ms = 0;     ///< summed time of every event of the device (kernels overlap nothing on one stream)
    long long events = 0;    ///< number of events of the device (kernel launches on CUDA)
};

/// Profiles `f` with torch's Kineto profiler (the C++ face of `torch.profiler`): the CPU
/// operators, and on CUDA the kernels (through CUPTI). Throws what the profiler throws (e.g. a
/// LibTorch built without Kineto).
inline profile_summary profile(const torch::Device& device, std::size_t top, const std::function<void()>& f)
{
#if defined(VITA_GPU_CHECK_NO_PROFILER)
    (void)device;
    (void)top;
    (void)f;
    throw vita::argument_error("the runner was built without the profiler (VITA_GPU_CHECK_NO_PROFILER)");
#else
    namespace tp = torch::autograd::profiler;
    const tp::ProfilerConfig config(tp::ProfilerState::KINETO);
    std::set<tp::ActivityType> activities{tp::ActivityType::CPU};
    if (device.is_cuda())
        activities.insert(tp::ActivityType::CUDA);
    tp::prepareProfiler(config, activities);
    tp::enableProfiler(config, activities);
    try {
        f();
        if (device.is_cuda())
            torch::cuda::synchronize();
    } catch (...) {
        tp::disableProfiler();
        throw;
    }
    const auto result = tp::disableProfiler();
    const auto wanted = device.is_cuda() ? c10::DeviceType::CUDA : c10::DeviceType::CPU;
    std::map<std::string, profile_row> by_name;
    profile_summary s;
    for (const auto& e : result->events()) {
        if (e.deviceType() != wanted)
            continue;
        auto& row = by_name[e.name()];
        row.name = e.name();
        row.calls += 1;
        row.total_ms += detail::duration_ms(e, 0);
        s.events += 1;
    }
    for (auto& [name, row] : by_name)
        s.rows.push_back(row);
    // On the CPU the operators nest (aten::conv2d holds aten::convolution ...): the shares are of
    // the summed time of the top-level and nested operators alike, a ranking rather than a split.
    for (const auto& r : s.rows)
        s.total_ms += r.total_ms;
    std::sort(s.rows.begin(), s.rows.end(), [](const auto& a, const auto& b) { return a.total_ms > b.total_ms; });
    if (s.rows.size() > top)
        s.rows.resize(top);
    for (auto& r : s.rows)
        r.share = s.total_ms > 0 ? r.total_ms / s.total_ms : 0;
    return s;
#endif
}

}  // namespace vita::gpu_check
