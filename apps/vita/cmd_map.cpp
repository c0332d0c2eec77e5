// vita map: a bird's-eye traversability map over a sequence of frames (vita/bev, docs/bev.md).
//   vita map --frames DIR (--maps DIR | --labels DIR) --out DIR [--truth DIR] [--grid FILE | --size M] [...]
// Per frame: the depth map of DIR/depth, the intrinsics (DIR/intrinsics.txt), the extrinsics
// (DIR/extrinsics.txt, or --mount-height/--mount-pitch) and the frame's pose (DIR/poses.txt, TUM;
// or KITTI camera poses) carry the frame's T (and C, R_slope, R_elev: `vita infer`'s .npy files, or
// a binary label as T with C = 1) into the map. Writes OUT/map.pgm + map.yaml (Nav2), OUT/layers/
// (.npy), OUT/map.png (the map and the robot's path) and, with --truth, OUT/evaluation.json (IoU,
// precision, recall per distance to the path) and OUT/comparison.png (map | truth).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <vita/bev/accumulate.hpp>
#include <vita/bev/evaluate.hpp>
#include <vita/bev/layers_io.hpp>
#include <vita/bev/nav2.hpp>
#include <vita/bev/picture.hpp>
#include <vita/bev/rasterise.hpp>
#include <vita/bev/trajectory.hpp>
#include <vita/cv/image_io.hpp>
#include <vita/io/npy.hpp>

#include "commands.hpp"
#include "map_sequence.hpp"
#include "numeric_option.hpp"
#include "progress.hpp"
#include "registry.hpp"

