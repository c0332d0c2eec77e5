#pragma once
/// @file
/// A picture of a map with the robot's path: known cells coloured by T from red (0) through
/// yellow to green (1), unknown cells dark gray, the path a white line with the last position a
/// blue dot. RGB, 8 bits, first row the map's top (largest y), `scale` pixels per cell.
///
/// @code
/// auto rgb = vita::bev::picture(map.snapshot(), positions, /*scale=*/2);   // rgb.values: H × W × 3
/// @endcode

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include <vita/bev/layers.hpp>
#include <vita/bev/pose.hpp>
#include <vita/core/check.hpp>

namespace vita::bev {

/// An 8-bit RGB image, row-major (rows, cols, 3).
struct rgb_image
{
    std::int64_t rows = 0, cols = 0;
    std::vector<std::uint8_t> values;
};

/// The colour of traversability t ∈ [0, 1]: red → yellow → green.
inline std::array<std::uint8_t, 3> traversability_colour(float t)
{
    const double u = std::clamp(static_cast<double>(t), 0.0, 1.0);
    const auto byte = [](double v) { return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0)); };
    return {byte(2.0 * (1.0 - u)), byte(2.0 * u), 0};
}

/// The picture of `map` with the path through `positions` (grid-frame points; z ignored).
/// Throws `vita::argument_error` unless 1 ≤ scale ≤ 16.
inline rgb_image picture(const layers& map, const std::vector<vec3>& positions, int scale = 1)
{
    check_arg(scale >= 1 && scale <= 16, "scale", "is " + std::to_string(scale) + " but must be in [1, 16]");
    const grid_spec& g = map.grid;
    rgb_image out{g.rows * scale, g.cols * scale, {}};
    out.values.assign(static_cast<std::size_t>(out.rows * out.cols * 3), 0);
    const auto put = [&](std::int64_t x, std::int64_t y, std::array<std::uint8_t, 3> c) {
        if (x < 0 || y < 0 || x >= out.cols || y >= out.rows)
            return;
        std::copy(c.begin(), c.end(), out.values.begin() + static_cast<std::ptrdiff_t>(3 * (y * out.cols + x)));
    };
    for (std::int64_t r = 0; r < g.rows; ++r)
        for (std::int64_t c = 0; c < g.cols; ++c) {
            const auto k = static_cast<std::size_t>(r * g.cols + c);
            const auto colour = map.known(k) ? traversability_colour(map.traversability[k]) : std::array<std::uint8_t, 3>{64, 64, 64};
            for (int dy = 0; dy < scale; ++dy)
                for (int dx = 0; dx < scale; ++dx)
                    put(c * scale + dx, (g.rows - 1 - r) * scale + dy, colour);
        }
    // Picture coordinates (pixels, y down) of a grid-frame point.
    const auto px = [&](const vec3& p) { return (p.x - g.origin_x) / g.resolution * scale; };
    const auto py = [&](const vec3& p) { return (static_cast<double>(g.rows) - (p.y - g.origin_y) / g.resolution) * scale; };
    for (std::size_t i = 1; i < positions.size(); ++i) {
        const double x0 = px(positions[i - 1]), y0 = py(positions[i - 1]), x1 = px(positions[i]), y1 = py(positions[i]);
        const int steps = std::max(1, static_cast<int>(std::ceil(std::max(std::abs(x1 - x0), std::abs(y1 - y0)))));
        for (int s = 0; s <= steps; ++s) {
            const double a = static_cast<double>(s) / steps;
            put(static_cast<std::int64_t>(std::floor(x0 + a * (x1 - x0))), static_cast<std::int64_t>(std::floor(y0 + a * (y1 - y0))),
                {255, 255, 255});
        }
    }
    if (!positions.empty()) {
        const double x = px(positions.back()), y = py(positions.back());
        const int radius = 2 * scale;
        for (int dy = -radius; dy <= radius; ++dy)
            for (int dx = -radius; dx <= radius; ++dx)
                if (dx * dx + dy * dy <= radius * radius)
                    put(static_cast<std::int64_t>(std::floor(x)) + dx, static_cast<std::int64_t>(std::floor(y)) + dy, {40, 90, 255});
    }
    return out;
}

}  // namespace vita::bev
