#pragma once
/// @file
/// The map in ROS 2 Nav2 `map_server`'s format: an 8-bit PGM image and a YAML file with its
/// resolution, origin, mode and thresholds, and a reader that applies `map_server`'s rules.
///
/// Modes (`mode:` in the YAML), for a cell of traversability T:
/// - `raw` (the default): the pixel is the cost itself, \f$\mathrm{round}(100\,(1 - T))\f$ ∈ [0, 100]
///   (0 free, 100 lethal), and 255 for an unknown cell; `map_server` loads pixel p ≤ 100 as
///   occupancy p and any other value as unknown (−1). Keeps the graded cost for the planner.
/// - `trinary`: free (pixel 254) where T ≥ `free_above`, occupied (pixel 0) below, unknown 205;
///   loaded with occ = (255 − p)/255 as 100 when occ > occupied_thresh (0.65), 0 when
///   occ < free_thresh (0.196: 205 gives 0.19608, hence unknown, as ROS's map_saver writes it),
///   else −1.
///
/// The image's first row is the map's top (largest y); the YAML's `origin` is the lower-left
/// corner [x, y, yaw] with yaw 0 (the grid is axis-aligned). The occupancy that `read_nav2`
/// returns is in grid order (row 0 the lowest y), as `layers`.
///
/// @code
/// vita::bev::write_nav2(map.snapshot(), "out/map");            // out/map.pgm, out/map.yaml
/// auto grid = vita::bev::read_nav2("out/map.yaml");            // occupancy −1 / 0…100
/// @endcode
/// Reference: Nav2 map_server, `nav2_map_server/src/map_io.cpp` (modes trinary, scale, raw).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <vita/bev/layers.hpp>
#include <vita/core/check.hpp>
#include <vita/core/error.hpp>

namespace vita::bev {

/// How T becomes a Nav2 image (see the file comment).
enum class nav2_mode
{
    raw,      ///< cost 0–100, 255 unknown
    trinary,  ///< free 254 / occupied 0 / unknown 205
};

inline const char* to_string(nav2_mode m) { return m == nav2_mode::raw ? "raw" : "trinary"; }

struct nav2_options
{
    nav2_mode mode = nav2_mode::raw;
    double free_above = 0.5;  ///< trinary: T ≥ this is free; in [0, 1]. ½: the evaluation's threshold τ
};

/// A map as `map_server` loads it: occupancy −1 (unknown) or 0…100, in grid order.
struct occupancy_grid
{
    grid_spec grid;
    nav2_mode mode = nav2_mode::raw;
    std::vector<std::int8_t> occupancy;
};

/// The 8-bit Nav2 pixel of one cell (see the file comment).
inline std::uint8_t nav2_pixel(float traversability, bool known, const nav2_options& o)
{
    if (!known)
        return o.mode == nav2_mode::raw ? 255 : 205;
    if (o.mode == nav2_mode::trinary)
        return traversability >= o.free_above ? 254 : 0;
    return static_cast<std::uint8_t>(std::lround(100.0 * (1.0 - std::clamp(static_cast<double>(traversability), 0.0, 1.0))));
}

/// Writes `<stem>.pgm` and `<stem>.yaml` (the YAML names the image by its file name). Throws
/// `vita::io_error` when a file cannot be written, `vita::argument_error` for a bad threshold.
inline void write_nav2(const layers& map, const std::string& stem, const nav2_options& o = {})
{
    check_arg(o.free_above >= 0 && o.free_above <= 1, "free_above", "is " + std::to_string(o.free_above) + " but must be in [0, 1]");
    const grid_spec& g = map.grid;
    std::vector<std::uint8_t> image(static_cast<std::size_t>(g.cells()));
    for (std::int64_t r = 0; r < g.rows; ++r)
        for (std::int64_t c = 0; c < g.cols; ++c) {
            const auto k = static_cast<std::size_t>(r * g.cols + c);
            image[static_cast<std::size_t>((g.rows - 1 - r) * g.cols + c)] = nav2_pixel(map.traversability[k], map.known(k), o);
        }
    const std::string pgm = stem + ".pgm", yaml = stem + ".yaml";
    {
        std::ofstream f(pgm, std::ios::binary);
        f << "P5\n" << g.cols << " " << g.rows << "\n255\n";
        f.write(reinterpret_cast<const char*>(image.data()), static_cast<std::streamsize>(image.size()));
        if (!f)
            throw io_error("cannot write '" + pgm + "'");
    }
    std::ofstream f(yaml);
    char origin[128];
    std::snprintf(origin, sizeof origin, "[%.9g, %.9g, 0.0]", g.origin_x, g.origin_y);
    f << "image: " << std::filesystem::path(pgm).filename().string() << "\n"
      << "mode: " << to_string(o.mode) << "\n"
      << "resolution: " << g.resolution << "\n"
      << "origin: " << origin << "\n"
      << "negate: 0\n"
      << "occupied_thresh: 0.65\n"
      << "free_thresh: " << (o.mode == nav2_mode::trinary ? "0.196" : "0.25") << "\n";
    if (!f)
        throw io_error("cannot write '" + yaml + "'");
}

namespace detail {

/// The value of `key: value` in a flat YAML text, or throws `vita::missing_key_error`.
inline std::string yaml_value(const std::string& text, const std::string& key, const std::string& file)
{
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
        const auto colon = line.find(':');
        if (colon == std::string::npos || line.compare(0, colon, key) != 0 || colon != key.size())
            continue;
        auto v = line.substr(colon + 1);
        const auto b = v.find_first_not_of(" \t"), e = v.find_last_not_of(" \t\r");
        return b == std::string::npos ? std::string() : v.substr(b, e - b + 1);
    }
    throw missing_key_error("'" + file + "' has no '" + key + "' entry");
}

inline double yaml_number(const std::string& text, const std::string& key, const std::string& file)
{
    const std::string v = yaml_value(text, key, file);
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    if (v.empty() || *end != '\0' || !std::isfinite(x))
        throw corrupt_file_error("'" + file + "' has " + key + " '" + v + "' but expected a finite number");
    return x;
}

}  // namespace detail

