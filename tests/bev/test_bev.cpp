// The bird's-eye map: frame conventions, exact back-projection and rasterisation on analytic
// scenes (flat ground seen by a level camera, a box on it), accumulation, the Nav2 files and bad input.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <tuple>
#include <vector>

#include <vita/backend/eigen.hpp>
#include <vita/bev/accumulate.hpp>
#include <vita/bev/evaluate.hpp>
#include <vita/bev/ground_scale.hpp>
#include <vita/bev/layers_io.hpp>
#include <vita/bev/nav2.hpp>
#include <vita/bev/picture.hpp>
#include <vita/bev/rasterise.hpp>
#include <vita/bev/trajectory.hpp>
#include <vita/io/npy.hpp>

#include "support/backends.hpp"
#include "support/errors.hpp"

using namespace vita::bev;
using vita::geometry::vec3;

namespace {

void check_near(const vec3& a, const vec3& b, double tol = 1e-12)
{
    CHECK(a.x == Approx(b.x).margin(tol));
    CHECK(a.y == Approx(b.y).margin(tol));
    CHECK(a.z == Approx(b.z).margin(tol));
}

/// A level camera (pitch 0) `height` above flat ground, f px focal length, size × size pixels, and
/// optionally an axis-aligned box [x0, x1] × [y0, y1] × [0, top] in the robot frame. The depth is
/// traced in the robot frame directly (a pixel's ray there is (1, −(c − cx)/f, −(r − cy)/f) per
/// unit of camera z), independently of the library's conventions. T is 0 on the box, 1 elsewhere.
struct level_scene
{
    int size = 400;
    double f = 200, height = 1.5;
    double box[5] = {0, 0, 0, 0, 0};  // x0, x1, y0, y1, top; top = 0: no box
    std::vector<float> depth, t;

    double c0() const { return 0.5 * (size - 1); }
    vita::geometry::pinhole intrinsics() const { return {f, f, c0(), c0()}; }

    void render()
    {
        depth.assign(static_cast<std::size_t>(size * size), 0.0f);
        t.assign(depth.size(), 1.0f);
        for (int r = 0; r < size; ++r)
            for (int c = 0; c < size; ++c) {
                const vec3 d{1.0, -(c - c0()) / f, -(r - c0()) / f};
                double z = d.z < 0 ? height / -d.z : HUGE_VAL;  // ground z_r = 0
                bool on_box = false;
                if (box[4] > 0) {  // slab test of the ray (0, 0, h) + s d against the box
                    double lo = 0, hi = HUGE_VAL;
                    const double o[3] = {0, 0, height}, dir[3] = {d.x, d.y, d.z};
                    const double bmin[3] = {box[0], box[2], 0}, bmax[3] = {box[1], box[3], box[4]};
                    for (int a = 0; a < 3; ++a) {
                        const double s0 = (bmin[a] - o[a]) / dir[a], s1 = (bmax[a] - o[a]) / dir[a];
                        lo = std::max(lo, std::min(s0, s1));
                        hi = std::min(hi, std::max(s0, s1));
                    }
                    if (lo <= hi && lo < z) {
                        z = lo;
                        on_box = true;
                    }
                }
                const auto i = static_cast<std::size_t>(r * size + c);
                depth[i] = z < HUGE_VAL ? static_cast<float>(z) : 0.0f;
                t[i] = on_box ? 0.0f : 1.0f;
            }
    }

    pixel_maps<float> maps() const { return {{depth.data(), size, size}, {t.data(), size, size}}; }
};

}  // namespace

