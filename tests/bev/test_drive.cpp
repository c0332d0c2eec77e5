// The synthetic drive: exact poses and depth along the trail, the map of the true per-pixel label
// against the world's true traversability grid (the projection's own error). The drive is in the
// dry grassland (3 trees): a tree's crown overhangs the ground, which a 2.5-D grid and a camera see
// differently (the camera sees the ground under its rim); docs/bev.md reports the forest's figures.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include <vita/bev/accumulate.hpp>
#include <vita/bev/evaluate.hpp>
#include <vita/bev/rasterise.hpp>
#include <vita/synth/render.hpp>
#include <vita/synth/sequence.hpp>

namespace {

struct drive
{
    vita::synth::scene scene;
    std::vector<vita::synth::drive_pose> poses;
    std::vector<vita::synth::frame> frames;
};

const drive& forest_drive()
{
    static const drive d = [] {
        vita::synth::scene_options o;
        o.width = o.height = 128;
        o.biome = vita::synth::biome::dry_grassland;
        drive out{vita::synth::generate_scene(11, o), {}, {}};
        out.poses = vita::synth::plan_drive(out.scene, {/*frames=*/10, /*step=*/0.8});
        for (const auto& p : out.poses)
            out.frames.push_back(vita::synth::render(vita::synth::at_pose(out.scene, p)));
        return out;
    }();
    return d;
}

vita::geometry::pinhole intrinsics_of(const vita::synth::scene& s)
{
    return {s.camera.k.fx, s.camera.k.fy, s.camera.k.cx, s.camera.k.cy};
}

}  // namespace

TEST_CASE("the drive's depth back-projects through its poses onto the terrain's surface", "[bev][drive]")
{
    const drive& d = forest_drive();
    REQUIRE(d.frames.size() == 10);
    const auto k = intrinsics_of(d.scene).bind(128, 128);
    double worst = 0;
    std::size_t terrain_pixels = 0;
    for (std::size_t f = 0; f < d.frames.size(); ++f) {
        const auto to_world = d.poses[f].robot_to_world * d.poses[f].camera_to_robot;
        const auto& frame = d.frames[f];
        for (int r = 0; r < 128; ++r)
            for (int c = 0; c < 128; ++c) {
                const std::size_t i = static_cast<std::size_t>(r * 128 + c);
                const auto cls = static_cast<vita::synth::semantic_class>(frame.semantic[i]);
                if (frame.depth[i] <= 0 || frame.instance[i] != 0 || cls == vita::synth::semantic_class::water)
                    continue;
                const auto p = to_world(k.at_depth(r, c, frame.depth[i]));
                worst = std::max(worst, std::abs(p.z - d.scene.land.height(p.x, p.y)));
                ++terrain_pixels;
            }
    }
    CHECK(terrain_pixels > 50000);
    CHECK(worst < 0.02);  // the renderer's float depth and its march's refinement, at up to 160 m
}

TEST_CASE("the map of the true per-pixel label matches the true grid where observed (IoU >= 0.98)", "[bev][drive]")
{
    const drive& d = forest_drive();
    const auto& start = d.poses.front().robot_to_world.translation;
    const auto grid = vita::bev::grid_spec::centred(30, 30, 0.1, start.x, start.y + 12);
    const std::vector<std::uint8_t> truth = vita::synth::true_traversability(d.scene, grid);
    vita::bev::bev_map<> map{{grid, /*decay=*/1.0}};
    std::vector<vita::bev::vec3> path;
    for (std::size_t f = 0; f < d.frames.size(); ++f) {
        const auto& frame = d.frames[f];
        const std::vector<std::uint8_t> label = vita::synth::evaluation_label(frame);
        const std::vector<float> t(label.begin(), label.end());
        const vita::bev::pixel_maps<float> px{{frame.depth.data(), 128, 128}, {t.data(), 128, 128}};
        const vita::bev::projection p{intrinsics_of(d.scene), d.poses[f].camera_to_robot, d.poses[f].robot_to_world, 15.0};
        map.add(vita::bev::rasterise(px, p, map.grid()));
        path.push_back(d.poses[f].robot_to_world.translation);
    }
    const auto layers = map.snapshot();
    const auto rows = vita::bev::evaluate(layers, truth, path, {0, 5, 10, 15});
    const auto& all = rows.back().counts;
    INFO("observed cells " << all.tp + all.fp + all.fn + all.tn << ", tp " << all.tp << ", fp " << all.fp << ", fn " << all.fn);
    CHECK(all.tp + all.fp + all.fn + all.tn > 10000);
    CHECK(all.tp > 2000);
    CHECK(all.tn > 500);  // the world has obstacles in view, not only free ground
    CHECK(all.iou(vita::metrics::zero_division::zero) >= 0.98);
    for (std::size_t b = 0; b + 1 < rows.size(); ++b)
        CHECK(rows[b].counts.iou(vita::metrics::zero_division::zero) >= 0.95);
}

TEST_CASE("the true grid sees a tree's crown from above only below the clearance", "[bev][drive]")
{
    vita::synth::scene_options o;
    o.width = o.height = 64;
    const auto scene = vita::synth::generate_scene(11, o);  // a forest
    auto bare = scene;
    bare.objects.clear();  // the terrain alone
    std::size_t crowns = 0, as_terrain = 0;
    for (const auto& p : scene.objects) {
        if (p.label != vita::synth::semantic_class::tree_crown)
            continue;
        // A point under the crown's rim, 0.7 of its smaller radius from its centre (the trunk stands at the centre).
        const double x = p.centre.x + 0.7 * std::min(p.radii.x, p.radii.y), y = p.centre.y;
        const double bottom = p.centre.z - p.radii.z - scene.land.ground(x, y);
        if (bottom < 0.5)
            continue;
        ++crowns;
        CHECK(!vita::synth::traversable_from_above(scene, x, y, /*clearance=*/50.0));  // the crown
        as_terrain += vita::synth::traversable_from_above(scene, x, y, /*clearance=*/0.3) ==
                      vita::synth::traversable_from_above(bare, x, y, 0.3);  // what lies under its rim
    }
    REQUIRE(crowns > 3);
    CHECK(as_terrain >= crowns - 2);  // another object (a bush, a rock) may stand under a rim
}
