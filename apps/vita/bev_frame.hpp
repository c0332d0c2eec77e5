#pragma once
// `vita infer --bev`: one image's bird's-eye map in a robot-centred grid from the maps the model
// gave (T, C, the risks) and the image's metric depth, intrinsics and camera mount (vita/bev).
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include <vita/bev/layers_io.hpp>
#include <vita/bev/nav2.hpp>
#include <vita/bev/picture.hpp>
#include <vita/bev/rasterise.hpp>
#include <vita/core/check.hpp>
#include <vita/cv/image_io.hpp>

#include "map_sequence.hpp"
#include "numeric_option.hpp"

namespace vita::app {

struct bev_frame_options
{
    bool enabled = false;
    std::string depth, intrinsics;
    double mount_height = 1.0, mount_pitch = 0.0;
    double size = 20.0, resolution = 0.05, depth_scale = 256.0, max_range = 20.0;
};

inline void add_bev_frame_options(CLI::App& cmd, bev_frame_options& o)
{
    cmd.add_flag("--bev", o.enabled, "also write each image's bird's-eye map (needs --bev-depth and --intrinsics; docs/bev.md)");
    cmd.add_option("--bev-depth", o.depth, "--bev: folder of metric depth <stem>.npy (m) or 16-bit <stem>.png (m x --depth-scale)");
    cmd.add_option("--intrinsics", o.intrinsics, "--bev: file with fx fy cx cy in pixels of the images");
    cmd.add_option("--mount-height", o.mount_height, "--bev: camera height above the ground (m)")->capture_default_str()
        ->check(vita::app::greater_than(0));
    cmd.add_option("--mount-pitch", o.mount_pitch, "--bev: camera pitch down (degrees)")->capture_default_str();
    cmd.add_option("--bev-size", o.size, "--bev: side of the robot-centred grid (m)")->capture_default_str()
        ->check(vita::app::greater_than(0));
    cmd.add_option("--bev-resolution", o.resolution, "--bev: cell side (m)")->capture_default_str()
        ->check(vita::app::greater_than(0));
    cmd.add_option("--depth-scale", o.depth_scale, "--bev: 16-bit PNG depth: metres = value / scale (ORFD: 256)")->capture_default_str()
        ->check(vita::app::greater_than(0));
}

/// Writes <out>/<stem>_bev.{pgm,yaml,png} and <out>/<stem>_bev/ for one image of rows × cols.
inline void write_bev_frame(const bev_frame_options& o, const std::string& out, const std::string& stem, std::int64_t rows,
                            std::int64_t cols, const std::vector<float>& t, const std::vector<float>& c,
                            const std::vector<float>& slope, const std::vector<float>& elevation)
{
    check_arg(!o.depth.empty() && !o.intrinsics.empty(), "--bev", "needs --bev-depth and --intrinsics");
    const auto depth = read_map(o.depth, stem, o.depth_scale);
    check_same_shape({depth.rows, depth.cols}, ("depth of " + stem).c_str(), {rows, cols}, "image");
    const auto view = [&](const std::vector<float>& v) {
        return geometry::image_view<const float>{v.empty() ? nullptr : v.data(), rows, cols};
    };
    const bev::pixel_maps<float> px{view(depth.values), view(t), view(c), view(slope), view(elevation)};
    const bev::projection p{read_intrinsics(o.intrinsics), bev::camera_mount{o.mount_height, o.mount_pitch}.extrinsics(), {}, o.max_range};
    const auto layers = bev::rasterise(px, p, bev::grid_spec::centred(o.size, o.size, o.resolution));
    const std::string base = out + "/" + stem + "_bev";
    bev::write_nav2(layers, base);
    bev::write_layers(layers, base);
    write_picture(base + ".png", bev::picture(layers, {{0, 0, 0}}, 1));
}

}  // namespace vita::app