TEST_CASE("a point on each camera axis lands on the right robot axis (OpenCV camera, REP 103 robot)", "[bev][pose]")
{
    const rigid_transform o = optical_to_body();
    check_near(o({0, 0, 1}), {1, 0, 0});   // forward
    check_near(o({1, 0, 0}), {0, -1, 0});  // right = −left
    check_near(o({0, 1, 0}), {0, 0, -1});  // down = −up

    // 1.2 m high, 30° down: the optical axis points forward and down, the image's x axis to the right.
    const rigid_transform e = camera_mount{1.2, 30.0}.extrinsics();
    const double c = std::cos(30.0 * M_PI / 180), s = std::sin(30.0 * M_PI / 180);
    check_near(e({0, 0, 0}), {0, 0, 1.2});
    check_near(e({0, 0, 1}), {c, 0, 1.2 - s});
    check_near(e({1, 0, 0}), {0, -1, 1.2});
    check_near(e({0, 1, 0}), {-s, 0, 1.2 - c});
    // yaw 90° (left): the camera looks along the robot's y; roll 90°: its right points down.
    check_near(camera_mount{1, 0, 0, 90}.extrinsics()({0, 0, 1}), {0, 1, 1});
    check_near(camera_mount{1, 0, 90, 0}.extrinsics()({1, 0, 0}), {0, 0, 0});

    // A pose: robot at (5, 2) heading 90° (north): its x axis is the world's y.
    const rigid_transform pose = from_quaternion({5, 2, 0}, 0, 0, std::sin(M_PI / 4), std::cos(M_PI / 4));
    check_near(pose({1, 0, 0}), {5, 3, 0});
    check_near(pose({0, 1, 0}), {4, 2, 0});
    CHECK(pose.yaw() == Approx(M_PI / 2));
    check_near((inverse(pose) * pose)({0.3, -0.7, 2}), {0.3, -0.7, 2});
    const rigid_transform kitti = from_matrix_3x4({0, -1, 0, 5, 1, 0, 0, 2, 0, 0, 1, 0});
    check_near(kitti({1, 0, 0}), pose({1, 0, 0}));
}

TEST_CASE("flat ground seen by a level camera maps to a flat, fully known area of the right size", "[bev][rasterise]")
{
    level_scene scene;
    scene.render();
    const double range = 5.0, res = 0.1;
    const grid_spec grid = grid_spec::centred(12, 12, res);
    const rigid_transform extrinsics = camera_mount{scene.height, 0}.extrinsics();
    const layers map = rasterise(scene.maps(), {scene.intrinsics(), extrinsics, {}, range}, grid);

    // The seen ground: x from the bottom row's ray to the range, |y| ≤ x · (c0 + ½)/f (the image's side edges).
    const double near = scene.height * scene.f / (scene.size - 1 - scene.c0()), half_tan = (scene.c0() + 0.5) / scene.f;
    std::size_t inside = 0, outside_known = 0, inside_unknown = 0, known = 0;
    double area = 0;
    for (std::int64_t r = 0; r < grid.rows; ++r)
        for (std::int64_t c = 0; c < grid.cols; ++c) {
            const auto k = static_cast<std::size_t>(r * grid.cols + c);
            const double x = grid.x_of(c), y = grid.y_of(r), m = res;  // one cell of margin at the edges
            const bool surely_in = x > near + m && x < range - m && std::abs(y) < x * half_tan - m;
            const bool surely_out = x < near - m || x > range + m || std::abs(y) > (x + m) * half_tan + m;
            inside += surely_in;
            inside_unknown += surely_in && !map.known(k);
            outside_known += surely_out && map.known(k);
            known += map.known(k);
            if (map.known(k))
                CHECK(map.traversability[k] == 1.0f);
            else
                CHECK(std::isnan(map.traversability[k]));
        }
    CHECK(inside > 1000);
    CHECK(inside_unknown == 0);
    CHECK(outside_known == 0);
    // The wedge's area: ∫ 2 x tan dx from near to range (range in z-depth = x on level ground).
    area = half_tan * (range * range - near * near);
    CHECK(static_cast<double>(known) * res * res == Approx(area).epsilon(0.03));
}

TEST_CASE("a box on the ground marks the cells of its footprint, and only those", "[bev][rasterise]")
{
    level_scene scene;
    scene.box[0] = 3.02, scene.box[1] = 3.58, scene.box[2] = 0.42, scene.box[3] = 0.98, scene.box[4] = 0.5;
    scene.render();
    const double res = 0.1;
    const grid_spec grid = grid_spec::centred(12, 12, res);
    const projection p{scene.intrinsics(), camera_mount{scene.height, 0}.extrinsics(), {}, 5.0};
    const layers worst = rasterise(scene.maps(), p, grid, worst_case{});
    const layers mean = rasterise(scene.maps(), p, grid);
    std::size_t marked = 0, in_footprint = 0;
    for (std::int64_t r = 0; r < grid.rows; ++r)
        for (std::int64_t c = 0; c < grid.cols; ++c) {
            const auto k = static_cast<std::size_t>(r * grid.cols + c);
            const double x = grid.x_of(c), y = grid.y_of(r);
            const bool inside = x > 3.02 && x < 3.58 && y > 0.42 && y < 0.98;
            in_footprint += inside;
            if (!worst.known(k))
                continue;
            const bool obstacle = worst.traversability[k] == 0.0f;
            marked += obstacle;
            CHECK(obstacle == inside);  // the box's edges lie 2 cm inside its footprint's cells: no tie
            CHECK(mean.traversability[k] >= worst.traversability[k]);
        }
    // The faces seen from the camera (front and right) and the top: every footprint cell is hit.
    CHECK(in_footprint == 36);
    CHECK(marked == 36);
}