/// Reads a Nav2 map (its YAML, which names the PGM image relative to itself) with `map_server`'s
/// rules for the modes `raw` and `trinary` (`negate` is read for trinary, where it inverts the shade). Throws `vita::missing_key_error`
/// for a missing YAML entry, `vita::corrupt_file_error` for a malformed value or image, and
/// `vita::io_error` for an unreadable file or another mode.
inline occupancy_grid read_nav2(const std::string& yaml_path)
{
    std::ifstream yf(yaml_path);
    if (!yf)
        throw io_error("cannot read '" + yaml_path + "'");
    const std::string text((std::istreambuf_iterator<char>(yf)), std::istreambuf_iterator<char>());
    occupancy_grid out;
    const std::string mode = detail::yaml_value(text, "mode", yaml_path);
    if (mode != "raw" && mode != "trinary")
        throw io_error("'" + yaml_path + "' has mode '" + mode + "'; only raw and trinary are read");
    out.mode = mode == "raw" ? nav2_mode::raw : nav2_mode::trinary;
    out.grid.resolution = detail::yaml_number(text, "resolution", yaml_path);
    const double occupied = detail::yaml_number(text, "occupied_thresh", yaml_path);
    const double free = detail::yaml_number(text, "free_thresh", yaml_path);
    const bool negate = detail::yaml_number(text, "negate", yaml_path) != 0;
    double origin[3];
    const std::string o = detail::yaml_value(text, "origin", yaml_path);
    if (std::sscanf(o.c_str(), "[%lf , %lf , %lf ]", &origin[0], &origin[1], &origin[2]) != 3)
        throw corrupt_file_error("'" + yaml_path + "' has origin '" + o + "' but expected [x, y, yaw]");
    out.grid.origin_x = origin[0];
    out.grid.origin_y = origin[1];
    const auto image_path = std::filesystem::path(yaml_path).parent_path() / detail::yaml_value(text, "image", yaml_path);

    std::ifstream pf(image_path, std::ios::binary);
    if (!pf)
        throw io_error("cannot read '" + image_path.string() + "'");
    std::string magic;
    long long cols = 0, rows = 0, maxval = 0;
    pf >> magic >> cols >> rows >> maxval;
    if (!pf || magic != "P5" || maxval != 255 || cols <= 0 || rows <= 0 || cols > (1 << 14) || rows > (1 << 14))
        throw corrupt_file_error("'" + image_path.string() + "' is not an 8-bit binary PGM (P5, maxval 255) of at most 16384 per side");
    pf.get();  // the one whitespace after maxval
    std::vector<std::uint8_t> image(static_cast<std::size_t>(cols * rows));
    pf.read(reinterpret_cast<char*>(image.data()), static_cast<std::streamsize>(image.size()));
    if (pf.gcount() != static_cast<std::streamsize>(image.size()))
        throw corrupt_file_error("'" + image_path.string() + "' is truncated");
    out.grid.cols = cols;
    out.grid.rows = rows;
    try {
        check(out.grid);
    } catch (const argument_error& e) {
        throw corrupt_file_error("'" + yaml_path + "' describes an invalid grid: " + e.what());
    }
    out.occupancy.resize(image.size());
    for (long long r = 0; r < rows; ++r)
        for (long long c = 0; c < cols; ++c) {
            const std::uint8_t p = image[static_cast<std::size_t>(r * cols + c)];
            std::int8_t v;
            if (out.mode == nav2_mode::raw) {
                v = p <= 100 ? static_cast<std::int8_t>(p) : std::int8_t(-1);
            } else {
                const double occ = (negate ? p : 255.0 - p) / 255.0;
                v = occ > occupied ? std::int8_t(100) : (occ < free ? std::int8_t(0) : std::int8_t(-1));
            }
            out.occupancy[static_cast<std::size_t>((rows - 1 - r) * cols + c)] = v;
        }
    return out;
}

}  // namespace vita::bev
