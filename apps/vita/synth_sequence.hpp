#pragma once
// `vita synth --sequence N`: a drive of N frames along the trail of one scene (vita/synth/sequence.hpp),
// written as the sequence folder of map_sequence.hpp with the world's true traversability grid.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <vita/bev/layers.hpp>
#include <vita/bev/layers_io.hpp>
#include <vita/bev/picture.hpp>
#include <vita/bev/trajectory.hpp>
#include <vita/synth/dataset.hpp>
#include <vita/synth/sequence.hpp>

#include "map_sequence.hpp"
#include "parallel.hpp"
#include "progress.hpp"
#include "synth_io.hpp"

namespace vita::app {

struct sequence_options
{
    std::size_t frames = 0;          ///< --sequence
    double step = 0.5;               ///< metres between frames
    double truth_resolution = 0.1;   ///< cell of the true grid (m)
    double truth_margin = 20.0;      ///< the true grid reaches this far ahead of and beside the path (m): the map's range
    double speed = 2.5;              ///< m/s, for the time stamps of poses.txt
};

/// The frame ids "000000", ...
inline std::string frame_id(std::size_t k)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%06zu", k);
    return buf;
}

/// Writes the drive of `o.frames` frames through the first in-domain biome of `d` into `out`.
inline void write_sequence(const std::string& out, const synth::dataset_options& d, const sequence_options& o, unsigned threads)
{
    synth::scene_options so = d.scene;
    so.width = so.height = d.size;
    so.biome = d.biomes.empty() ? synth::biome::forest : d.biomes.front();
    const synth::scene scene = synth::generate_scene(d.seed, so);
    const auto poses = synth::plan_drive(scene, {o.frames, o.step});
    for (const char* sub : {"images", "depth", "labels", "eval", "truth"})
        std::filesystem::create_directories(std::filesystem::path(out) / sub);
    const auto& k = scene.camera.k;
    write_intrinsics(out + "/intrinsics.txt", {k.fx, k.fy, k.cx, k.cy});
    write_extrinsics(out + "/extrinsics.txt", poses.front().camera_to_robot);
    std::vector<bev::timed_pose> trajectory;
    for (std::size_t i = 0; i < poses.size(); ++i)
        trajectory.push_back({static_cast<double>(i) * o.step / o.speed, poses[i].robot_to_world});
    bev::write_tum(out + "/poses.txt", trajectory);

    progress_bar bar("synth sequence", poses.size());
    const png_writer writer;
    parallel_for_rethrow_first(
        poses.size(), threads,
        [&](std::size_t i) {
            const synth::frame f = synth::render(synth::at_pose(scene, poses[i]), d.render);
            const std::string id = frame_id(i);
            writer.write_rgb(out + "/images/" + id + ".png", f.width, f.height, f.rgb.data());
            writer.write_gray(out + "/labels/" + id + ".png", f.width, f.height, f.semantic.data());
            writer.write_gray(out + "/eval/" + id + ".png", f.width, f.height,
                              synth::to_png_levels(synth::evaluation_label(f, d.evaluation)).data());
            io::write_npy(out + "/depth/" + id + ".npy", f.depth.data(), {f.height, f.width});
        },
        [&](std::size_t) { bar.advance(); });

    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    std::vector<bev::vec3> path;
    for (const auto& p : poses) {
        const auto& t = p.robot_to_world.translation;
        x0 = std::min(x0, t.x), x1 = std::max(x1, t.x), y0 = std::min(y0, t.y), y1 = std::max(y1, t.y);
        path.push_back(t);
    }
    // The drive heads north (+y): the grid reaches the margin ahead and to the sides, 2 m behind the start.
    const double south = y0 - 2.0, north = y1 + o.truth_margin;
    const auto grid = bev::grid_spec::centred(x1 - x0 + 2 * o.truth_margin, north - south, o.truth_resolution, 0.5 * (x0 + x1),
                                              0.5 * (south + north));
    const auto truth = synth::true_traversability(scene, grid, 2.0, d.evaluation);
    io::write_npy(out + "/truth/labels.npy", truth.data(), {grid.rows, grid.cols});
    bev::write_grid(grid, out + "/truth/grid.txt");
    bev::layers shown = bev::layers::unknown(grid, false);
    for (std::size_t i = 0; i < truth.size(); ++i)
        if (truth[i] <= 1) {
            shown.traversability[i] = truth[i];
            shown.count[i] = 1;
        }
    write_picture(out + "/truth/truth.png", bev::picture(shown, path, 2));
    std::printf("vita synth --sequence: %zu frames of %dx%d (%s, %.2f m apart) and the true grid (%lldx%lld at %.2f m) written to %s "
                "(%.1f s)\n",
                poses.size(), d.size, d.size, std::string(synth::name_of(so.biome)).c_str(), o.step,
                static_cast<long long>(grid.cols), static_cast<long long>(grid.rows), grid.resolution, out.c_str(), bar.elapsed_seconds());
}

}  // namespace vita::app