TEST_CASE("a world-fixed grid places the frame through the robot's pose", "[bev][rasterise]")
{
    level_scene scene;
    scene.size = 100, scene.f = 50;
    scene.render();
    const rigid_transform pose = from_quaternion({5, 2, 0}, 0, 0, std::sin(M_PI / 4), std::cos(M_PI / 4));
    const grid_spec grid = grid_spec::centred(16, 16, 0.25, 5, 2);
    const layers map = rasterise(scene.maps(), {scene.intrinsics(), camera_mount{scene.height, 0}.extrinsics(), pose, 4.0}, grid);
    CHECK(map.known(static_cast<std::size_t>(grid.index_of(5.0, 5.0))));   // 3 m ahead of the robot (north)
    CHECK(!map.known(static_cast<std::size_t>(grid.index_of(8.0, 2.0))));  // 3 m east: outside the view
    CHECK(!map.known(static_cast<std::size_t>(grid.index_of(5.0, -1.0))));  // behind
}

TEST_CASE("the cell policies merge a cell's pixels by confidence or by the worst one", "[bev][cell_policy]")
{
    const confidence_weighted_mean mean;
    confidence_weighted_mean::cell m;
    mean.add(m, {1.0f, 0.75f, 0.0f, 0.2f});
    mean.add(m, {0.0f, 0.25f, 1.0f, 0.6f});
    const observation v = mean.value(m);
    CHECK(v.traversability == Approx(0.75));
    CHECK(v.confidence == Approx(0.5));
    CHECK(v.slope_risk == Approx(0.25));
    CHECK(v.elevation_risk == Approx(0.3));
    const worst_case worst;
    worst_case::cell w;
    worst.add(w, {0.9f, 0.8f, 0.1f, 0.0f});
    worst.add(w, {0.3f, 0.4f, 0.0f, 0.7f});
    worst.add(w, {0.6f, 1.0f, 0.2f, 0.1f});
    const observation u = worst.value(w);
    CHECK(u.traversability == 0.3f);
    CHECK(u.confidence == 0.4f);
    CHECK(u.slope_risk == 0.2f);
    CHECK(u.elevation_risk == 0.7f);
}

namespace {

/// One frame on `g` with value t and confidence c in the cells of `cells`.
layers frame_of(const grid_spec& g, std::vector<std::size_t> cells, float t, float c)
{
    layers f = layers::unknown(g, false);
    for (auto k : cells) {
        f.traversability[k] = t;
        f.confidence[k] = c;
        f.count[k] = 1;
    }
    return f;
}

}  // namespace

