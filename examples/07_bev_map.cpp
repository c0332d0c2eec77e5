// A bird's-eye traversability map over a synthetic drive: eight frames along the trail, each
// frame's T (here a model's stand-in: the true per-pixel label blurred at its edges into a score,
// with confidence lower there) back-projected with exact depth, intrinsics, extrinsics and poses
// into a rolling 24 m window at 10 cm, accumulated with the log-odds update, printed as a coarse
// text map and scored against the world's true grid per distance to the path. Writes the Nav2
// files into the system's temporary folder.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <vita/bev/accumulate.hpp>
#include <vita/bev/evaluate.hpp>
#include <vita/bev/nav2.hpp>
#include <vita/bev/rasterise.hpp>
#include <vita/synth/render.hpp>
#include <vita/synth/sequence.hpp>

int main()
{
    vita::synth::scene_options o;
    o.width = o.height = 160;
    o.biome = vita::synth::biome::dry_grassland;
    const auto scene = vita::synth::generate_scene(3, o);
    const auto poses = vita::synth::plan_drive(scene, {/*frames=*/8, /*step=*/1.0});
    const auto& k = scene.camera.k;
    const vita::geometry::pinhole intrinsics{k.fx, k.fy, k.cx, k.cy};

    vita::bev::bev_map<vita::bev::log_odds> map{{vita::bev::grid_spec::centred(24, 24, 0.1), /*decay=*/0.99}};
    std::vector<vita::bev::vec3> path;
    for (const auto& pose : poses) {
        const auto frame = vita::synth::render(vita::synth::at_pose(scene, pose));
        const auto label = vita::synth::evaluation_label(frame);
        // A score from the label: 0.9 / 0.1 inside regions, 0.5 with confidence 0.2 on their edges.
        std::vector<float> t(label.size()), c(label.size());
        for (int r = 0; r < k.height; ++r)
            for (int col = 0; col < k.width; ++col) {
                const std::size_t i = static_cast<std::size_t>(r * k.width + col);
                const bool edge = (col > 0 && label[i - 1] != label[i]) || (r > 0 && label[i - k.width] != label[i]);
                t[i] = edge ? 0.5f : (label[i] ? 0.9f : 0.1f);
                c[i] = edge ? 0.2f : 0.9f;
            }
        const vita::bev::pixel_maps<float> px{{frame.depth.data(), k.height, k.width}, {t.data(), k.height, k.width},
                                              {c.data(), k.height, k.width}};
        map.recentre(pose.robot_to_world.translation.x, pose.robot_to_world.translation.y);
        map.add(vita::bev::rasterise(px, {intrinsics, pose.camera_to_robot, pose.robot_to_world, /*max_range=*/15.0}, map.grid()));
        path.push_back(pose.robot_to_world.translation);
    }
    const auto layers = map.snapshot();

    // A text map, 1 character per metre: '#' untraversable, '.' traversable, ' ' unknown, 'R' the robot (top = north).
    const auto& g = layers.grid;
    for (std::int64_t r = g.rows - 5; r >= 0; r -= 10) {
        std::string line;
        for (std::int64_t c = 5; c < g.cols; c += 10) {
            const auto i = static_cast<std::size_t>(r * g.cols + c);
            const auto& p = path.back();
            const bool robot = std::abs(g.x_of(c) - p.x) < 0.5 && std::abs(g.y_of(r) - p.y) < 0.5;
            line += robot ? 'R' : (!layers.known(i) ? ' ' : (layers.traversability[i] >= 0.5f ? '.' : '#'));
        }
        std::printf("|%s|\n", line.c_str());
    }

    const auto truth = vita::synth::true_traversability(scene, g);
    const auto rows = vita::bev::evaluate(layers, truth, path, {0, 4, 8, 12});
    std::printf("%zu of %lld cells known\n", layers.known_cells(), static_cast<long long>(g.cells()));
    for (const auto& row : rows) {
        const auto zd = vita::metrics::zero_division::zero;
        std::printf("distance [%4.1f, %4.1f) m: IoU %.3f  precision %.3f  recall %.3f\n", row.near, row.far, row.counts.iou(zd),
                    row.counts.precision(zd), row.counts.recall(zd));
    }
    const std::string stem = (std::filesystem::temp_directory_path() / "vita_example_bev_map").string();
    vita::bev::write_nav2(layers, stem);
    std::printf("Nav2 map: %s.yaml and %s.pgm\n", stem.c_str(), stem.c_str());
    return rows.back().counts.iou(vita::metrics::zero_division::zero) > 0.9 ? 0 : 1;
}
