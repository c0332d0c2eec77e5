#pragma once
/// @file
/// Where the ticks of a chart's axis go, and their labels: at "nice" values, as plotting libraries
/// place them (P. S. Heckbert, "Nice numbers for graph labels", Graphics Gems, 1990), instead of
/// at fifths of the data's range (19.2, 77.5, 136 optimiser steps).
///
/// - Linear axes: the step is 1, 2 or 5 × 10^k, the smallest such that at most `max_ticks` ticks
///   fall in the range; an integer axis (steps, epochs, severities) takes no step below 1.
/// - Log axes: the decades 10^k are the labelled ticks and 2..9 × 10^k the minor ones; a range
///   holding fewer than two decades labels 1, 2 and 5 × 10^k instead, and one holding fewer than
///   two of those takes the linear ticks of its values.
///
/// @code
/// auto t = vita::cv::linear_ticks(0.0, 137.0, 8, /*integer=*/true);  // 0, 20, 40, ..., 120
/// auto l = vita::cv::log_ticks(std::log10(0.2), std::log10(2.1));    // 0.2, 0.5, 1, 2 (+ minor 0.3, 0.4, ...)
/// @endcode

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <vita/core/check.hpp>

namespace vita::cv {

/// One tick of an axis at `position` (in the axis's coordinate: the value, or log10 of it on a log
/// axis). A major tick carries a label and a grid line; a minor one only a short mark.
struct axis_tick
{
    double position = 0;
    std::string label;
    bool major = true;
};

namespace detail {

/// The smallest 1, 2 or 5 × 10^k that is >= `raw` (> 0).
inline double nice_step(double raw)
{
    const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
    for (double m : {1.0, 2.0, 5.0})
        if (m * magnitude >= raw * (1 - 1e-12))
            return m * magnitude;
    return 10.0 * magnitude;
}

/// `value` with as many decimals as `step` needs ("0.25" at step 0.05, "120" at step 20); %g
/// beyond 10^6 or below 10^-4.
inline std::string tick_label(double value, double step)
{
    char buf[32];
    const double a = std::abs(value);
    if (a != 0 && (a >= 1e6 || a < 1e-4))
        std::snprintf(buf, sizeof buf, "%g", value);
    else
        std::snprintf(buf, sizeof buf, "%.*f", std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9))), value);
    return buf;
}

}  // namespace detail

/// The major ticks of the linear range [lo, hi] (lo < hi, finite): the multiples of the step
/// 1, 2 or 5 × 10^k in the range, the step the smallest that gives at most `max_ticks` (>= 2)
/// ticks; with `integer`, a step of at least 1.
inline std::vector<axis_tick> linear_ticks(double lo, double hi, int max_ticks = 8, bool integer = false)
{
    check_arg(std::isfinite(lo) && std::isfinite(hi) && lo < hi, "lo", "and 'hi' must be finite with lo < hi");
    check_arg(max_ticks >= 2, "max_ticks", "is " + std::to_string(max_ticks) + " but must be >= 2");
    double step = detail::nice_step((hi - lo) / (4.0 * max_ticks));  // then the next nice step until they fit
    if (integer)
        step = std::max(step, 1.0);
    const auto first = [&] { return std::ceil(lo / step - 1e-9); };
    const auto last = [&] { return std::floor(hi / step + 1e-9); };
    while (last() - first() + 1 > max_ticks)
        step = detail::nice_step(step * 1.5);
    std::vector<axis_tick> ticks;
    for (double k = first(); k <= last(); ++k) {
        const double v = k == 0 ? 0.0 : k * step;  // no "-0"
        ticks.push_back({v, detail::tick_label(v, step), true});
    }
    return ticks;
}

/// The ticks of a log axis over [lo, hi] in log10 units (lo < hi, finite): see the file comment.
inline std::vector<axis_tick> log_ticks(double lo, double hi, int max_ticks = 8)
{
    check_arg(std::isfinite(lo) && std::isfinite(hi) && lo < hi, "lo", "and 'hi' must be finite with lo < hi");
    const auto in_range = [&](double p) { return p >= lo - 1e-12 && p <= hi + 1e-12; };
    const auto decade_label = [](double value) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%g", value);
        return std::string(buf);
    };
    for (const std::vector<int>& labelled : {std::vector<int>{1}, std::vector<int>{1, 2, 5}}) {
        std::vector<axis_tick> ticks;
        int majors = 0;
        for (double k = std::floor(lo); k <= std::ceil(hi); ++k)
            for (int m = 1; m <= 9; ++m) {
                const double value = m * std::pow(10.0, k), p = std::log10(value);
                if (!in_range(p))
                    continue;
                const bool major = std::find(labelled.begin(), labelled.end(), m) != labelled.end();
                majors += major;
                ticks.push_back({p, major ? decade_label(value) : std::string(), major});
            }
        if (majors >= 2 && majors <= max_ticks + 2)
            return ticks;
        if (majors > max_ticks + 2) {  // many decades: every few decades, as on a linear axis of k
            std::vector<axis_tick> decades;
            for (const auto& t : linear_ticks(lo, hi, max_ticks, true))
                decades.push_back({t.position, decade_label(std::pow(10.0, t.position)), true});
            return decades;
        }
    }
    std::vector<axis_tick> ticks;  // less than a factor 2.5: linear ticks of the values
    for (const auto& t : linear_ticks(std::pow(10.0, lo), std::pow(10.0, hi), max_ticks))
        ticks.push_back({std::log10(t.position), t.label, true});
    return ticks;
}

}  // namespace vita::cv