TEST_CASE("accumulation: the weighted mean and the log-odds update, decay and the rolling window", "[bev][accumulate]")
{
    const grid_spec g = grid_spec::centred(2, 2, 0.5);  // 4 × 4
    bev_map<> mean{{g, /*decay=*/1.0}};
    mean.add(frame_of(g, {5}, 1.0f, 1.0f));
    mean.add(frame_of(g, {5}, 0.0f, 1.0f));
    CHECK(mean.snapshot().traversability[5] == Approx(0.5));
    CHECK(mean.snapshot().count[5] == 2);
    CHECK(!mean.snapshot().known(6));

    bev_map<> decayed{{g, /*decay=*/0.5}};
    decayed.add(frame_of(g, {5}, 1.0f, 1.0f));
    decayed.add(frame_of(g, {5}, 0.0f, 1.0f));
    CHECK(decayed.snapshot().traversability[5] == Approx(1.0 / 3.0));  // (½·1·1 + 1·0) / (½ + 1)

    bev_map<log_odds> odds{{g, 1.0}};
    odds.add(frame_of(g, {5}, 0.99f, 1.0f));
    CHECK(odds.snapshot().traversability[5] == Approx(0.99));
    odds.add(frame_of(g, {5}, 0.01f, 1.0f));
    CHECK(odds.snapshot().traversability[5] == Approx(0.5).margin(1e-6));
    for (int i = 0; i < 10; ++i)
        odds.add(frame_of(g, {5}, 1.0f, 1.0f));
    CHECK(odds.snapshot().traversability[5] == Approx(1.0 / (1.0 + std::exp(-6.0))));  // clamped at L_max
    bev_map<log_odds> fading{{g, 0.5}};
    fading.add(frame_of(g, {5}, 0.99f, 1.0f));
    fading.add(frame_of(g, {}, 0.0f, 1.0f));
    CHECK(fading.snapshot().traversability[5] == Approx(1.0 / (1.0 + std::exp(-0.5 * std::log(99.0)))));

    // The window follows the robot by whole cells: the cell at (x, y) = (-0.25, 0.25) stays there.
    bev_map<> window{{g, 1.0}};
    const std::size_t k = static_cast<std::size_t>(g.index_of(-0.25, 0.25));
    window.add(frame_of(g, {k}, 0.25f, 1.0f));
    window.recentre(0.6, -0.1);
    const grid_spec& moved = window.grid();
    CHECK(moved.origin_x == Approx(-0.5));
    CHECK(moved.origin_y == Approx(-1.5));
    const layers s = window.snapshot();
    REQUIRE(s.known_cells() == 1);
    CHECK(s.traversability[static_cast<std::size_t>(moved.index_of(-0.25, 0.25))] == 0.25f);
    CHECK_THROWS_AS(window.add(frame_of(g, {0}, 1.0f, 1.0f)), vita::argument_error);  // the old grid
}

TEST_CASE("the Nav2 files round-trip through map_server's rules, raw and trinary", "[bev][nav2]")
{
    grid_spec g = grid_spec::centred(1.5, 1.0, 0.5, 10.0, -3.0);  // 3 × 2
    layers map = layers::unknown(g, false);
    const float t[6] = {0.0f, 0.3f, 1.0f, 0.7f, 0.2f, 0.5f};
    for (std::size_t k = 0; k < 5; ++k) {  // cell 5 stays unknown
        map.traversability[k] = t[k];
        map.confidence[k] = 1;
        map.count[k] = 1;
    }
    const auto dir = std::filesystem::temp_directory_path() / "vita_bev_nav2";
    std::filesystem::create_directories(dir);
    const std::string stem = (dir / "map").string();

    write_nav2(map, stem);
    occupancy_grid raw = read_nav2(stem + ".yaml");
    CHECK(raw.grid == g);
    CHECK(raw.mode == nav2_mode::raw);
    CHECK(raw.occupancy == std::vector<std::int8_t>{100, 70, 0, 30, 80, -1});

    write_nav2(map, stem, {nav2_mode::trinary, 0.5});
    occupancy_grid tri = read_nav2(stem + ".yaml");
    CHECK(tri.occupancy == std::vector<std::int8_t>{100, 100, 0, 0, 100, -1});
    // The image's first row is the map's top: cells 3..5 (row 1).
    std::ifstream pgm(stem + ".pgm", std::ios::binary);
    std::string header((std::istreambuf_iterator<char>(pgm)), std::istreambuf_iterator<char>());
    CHECK(header.substr(header.size() - 6) == std::string("\xfe\x00\xcd\x00\x00\xfe", 6));

    // Broken files: a truncated image, a missing key.
    std::filesystem::resize_file(stem + ".pgm", std::filesystem::file_size(stem + ".pgm") - 1);
    CHECK(vita::test::throws_exactly<vita::corrupt_file_error>([&] { read_nav2(stem + ".yaml"); }));
    std::ofstream(stem + ".yaml") << "image: map.pgm\nmode: raw\nresolution: 0.5\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n";
    CHECK(vita::test::throws_exactly<vita::missing_key_error>([&] { read_nav2(stem + ".yaml"); }));
    CHECK_THROWS_WITH(read_nav2(stem + ".yaml"), Catch::Contains("'origin'"));
    std::filesystem::remove_all(dir);
}

