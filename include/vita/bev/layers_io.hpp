#pragma once
/// @file
/// The map layers as `.npy` files: `T.npy`, `C.npy`, `R_slope.npy`, `R_elev.npy` (float32, NaN
/// where unknown; the risks only when the map has them) and `count.npy` (int32), each (rows, cols)
/// in grid order (row 0 the lowest y, grid.hpp), and `grid.txt` with the grid's resolution,
/// extent and origin (`write_grid`, `read_grid`).
///
/// @code
/// vita::bev::write_layers(map.snapshot(), "out/map");   // out/map/T.npy, ...
/// @endcode

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <vita/bev/layers.hpp>
#include <vita/core/error.hpp>
#include <vita/io/npy.hpp>

namespace vita::bev {

/// Writes `g` as the lines `resolution`, `cols`, `rows`, `origin_x`, `origin_y` (name, value).
inline void write_grid(const grid_spec& g, const std::string& path)
{
    std::ofstream f(path);
    f.precision(17);
    f << "resolution " << g.resolution << "\ncols " << g.cols << "\nrows " << g.rows << "\norigin_x " << g.origin_x
      << "\norigin_y " << g.origin_y << "\n";
    if (!f)
        throw io_error("cannot write '" + path + "'");
}

/// Reads a grid written by `write_grid`. Throws `vita::io_error` for an unreadable file,
/// `vita::missing_key_error` for a missing line and `vita::corrupt_file_error` for an invalid grid.
inline grid_spec read_grid(const std::string& path)
{
    std::ifstream f(path);
    if (!f)
        throw io_error("cannot read '" + path + "'");
    std::map<std::string, double> values;
    std::string key;
    for (double v; f >> key >> v;)
        values[key] = v;
    const auto get = [&](const char* k) {
        const auto it = values.find(k);
        if (it == values.end())
            throw missing_key_error("'" + path + "' has no '" + k + "' line");
        return it->second;
    };
    const auto extent = [&](const char* k) {
        const double v = get(k);
        if (!(v >= 1 && v <= (1 << 14) && v == std::floor(v)))
            throw corrupt_file_error("'" + path + "' has " + k + " " + std::to_string(v) + " but expected a whole number in [1, 16384]");
        return static_cast<std::int64_t>(v);
    };
    grid_spec g{get("resolution"), extent("cols"), extent("rows"), get("origin_x"), get("origin_y")};
    try {
        check(g);
    } catch (const argument_error& e) {
        throw corrupt_file_error("'" + path + "' describes an invalid grid: " + e.what());
    }
    return g;
}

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
    write_grid(map.grid, dir + "/grid.txt");
}

}  // namespace vita::bev