namespace vita::app {
namespace {

struct map_run
{
    std::string frames, maps, labels, out, truth, grid_file, poses, pose_format = "tum";
    double resolution = 0.05, size = 40.0, depth_scale = 256.0;
    double max_range = 20.0, max_height = 2.0, decay = 0.99;
    double mount_height = 0.0, mount_pitch = 0.0;
    std::string cell_policy = "mean", update = "weighted", nav2 = "raw";
    int picture_scale = 2;
};

/// T (and C, the risks) of one frame: `vita infer`'s <stem>_T.npy ... or a binary label PNG.
struct frame_maps
{
    geometry::image<float> t, c, slope, elevation;
};

frame_maps read_frame_maps(const map_run& run, const std::string& stem)
{
    frame_maps m;
    if (!run.labels.empty()) {
        const auto path = (std::filesystem::path(run.labels) / (stem + ".png")).string();
        const auto r = cv::read_image<std::uint8_t>(path);
        if (r.extent.channels != 1)
            throw corrupt_file_error("'" + path + "' has " + std::to_string(r.extent.channels) + " channels but expected a gray label");
        m.t = geometry::image<float>(r.extent.rows, r.extent.cols);
        for (std::size_t i = 0; i < m.t.values.size(); ++i)
            m.t.values[i] = r.values[i] > 0 ? 1.0f : 0.0f;
        return m;
    }
    m.t = read_map(run.maps, stem + "_T");
    if (std::filesystem::exists(std::filesystem::path(run.maps) / (stem + "_C.npy")))
        m.c = read_map(run.maps, stem + "_C");
    if (std::filesystem::exists(std::filesystem::path(run.maps) / (stem + "_R_slope.npy"))) {
        m.slope = read_map(run.maps, stem + "_R_slope");
        m.elevation = read_map(run.maps, stem + "_R_elev");
    }
    return m;
}

template <class Policy, class Update>
void build_map(const map_run& run, const Policy& policy, const Update& update)
{
    const std::string dir = run.frames;
    const auto stems = frame_stems(dir + "/depth");
    const geometry::pinhole k = read_intrinsics(dir + "/intrinsics.txt");
    const bev::rigid_transform extrinsics = run.mount_height > 0 ? bev::camera_mount{run.mount_height, run.mount_pitch}.extrinsics()
                                                                 : read_extrinsics(dir + "/extrinsics.txt");
    const std::string pose_file = run.poses.empty() ? dir + "/poses.txt" : run.poses;
    const auto poses = run.pose_format == "kitti" ? bev::read_kitti(pose_file, extrinsics) : bev::read_tum(pose_file);
    check_arg(poses.size() == stems.size(), "--poses",
              "holds " + std::to_string(poses.size()) + " poses but the depth folder " + std::to_string(stems.size()) + " frames");

    std::vector<std::uint8_t> truth;
    bev::map_options options;
    options.decay = run.decay;
    const bool world_fixed = !run.truth.empty() || !run.grid_file.empty();
    if (!run.truth.empty()) {
        options.grid = bev::read_grid(run.truth + "/grid.txt");
        const auto t = io::read_npy<std::uint8_t>(run.truth + "/labels.npy");
        check_same_shape(t.shape, "truth/labels.npy", {options.grid.rows, options.grid.cols}, "truth/grid.txt");
        truth = t.values;
    } else if (!run.grid_file.empty()) {
        options.grid = bev::read_grid(run.grid_file);
    } else {
        const auto& p0 = poses.front().pose.translation;
        options.grid = bev::grid_spec::centred(run.size, run.size, run.resolution, p0.x, p0.y);
    }
    bev::bev_map<Update> map{options, update};
    std::vector<bev::vec3> path;
    std::filesystem::create_directories(run.out);
    progress_bar bar("map", stems.size());
    double rasterise_seconds = 0;
    for (std::size_t i = 0; i < stems.size(); ++i) {
        const auto depth = read_map(dir + "/depth", stems[i], run.depth_scale);
        const frame_maps m = read_frame_maps(run, stems[i]);
        check_same_shape({m.t.rows, m.t.cols}, ("T of frame " + stems[i]).c_str(), {depth.rows, depth.cols}, "depth");
        const auto view = [](const geometry::image<float>& im) { return geometry::image_view<const float>{im.values.empty() ? nullptr : im.values.data(), im.rows, im.cols}; };
        const bev::pixel_maps<float> px{view(depth), view(m.t), view(m.c), view(m.slope), view(m.elevation)};
        const auto& pose = poses[i].pose;
        if (!world_fixed)
            map.recentre(pose.translation.x, pose.translation.y);
        const auto start = std::chrono::steady_clock::now();
        map.add(bev::rasterise(px, {k, extrinsics, pose, run.max_range, run.max_height}, map.grid(), policy));
        rasterise_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        path.push_back(pose.translation);
        bar.advance();
    }
    const bev::layers layers = map.snapshot();
    bev::write_nav2(layers, run.out + "/map", {run.nav2 == "trinary" ? bev::nav2_mode::trinary : bev::nav2_mode::raw, 0.5});
    bev::write_layers(layers, run.out + "/layers");
    const auto pic = bev::picture(layers, path, run.picture_scale);
    write_picture(run.out + "/map.png", pic);
    std::printf("vita map: %zu frames, %.1f frames/s (projection and update %.2f ms per frame), %zu of %lld cells known, written to %s\n",
                stems.size(), stems.size() / bar.elapsed_seconds(), 1e3 * rasterise_seconds / stems.size(), layers.known_cells(),
                static_cast<long long>(layers.grid.cells()), run.out.c_str());
    if (truth.empty())
        return;

    const auto rows = bev::evaluate(layers, truth, path, {0, 5, 10, 15, 20, 30});
    nlohmann::json bins = nlohmann::json::array();
    std::printf("%-12s %8s %8s %8s %8s\n", "distance", "cells", "IoU", "prec.", "recall");
    for (const auto& r : rows) {
        const auto& c = r.counts;
        const auto zd = metrics::zero_division::zero;
        const std::string range = std::isinf(r.far) ? "all" : std::to_string(int(r.near)) + "-" + std::to_string(int(r.far)) + " m";
        std::printf("%-12s %8lld %8.4f %8.4f %8.4f\n", range.c_str(), static_cast<long long>(c.tp + c.fp + c.fn + c.tn), c.iou(zd),
                    c.precision(zd), c.recall(zd));
        bins.push_back({{"near_m", r.near}, {"far_m", std::isinf(r.far) ? nlohmann::json(nullptr) : nlohmann::json(r.far)},
                        {"tp", c.tp}, {"fp", c.fp}, {"fn", c.fn}, {"tn", c.tn}, {"iou", c.iou(zd)}, {"precision", c.precision(zd)},
                        {"recall", c.recall(zd)}});
    }
    std::ofstream(run.out + "/evaluation.json") << nlohmann::json{{"frames", stems.size()}, {"threshold", 0.5}, {"bins", bins}}.dump(2) << "\n";
    // map | truth, side by side (the truth where the map observed the cell, gray elsewhere)
    bev::layers shown = bev::layers::unknown(layers.grid, false);
    for (std::size_t i = 0; i < truth.size(); ++i)
        if (truth[i] <= 1 && layers.known(i)) {
            shown.traversability[i] = truth[i];
            shown.count[i] = 1;
        }
    const auto right = bev::picture(shown, path, run.picture_scale);
    const std::int64_t gap = 8, cols = pic.cols * 2 + gap;
    std::vector<std::uint8_t> both(static_cast<std::size_t>(pic.rows * cols * 3), 255);
    for (std::int64_t r = 0; r < pic.rows; ++r)
        for (std::int64_t c = 0; c < pic.cols; ++c)
            for (int ch = 0; ch < 3; ++ch) {
                const auto from = static_cast<std::size_t>(3 * (r * pic.cols + c));
                both[static_cast<std::size_t>(3 * (r * cols + c) + ch)] = pic.values[from + 2 - ch];
                both[static_cast<std::size_t>(3 * (r * cols + c + pic.cols + gap) + ch)] = right.values[from + 2 - ch];
            }
    cv::write_image(run.out + "/comparison.png", both.data(), {pic.rows, cols, 3});
}

void run_map(const map_run& run)
{
    check_arg(run.maps.empty() != run.labels.empty(), "--maps, --labels", "exactly one of them must be given");
    if (run.update == "log-odds") {
        if (run.cell_policy == "worst")
            return build_map(run, bev::worst_case{}, bev::log_odds{});
        return build_map(run, bev::confidence_weighted_mean{}, bev::log_odds{});
    }
    if (run.cell_policy == "worst")
        return build_map(run, bev::worst_case{}, bev::confidence_weighted{});
    build_map(run, bev::confidence_weighted_mean{}, bev::confidence_weighted{});
}

void add_map(CLI::App& parent)
{
    auto run = std::make_shared<map_run>();
    auto* cmd = parent.add_subcommand("map", command_description("map"));
    cmd->option_defaults()->always_capture_default();
    cmd->add_option("--frames", run->frames, "sequence folder: depth/, intrinsics.txt, extrinsics.txt, poses.txt (docs/bev.md)")
        ->required()
        ->check(CLI::ExistingDirectory);
    cmd->add_option("--maps", run->maps, "vita infer's output folder (<stem>_T.npy, _C.npy, _R_slope.npy, _R_elev.npy)")
        ->check(CLI::ExistingDirectory);
    cmd->add_option("--labels", run->labels, "binary label PNGs <stem>.png as T (non-zero = traversable, C = 1)")
        ->check(CLI::ExistingDirectory);
    cmd->add_option("--out", run->out, "output folder, created if needed")->required();
    cmd->add_option("--truth", run->truth, "true grid (labels.npy, grid.txt; vita synth --sequence): map on its grid, evaluate")
        ->check(CLI::ExistingDirectory);
    cmd->add_option("--grid", run->grid_file, "a world-fixed grid (grid.txt) instead of the rolling window")->check(CLI::ExistingFile);
    cmd->add_option("--poses", run->poses, "pose file (default FRAMES/poses.txt)")->check(CLI::ExistingFile);
    cmd->add_option("--pose-format", run->pose_format, "tum: robot poses; kitti: camera poses (3 x 4)")
        ->check(CLI::IsMember({"tum", "kitti"}));
    cmd->add_option("--resolution", run->resolution, "rolling window: cell side (m)")->check(vita::app::greater_than(0));
    cmd->add_option("--size", run->size, "rolling window: side (m), centred on the robot")->check(vita::app::greater_than(0));
    cmd->add_option("--depth-scale", run->depth_scale, "16-bit PNG depth: metres = value / scale (ORFD: 256)")->check(vita::app::greater_than(0));
    cmd->add_option("--max-range", run->max_range, "pixels farther than this (m) are skipped")->check(vita::app::greater_than(0));
    cmd->add_option("--max-height", run->max_height, "points higher above the robot's ground plane (m) are skipped")
        ->check(vita::app::greater_than(0));
    cmd->add_option("--decay", run->decay, "evidence kept per frame, in (0, 1]")
        ->check(vita::app::in_interval({0, false}, {1}));
    cmd->add_option("--mount-height", run->mount_height, "camera height (m) instead of extrinsics.txt (with --mount-pitch)")
        ->check(vita::app::greater_than(0));
    cmd->add_option("--mount-pitch", run->mount_pitch, "camera pitch down (degrees), with --mount-height");
    cmd->add_option("--cell-policy", run->cell_policy, "pixels of a cell: mean (confidence-weighted) or worst")
        ->check(CLI::IsMember({"mean", "worst"}));
    cmd->add_option("--update", run->update, "frames of a cell: weighted (confidence-weighted mean) or log-odds")
        ->check(CLI::IsMember({"weighted", "log-odds"}));
    cmd->add_option("--nav2-mode", run->nav2, "raw (cost 0-100, 255 unknown) or trinary")->check(CLI::IsMember({"raw", "trinary"}));
    cmd->add_option("--picture-scale", run->picture_scale, "pixels per cell of map.png")->check(vita::app::in_interval({1}, {16}));
    cmd->callback([run] { run_map(*run); });
}

}  // namespace

static const registrar registered_map{"map", &add_map};

}  // namespace vita::app