TEST_CASE("the layers are written as .npy with NaN where unknown, and the picture keeps unknown cells gray", "[bev][io]")
{
    grid_spec g = grid_spec::centred(1.0, 1.0, 0.5);  // 2 × 2
    layers map = frame_of(g, {0, 3}, 0.0f, 0.5f);
    map.traversability[3] = 1.0f;
    const auto dir = (std::filesystem::temp_directory_path() / "vita_bev_layers").string();
    write_layers(map, dir);
    const auto t = vita::io::read_npy<float>(dir + "/T.npy");
    CHECK(t.shape == vita::shape_t{2, 2});
    CHECK(t.values[0] == 0.0f);
    CHECK(std::isnan(t.values[1]));
    CHECK(vita::io::read_npy<std::int32_t>(dir + "/count.npy").values == std::vector<std::int32_t>{1, 0, 0, 1});
    CHECK(!std::filesystem::exists(dir + "/R_slope.npy"));
    CHECK(read_grid(dir + "/grid.txt") == g);
    std::ofstream(dir + "/grid.txt") << "resolution 0.5\ncols 1e30\nrows 2\norigin_x 0\norigin_y 0\n";
    CHECK(vita::test::throws_exactly<vita::corrupt_file_error>([&] { read_grid(dir + "/grid.txt"); }));
    std::ofstream(dir + "/grid.txt") << "resolution 0.5\nrows 2\norigin_x 0\norigin_y 0\n";
    CHECK(vita::test::throws_exactly<vita::missing_key_error>([&] { read_grid(dir + "/grid.txt"); }));
    std::filesystem::remove_all(dir);

    const rgb_image pic = picture(map, {}, 1);
    REQUIRE(pic.values.size() == 12);
    // Picture row 0 = grid row 1: cell 2 unknown (gray), cell 3 green; row 1: cell 0 red, cell 1 gray.
    CHECK(std::vector<std::uint8_t>(pic.values.begin(), pic.values.end()) ==
          std::vector<std::uint8_t>{64, 64, 64, 0, 255, 0, 255, 0, 0, 64, 64, 64});
}

TEST_CASE("the map's accuracy is counted per distance to the path over observed cells", "[bev][evaluate]")
{
    grid_spec g = grid_spec::centred(4.0, 1.0, 1.0, 2.0, 0.5);  // 4 × 1, cell centres x = 0.5 … 3.5
    layers map = frame_of(g, {0, 1, 2}, 1.0f, 1.0f);
    map.traversability[2] = 0.0f;
    const std::vector<std::uint8_t> truth{1, 0, 0, 1};
    const auto rows = evaluate(map, truth, {{0, 0.5, 0}}, {0, 1, 10});
    REQUIRE(rows.size() == 3);
    CHECK(rows[0].counts.tp == 1);  // cell 0 at 0.5 m
    CHECK(rows[1].counts.fp == 1);  // cell 1: predicted free, truly not
    CHECK(rows[1].counts.tn == 1);  // cell 2
    CHECK(rows[2].counts.tp + rows[2].counts.fp + rows[2].counts.tn + rows[2].counts.fn == 3);  // cell 3 unobserved
    CHECK(rows[2].counts.iou(vita::metrics::zero_division::zero) == Approx(0.5));
}

TEST_CASE("relative inverse depth is scaled to the ground near the robot (ssi alignment)", "[bev][ground_scale]")
{
    level_scene scene;
    scene.size = 120, scene.f = 60;
    scene.render();
    const int n = scene.size;
    Eigen::Tensor<double, 3, Eigen::RowMajor> relative(1, n, n), mask(1, n, n);
    for (int i = 0; i < n * n; ++i) {
        const double z = scene.depth[static_cast<std::size_t>(i)];
        relative.data()[i] = z > 0 ? (1.0 / z - 0.1) / 0.3 : 5.0;  // metric 1/z = 0.3 x + 0.1; the sky far off
        mask.data()[i] = z > 0;
    }
    const rigid_transform e = camera_mount{scene.height, 0}.extrinsics();
    const auto fit = fit_to_ground(relative, mask, scene.intrinsics(), e);
    REQUIRE(fit.size() == 1);
    CHECK(fit[0].scale == Approx(0.3));
    CHECK(fit[0].shift == Approx(0.1));
    CHECK(fit[0].support > 100);
    const std::vector<double> host(relative.data(), relative.data() + n * n);
    const auto depth = metric_depth<double>({host.data(), n, n}, fit[0], vita::geometry::depth_kind::inverse_depth);
    CHECK(depth(n - 1, n / 2) == Approx(scene.depth[static_cast<std::size_t>((n - 1) * n + n / 2)]).epsilon(1e-6));

    Eigen::Tensor<double, 3, Eigen::RowMajor> none(1, n, n);
    none.setZero();
    CHECK(vita::test::throws_exactly<vita::degenerate_ground_plane_error>([&] { fit_to_ground(relative, none, scene.intrinsics(), e); }));
}

