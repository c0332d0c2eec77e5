#pragma once
/// @file
/// The map layers as `.npy` files: `T.npy`, `C.npy`, `R_slope.npy`, `R_elev.npy` (float32, NaN
/// where unknown; the risks only when the map has them) and `count.npy` (int32), each (rows, cols)
/// in grid order (row 0 the lowest y, grid.hpp), and `grid.txt` with the grid's resolution,
/// extent and origin.
///
/// @code
/// vita::bev::write_layers(map.snapshot(), "out/map");   // out/map/T.npy, ...
/// @endcode

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <vita/bev/layers.hpp>
#include <vita/core/error.hpp>
#include <vita/io/npy.hpp>

namespace vita::bev {

/// Writes the layers into the folder `dir` (created). Throws `vita::io_error` on failure.
inline void write_layers(const layers& map, const std::string& dir)
{
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec)
        throw io_error("cannot create folder '" + dir + "': " + ec.message());
    const shape_t shape{map.grid.rows, map.grid.cols};
    io::write_npy(dir + "/T.npy", map.traversability.data(), shape);
    io::write_npy(dir + "/C.npy", map.confidence.data(), shape);
    if (map.has_risks()) {
        io::write_npy(dir + "/R_slope.npy", map.slope_risk.data(), shape);
        io::write_npy(dir + "/R_elev.npy", map.elevation_risk.data(), shape);
    }
    const std::vector<std::int32_t> count(map.count.begin(), map.count.end());
    io::write_npy(dir + "/count.npy", count.data(), shape);
    std::ofstream f(dir + "/grid.txt");
    f.precision(10);
    f << "resolution " << map.grid.resolution << "\ncols " << map.grid.cols << "\nrows " << map.grid.rows << "\norigin_x "
      << map.grid.origin_x << "\norigin_y " << map.grid.origin_y << "\n";
    if (!f)
        throw io_error("cannot write '" + dir + "/grid.txt'");
}

}  // namespace vita::bev
