#pragma once
/// @file
/// A metric grid in the xy plane of a frame (the robot's, for a robot-centred map, or the world's):
/// resolution, extent and origin, and the cell of a point.
///
/// Cell (col, row) covers \f$[o_x + \text{col}\cdot s,\ o_x + (\text{col}+1) s) \times
/// [o_y + \text{row}\cdot s,\ o_y + (\text{row}+1) s)\f$, s the resolution; row 0 is the lowest y
/// (Nav2's origin is the lower-left corner of the map, as here; its image stores the top row
/// first, which the writers flip). Index of a cell: row · cols + col.
///
/// @code
/// auto g = vita::bev::grid_spec::centred(/*size_x=*/20, /*size_y=*/20, /*resolution=*/0.05);  // 400 × 400, robot at the centre
/// std::int64_t i = g.index_of(3.0, -1.2);   // -1 outside
/// @endcode

#include <cmath>
#include <cstdint>
#include <string>

#include <vita/core/check.hpp>

namespace vita::bev {

struct grid_spec;
void check(const grid_spec& g);

/// The geometry of a grid: `cols` × `rows` square cells of `resolution` metres, from (`origin_x`, `origin_y`).
struct grid_spec
{
    double resolution = 0.05;  ///< cell side (m); > 0. 5 cm: a wheel's footprint, Nav2's usual costmap resolution
    std::int64_t cols = 400;   ///< cells along x; > 0
    std::int64_t rows = 400;   ///< cells along y; > 0
    double origin_x = -10.0;   ///< x of the cells' lower-left corner (m)
    double origin_y = -10.0;   ///< y of the cells' lower-left corner (m)

    /// A grid of `size_x` × `size_y` metres centred on (`centre_x`, `centre_y`) (sizes rounded up to whole cells).
    static grid_spec centred(double size_x, double size_y, double resolution, double centre_x = 0, double centre_y = 0)
    {
        check_greater(resolution, 0.0, "resolution");
        check_greater(size_x, 0.0, "size_x");
        check_greater(size_y, 0.0, "size_y");
        grid_spec g;
        g.resolution = resolution;
        g.cols = static_cast<std::int64_t>(std::ceil(size_x / resolution - 1e-9));
        g.rows = static_cast<std::int64_t>(std::ceil(size_y / resolution - 1e-9));
        g.origin_x = centre_x - 0.5 * static_cast<double>(g.cols) * resolution;
        g.origin_y = centre_y - 0.5 * static_cast<double>(g.rows) * resolution;
        check(g);
        return g;
    }

    std::int64_t cells() const { return cols * rows; }
    /// The centre of cell (col, row).
    double x_of(std::int64_t col) const { return origin_x + (static_cast<double>(col) + 0.5) * resolution; }
    double y_of(std::int64_t row) const { return origin_y + (static_cast<double>(row) + 0.5) * resolution; }

    /// The index of the cell holding (x, y), or -1 outside the grid (or for a non-finite point).
    std::int64_t index_of(double x, double y) const
    {
        const double u = (x - origin_x) / resolution, v = (y - origin_y) / resolution;
        if (!(u >= 0 && v >= 0 && u < static_cast<double>(cols) && v < static_cast<double>(rows)))
            return -1;
        return static_cast<std::int64_t>(v) * cols + static_cast<std::int64_t>(u);
    }

    friend bool operator==(const grid_spec& a, const grid_spec& b)
    {
        return a.resolution == b.resolution && a.cols == b.cols && a.rows == b.rows && a.origin_x == b.origin_x &&
               a.origin_y == b.origin_y;
    }
    friend bool operator!=(const grid_spec& a, const grid_spec& b) { return !(a == b); }
};

/// Throws `vita::argument_error` naming the first invalid field of `g` (at most 16384 cells per side).
inline void check(const grid_spec& g)
{
    check_greater(g.resolution, 0.0, "grid.resolution");
    check_arg(g.cols > 0 && g.rows > 0, "grid", "has " + std::to_string(g.cols) + " x " + std::to_string(g.rows) +
                                                    " cells but both extents must be > 0");
    check_arg(g.cols <= (1 << 14) && g.rows <= (1 << 14), "grid",
              "has " + std::to_string(g.cols) + " x " + std::to_string(g.rows) + " cells but at most 16384 per side are supported");
    check_arg(std::isfinite(g.origin_x) && std::isfinite(g.origin_y), "grid.origin", "must be finite");
}

}  // namespace vita::bev