TEST_CASE("bad input to the bird's-eye map throws typed errors naming the argument", "[bev][errors]")
{
    level_scene scene;
    scene.size = 40, scene.f = 20;
    scene.render();
    const projection p{scene.intrinsics(), camera_mount{scene.height, 0}.extrinsics(), {}, 5.0};
    const grid_spec grid = grid_spec::centred(12, 12, 0.1);
    std::vector<float> small(10 * 10, 1.0f);
    auto maps = scene.maps();
    maps.traversability = {small.data(), 10, 10};
    CHECK(vita::test::throws_exactly<vita::shape_mismatch_error>([&] { rasterise(maps, p, grid); }));

    scene.t[static_cast<std::size_t>(39 * 40 + 20)] = std::numeric_limits<float>::quiet_NaN();  // a ground pixel
    CHECK_THROWS_WITH(rasterise(scene.maps(), p, grid), Catch::Contains("'traversability'") && Catch::Contains("(39, 20)"));
    scene.t[static_cast<std::size_t>(39 * 40 + 20)] = 1.0f;
    scene.depth[0] = std::numeric_limits<float>::infinity();  // invalid depth is skipped, not an error
    CHECK_NOTHROW(rasterise(scene.maps(), p, grid));

    grid_spec empty = grid;
    empty.cols = 0;
    CHECK_THROWS_WITH(rasterise(scene.maps(), p, empty), Catch::Contains("'grid'"));
    CHECK_THROWS_AS(rasterise(scene.maps(), {scene.intrinsics(), p.camera_to_robot, {}, 0.0}, grid), vita::argument_error);
    const projection no_focal{{0, 20, 19.5, 19.5}, p.camera_to_robot, {}, 5.0};
    CHECK_THROWS_WITH(rasterise(scene.maps(), no_focal, grid), Catch::Contains("'fx'"));
    CHECK_THROWS_WITH(from_quaternion({0, 0, 0}, 0, 0, 0, 2), Catch::Contains("'quaternion'"));
    const std::array<double, 12> stretched{2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    CHECK_THROWS_WITH(from_matrix_3x4(stretched), Catch::Contains("'pose matrix'"));
    const camera_mount grounded{0.0, 10};
    CHECK_THROWS_WITH(grounded.extrinsics(), Catch::Contains("'camera_mount.height'"));
    const map_options no_memory{grid, 0.0};
    CHECK_THROWS_WITH(bev_map<>(no_memory), Catch::Contains("'decay'"));
    CHECK_THROWS_WITH(grid_spec::centred(10, 10, 0.0), Catch::Contains("'resolution'"));
    CHECK_THROWS_AS(read_nav2("/nonexistent/map.yaml"), vita::io_error);
}

TEST_CASE("pose files: TUM round trip, KITTI camera poses become robot poses, malformed lines are named", "[bev][trajectory]")
{
    const auto dir = std::filesystem::temp_directory_path() / "vita_bev_poses";
    std::filesystem::create_directories(dir);
    const rigid_transform robot = translation({1, 2, 0.5}) * axis_angle({0, 0, 1}, 0.5) * axis_angle({0, 1, 0}, 0.1);
    write_tum((dir / "tum.txt").string(), {{0.0, {}}, {0.2, robot}});
    const auto tum = read_tum((dir / "tum.txt").string());
    REQUIRE(tum.size() == 2);
    CHECK(tum[1].time == Approx(0.2));
    check_near(tum[1].pose({0.3, -0.2, 1}), robot({0.3, -0.2, 1}), 1e-7);

    // KITTI: camera i in camera 0's frame is E⁻¹ T_i E for a robot pose T_i (robot 0 at the origin).
    const rigid_transform e = camera_mount{1.1, 8}.extrinsics();
    const rigid_transform camera = inverse(e) * robot * e;
    std::ofstream(dir / "kitti.txt") << "1 0 0 0 0 1 0 0 0 0 1 0\n"
                                     << camera.rotation[0] << " " << camera.rotation[1] << " " << camera.rotation[2] << " "
                                     << camera.translation.x << " " << camera.rotation[3] << " " << camera.rotation[4] << " "
                                     << camera.rotation[5] << " " << camera.translation.y << " " << camera.rotation[6] << " "
                                     << camera.rotation[7] << " " << camera.rotation[8] << " " << camera.translation.z << "\n";
    const auto kitti = read_kitti((dir / "kitti.txt").string(), e);
    REQUIRE(kitti.size() == 2);
    check_near(kitti[0].pose({1, 2, 3}), {1, 2, 3}, 1e-9);
    check_near(kitti[1].pose({0.3, -0.2, 1}), robot({0.3, -0.2, 1}), 1e-5);

    std::ofstream(dir / "bad.txt") << "# comment\n0 1 2 3 0 0 0 1\n0.1 1 2 3 0 0 0\n";
    CHECK(vita::test::throws_exactly<vita::corrupt_file_error>([&] { read_tum((dir / "bad.txt").string()); }));
    CHECK_THROWS_WITH(read_tum((dir / "bad.txt").string()), Catch::Contains("line 3"));
    std::ofstream(dir / "scaled.txt") << "0 1 2 3 0 0 0 2\n";
    CHECK_THROWS_WITH(read_tum((dir / "scaled.txt").string()), Catch::Contains("line 1") && Catch::Contains("quaternion"));
    std::filesystem::remove_all(dir);
}

namespace {

// One element type per backend (the host core converts to float and double itself): the full
// backend x {float, double} product doubled this folder's compile time for no other code path.
using bev_makers = std::tuple<vita::test::eigen_maker<float>, vita::test::xtensor_maker<double>, vita::test::vector_maker<float>
#ifdef VITA_WITH_TORCH
                              ,
                              vita::test::torch_maker<double>
#endif
                              >;

}  // namespace

TEMPLATE_LIST_TEST_CASE("every backend's maps give the host's layers and the host's ground fit", "[bev][backends]", bev_makers)
{
    using T = typename TestType::scalar;
    level_scene scene;
    scene.size = 80, scene.f = 40;
    scene.box[0] = 2.0, scene.box[1] = 2.4, scene.box[2] = -0.3, scene.box[3] = 0.3, scene.box[4] = 0.4;
    scene.render();
    std::vector<float> c(scene.t.size());
    for (std::size_t i = 0; i < c.size(); ++i)
        c[i] = 0.2f + 0.4f * static_cast<float>(i % 3);
    const projection p{scene.intrinsics(), camera_mount{scene.height, 0}.extrinsics(), {}, 6.0};
    const grid_spec grid = grid_spec::centred(12, 12, 0.2);
    const auto maps = scene.maps();
    const layers host = rasterise(pixel_maps<float>{maps.depth, maps.traversability, {c.data(), 80, 80}}, p, grid);
    const auto as = [](const std::vector<float>& v) { return TestType::template make<2>(std::vector<T>(v.begin(), v.end()), {80, 80}); };
    const layers viaBackend = rasterise(as(scene.depth), as(scene.t), as(c), p, grid);
    CHECK(viaBackend.count == host.count);
    for (std::size_t k = 0; k < host.count.size(); ++k)
        if (host.known(k)) {
            CHECK(viaBackend.traversability[k] == Approx(host.traversability[k]).margin(1e-6));
            CHECK(viaBackend.confidence[k] == Approx(host.confidence[k]).margin(1e-6));
        }

    std::vector<T> relative(scene.depth.size()), mask(scene.depth.size());
    for (std::size_t i = 0; i < relative.size(); ++i) {
        const double z = scene.depth[i];
        relative[i] = static_cast<T>(z > 0 ? (1.0 / z - 0.1) / 0.3 : 5.0);
        mask[i] = static_cast<T>(z > 0 && scene.t[i] > 0);  // the ground: not the box
    }
    // 1e-5: the scene's depth is float, its ground's depth in the fit double
    const auto fit = fit_to_ground(TestType::template make<3>(relative, {1, 80, 80}), TestType::template make<3>(mask, {1, 80, 80}),
                                   scene.intrinsics(), p.camera_to_robot);
    CHECK(fit[0].scale == Approx(0.3).epsilon(1e-5));
    CHECK(fit[0].shift == Approx(0.1).epsilon(1e-5));
}
