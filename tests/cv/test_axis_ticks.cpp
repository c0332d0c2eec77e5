// The tick rule of the charts (vita/cv/axis_ticks.hpp): 1, 2, 5 x 10^k, integers on an integer
// axis, decades with minor ticks on a log axis.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include <vita/core/error.hpp>
#include <vita/cv/axis_ticks.hpp>

using vita::cv::axis_tick;

namespace {

std::vector<std::string> major_labels(const std::vector<axis_tick>& ticks)
{
    std::vector<std::string> labels;
    for (const auto& t : ticks)
        if (t.major)
            labels.push_back(t.label);
    return labels;
}

/// m x 10^k with m in {1, 2, 5}.
bool is_nice(double step)
{
    const double m = step / std::pow(10.0, std::floor(std::log10(step) + 1e-9));
    return std::abs(m - 1) < 1e-9 || std::abs(m - 2) < 1e-9 || std::abs(m - 5) < 1e-9;
}

}  // namespace

TEST_CASE("Linear ticks step by 1, 2 or 5 x 10^k, inside the range, at most max_ticks of them", "[cv][axis_ticks]")
{
    const std::vector<std::pair<double, double>> ranges{{0, 1}, {-5.48, 142.48}, {0.256, 2.03}, {-3e-4, 7e-4},
                                                        {1999, 2003}, {0, 3.2e6}, {-17, -2}};
    for (const auto& [lo, hi] : ranges)
        for (int max_ticks : {3, 5, 8}) {
            const auto t = vita::cv::linear_ticks(lo, hi, max_ticks);
            INFO(lo << " .. " << hi << ", at most " << max_ticks);
            REQUIRE(t.size() >= 2);
            CHECK(static_cast<int>(t.size()) <= max_ticks);
            const double step = t[1].position - t[0].position;
            CHECK(is_nice(step));
            for (std::size_t i = 0; i < t.size(); ++i) {
                CHECK(t[i].major);
                CHECK(t[i].position >= lo - 1e-12);
                CHECK(t[i].position <= hi + 1e-12);
                CHECK(std::abs(std::remainder(t[i].position, step)) < 1e-9 * std::max(1.0, std::abs(t[i].position)));
                if (i > 0)
                    CHECK(t[i].position - t[i - 1].position == Approx(step));
            }
            // the smallest such step: the next smaller nice step would give too many ticks
            const double smaller = step / (is_nice(step / 2) ? 2 : 2.5);
            CHECK(std::floor(hi / smaller + 1e-9) - std::ceil(lo / smaller - 1e-9) + 1 > max_ticks);
        }
}

TEST_CASE("The loss curves' optimiser steps get round labels, and an integer axis no fractions", "[cv][axis_ticks]")
{
    using L = std::vector<std::string>;
    // the 4% margins of a 0..137 step axis; before: ticks at -5.48, 24.1, ..., 142
    CHECK(major_labels(vita::cv::linear_ticks(-5.48, 142.48, 8, true)) == L{"0", "20", "40", "60", "80", "100", "120", "140"});
    CHECK(major_labels(vita::cv::linear_ticks(0.84, 5.16, 8, true)) == L{"1", "2", "3", "4", "5"});  // severities
    CHECK(major_labels(vita::cv::linear_ticks(0.9, 2.1, 8, true)) == L{"1", "2"});
    CHECK(major_labels(vita::cv::linear_ticks(0.9, 2.1, 8)) == L{"1.0", "1.2", "1.4", "1.6", "1.8", "2.0"});
    CHECK(major_labels(vita::cv::linear_ticks(0, 1, 6)) == L{"0.0", "0.2", "0.4", "0.6", "0.8", "1.0"});
    CHECK(major_labels(vita::cv::linear_ticks(-0.3, 0.7, 6)) == L{"-0.2", "0.0", "0.2", "0.4", "0.6"});  // no "-0.0"
}

TEST_CASE("Log ticks label the decades and mark 2..9 x 10^k as minor ticks", "[cv][axis_ticks]")
{
    using L = std::vector<std::string>;
    const auto t = vita::cv::log_ticks(std::log10(8.5e-4), std::log10(12.0));
    CHECK(major_labels(t) == L{"0.001", "0.01", "0.1", "1", "10"});
    std::size_t minor = 0;
    for (const auto& tick : t)
        if (!tick.major) {
            ++minor;
            CHECK(tick.label.empty());
            const double m = std::pow(10.0, tick.position - std::floor(tick.position + 1e-12));
            CHECK(std::abs(m - std::round(m)) < 1e-9);  // an integer multiple of its decade
        }
    CHECK(minor == 1 + 4 * 8 + 0);  // 9e-4, then 2..9 in each of the four decades below 10; 11 is none
    CHECK(t.front().position == Approx(std::log10(9e-4)));
}

TEST_CASE("A log axis over less than two decades labels 1, 2, 5 x 10^k, then linear values", "[cv][axis_ticks]")
{
    using L = std::vector<std::string>;
    // the log-loss axis of a short run: before, 2.03, 0.721, 0.256
    CHECK(major_labels(vita::cv::log_ticks(std::log10(0.256), std::log10(2.03))) == L{"0.5", "1", "2"});
    const auto narrow = vita::cv::log_ticks(std::log10(1.1), std::log10(1.9));
    CHECK(major_labels(narrow) == L{"1.2", "1.4", "1.6", "1.8"});
    CHECK(narrow.front().position == Approx(std::log10(1.2)));
    // many decades: every few decades
    CHECK(major_labels(vita::cv::log_ticks(-12, 6)) == L{"1e-10", "1e-05", "1", "100000"});
}

TEST_CASE("Tick ranges must be finite and increasing", "[cv][axis_ticks]")
{
    CHECK_THROWS_AS(vita::cv::linear_ticks(1, 1), vita::argument_error);
    CHECK_THROWS_AS(vita::cv::linear_ticks(0, std::nan("")), vita::argument_error);
    CHECK_THROWS_AS(vita::cv::log_ticks(2, 1), vita::argument_error);
    CHECK_THROWS_WITH(vita::cv::linear_ticks(0, 1, 1), Catch::Matchers::Contains("argument 'max_ticks' is 1 but must be >= 2"));
}
