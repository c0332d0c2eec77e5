#pragma once
/// @file
/// Line charts as images: the loss curves of a training run and the precision–recall curves of an
/// evaluation. Axes with ticks, one colour per series, a legend; drawn with OpenCV.
///
/// @code
/// vita::cv::line_chart chart{"loss curves", "step", "loss"};
/// chart.series.push_back({"L_sem", steps, values});
/// vita::cv::write_image("loss.png", chart.render());
/// @endcode

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <vita/core/check.hpp>
#include <vita/cv/axis_ticks.hpp>
#include <vita/cv/image_io.hpp>

namespace vita::cv {

/// One line of a chart: points (x[i], y[i]); non-finite points are skipped.
struct chart_series
{
    std::string name;
    std::vector<double> x;
    std::vector<double> y;
};

/// A line chart. Axis ranges: the data's (with 4% margins) unless fixed by `x_range`/`y_range`
/// (min < max); `log_y` plots log10(y) of the positive values. Ticks at nice values
/// (`<vita/cv/axis_ticks.hpp>`): 1, 2, 5 × 10^k, integers only on an `integer_x` axis, decades
/// with minor ticks on a log axis.
struct line_chart
{
    std::string title;
    std::string x_label;
    std::string y_label;
    std::vector<chart_series> series;
    int width = 800;
    int height = 500;
    bool log_y = false;
    bool integer_x = false;       ///< x takes integer values (steps, epochs): no tick between integers
    std::vector<double> x_range;  ///< {min, max} or empty
    std::vector<double> y_range;  ///< {min, max} or empty

    /// The chart as an 8-bit BGR image (H, W, 3). Throws `vita::argument_error` for a series whose
    /// x and y differ in length, or a chart without any finite point.
    raster<std::uint8_t> render() const
    {
        check_arg(width >= 200 && height >= 150, "width", "and 'height' must be at least 200 x 150");
        const auto ty = [&](double v) { return log_y ? (v > 0 ? std::log10(v) : std::numeric_limits<double>::quiet_NaN()) : v; };
        double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
        for (const auto& s : series) {
            check_arg(s.x.size() == s.y.size(), "series", "'" + s.name + "' has " + std::to_string(s.x.size()) +
                                                              " x values but " + std::to_string(s.y.size()) + " y values");
            for (std::size_t i = 0; i < s.x.size(); ++i) {
                const double y = ty(s.y[i]);
                if (!std::isfinite(s.x[i]) || !std::isfinite(y))
                    continue;
                x0 = std::min(x0, s.x[i]);
                x1 = std::max(x1, s.x[i]);
                y0 = std::min(y0, y);
                y1 = std::max(y1, y);
            }
        }
        check_arg(std::isfinite(x0), "series", "hold no finite point to plot");
        if (x_range.size() == 2)
            x0 = x_range[0], x1 = x_range[1];
        if (y_range.size() == 2)
            y0 = ty(y_range[0]), y1 = ty(y_range[1]);
        if (x1 <= x0)
            x1 = x0 + 1;
        if (y1 <= y0)
            y1 = y0 + 1;
        if (x_range.size() != 2) {
            const double m = 0.04 * (x1 - x0);
            x0 -= m, x1 += m;
        }
        if (y_range.size() != 2) {
            const double m = 0.04 * (y1 - y0);
            y0 -= m, y1 += m;
        }
        ::cv::Mat img(height, width, CV_8UC3, ::cv::Scalar(255, 255, 255));
        const int left = 70, right = 20, top = 40, bottom = 50;
        const int pw = width - left - right, ph = height - top - bottom;
        const auto px = [&](double x) { return left + static_cast<int>(std::lround((x - x0) / (x1 - x0) * pw)); };
        const auto py = [&](double y) { return top + ph - static_cast<int>(std::lround((y - y0) / (y1 - y0) * ph)); };
        const auto font = ::cv::FONT_HERSHEY_SIMPLEX;
        const ::cv::Scalar ink(40, 40, 40), grid(225, 225, 225);
        for (const auto& t : linear_ticks(x0, x1, 8, integer_x)) {
            ::cv::line(img, {px(t.position), top}, {px(t.position), top + ph}, grid, 1);
            ::cv::putText(img, t.label, {px(t.position) - 4 * static_cast<int>(t.label.size()), top + ph + 18}, font, 0.4,
                          ink, 1, ::cv::LINE_AA);
        }
        for (const auto& t : log_y ? log_ticks(y0, y1) : linear_ticks(y0, y1)) {
            if (!t.major) {
                ::cv::line(img, {left, py(t.position)}, {left + 5, py(t.position)}, ink, 1);
                continue;
            }
            ::cv::line(img, {left, py(t.position)}, {left + pw, py(t.position)}, grid, 1);
            ::cv::putText(img, t.label, {5, py(t.position) + 4}, font, 0.4, ink, 1, ::cv::LINE_AA);
        }
        ::cv::rectangle(img, {left, top}, {left + pw, top + ph}, ink, 1);
        ::cv::putText(img, title, {left, 25}, font, 0.6, ink, 1, ::cv::LINE_AA);
        ::cv::putText(img, x_label, {left + pw / 2 - 20, height - 12}, font, 0.5, ink, 1, ::cv::LINE_AA);
        ::cv::putText(img, y_label + (log_y ? " (log)" : ""), {5, top - 8}, font, 0.45, ink, 1, ::cv::LINE_AA);
        static const ::cv::Scalar palette[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214},
                                               {189, 103, 148}, {75, 86, 140},  {194, 119, 227}, {127, 127, 127}};
        for (std::size_t s = 0; s < series.size(); ++s) {
            const auto colour = palette[s % 8];
            std::vector<::cv::Point> line;
            const auto flush = [&] {
                if (line.size() >= 2)
                    ::cv::polylines(img, line, false, colour, 2, ::cv::LINE_AA);
                else if (line.size() == 1)
                    ::cv::circle(img, line[0], 2, colour, -1, ::cv::LINE_AA);
                line.clear();
            };
            for (std::size_t i = 0; i < series[s].x.size(); ++i) {
                const double y = ty(series[s].y[i]);
                if (!std::isfinite(series[s].x[i]) || !std::isfinite(y)) {
                    flush();
                    continue;
                }
                line.push_back({std::clamp(px(series[s].x[i]), left, left + pw), std::clamp(py(y), top, top + ph)});
            }
            flush();
            const int ly = top + 18 + 18 * static_cast<int>(s);
            ::cv::line(img, {left + pw - 170, ly - 4}, {left + pw - 145, ly - 4}, colour, 2, ::cv::LINE_AA);
            ::cv::putText(img, series[s].name, {left + pw - 140, ly}, font, 0.45, ink, 1, ::cv::LINE_AA);
        }
        raster<std::uint8_t> out;
        out.extent = {height, width, 3};
        out.values.assign(img.data, img.data + img.total() * 3);
        return out;
    }
};

}  // namespace vita::cv
