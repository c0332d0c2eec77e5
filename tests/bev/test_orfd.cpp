// A real frame: ORFD's LiDAR-densified depth (tests/data/orfd/README.md: provenance, licence) with
// its calibrated intrinsics. The road ahead back-projects onto a plane at the height of a
// roof-mounted camera, and, mounted at that fitted height and pitch, it fills the grid ahead.
#ifdef VITA_WITH_OPENCV
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <vita/bev/rasterise.hpp>
#include <vita/cv/image_io.hpp>
#include <vita/geometry/plane_fit.hpp>

namespace {

/// cam_K's fx, fy, cx, cy from an ORFD calibration file.
vita::geometry::pinhole orfd_intrinsics(const std::string& path)
{
    std::ifstream f(path);
    std::string line;
    while (std::getline(f, line) && line.rfind("cam_K:", 0) != 0) {
    }
    std::istringstream in(line.substr(6));
    double k[9];
    for (double& v : k)
        in >> v;
    REQUIRE(in);
    return {k[0], k[4], k[2], k[5]};
}

}  // namespace

TEST_CASE("an ORFD frame's road back-projects onto a plane below a roof camera and fills the grid ahead", "[bev][orfd]")
{
    const std::string dir = std::string(VITA_TEST_DATA_DIR) + "/orfd/";
    const auto full = orfd_intrinsics(dir + "calib_1623721492191.txt");
    const vita::geometry::pinhole k{full.fx / 4, full.fy / 4, full.cx / 4, full.cy / 4};  // the stride-4 fixture
    const auto png = vita::cv::read_image<std::uint16_t>(dir + "dense_depth_1623721492191_stride4.png");
    const std::int64_t rows = png.extent.rows, cols = png.extent.cols;
    REQUIRE(rows == 180);
    REQUIRE(cols == 320);
    std::vector<float> depth(png.values.size());
    for (std::size_t i = 0; i < depth.size(); ++i)
        depth[i] = static_cast<float>(png.values[i] / 256.0);  // ORFD: metres × 256, 0 = none

    // The road: the lower third of the image, its central half.
    const auto ray = k.bind(rows, cols);
    std::vector<vita::geometry::vec3> road;
    for (std::int64_t r = 120; r < rows; ++r)
        for (std::int64_t c = 80; c < 240; ++c)
            if (const float z = depth[static_cast<std::size_t>(r * cols + c)]; z > 0)
                road.push_back(ray.at_depth(static_cast<double>(r), static_cast<double>(c), z));
    REQUIRE(road.size() > 5000);
    const auto fitted = vita::geometry::least_squares{}([&](const auto& visit) {
        for (const auto& p : road)
            visit(p);
    });
    REQUIRE(fitted);
    const auto plane = k.orient(*fitted);  // normal towards the camera: up
    double sq = 0;
    for (const auto& p : road)
        sq += plane.signed_distance(p) * plane.signed_distance(p);
    const double height = -plane.offset, rms = std::sqrt(sq / static_cast<double>(road.size()));
    const double pitch_deg = std::atan2(-plane.normal.z, -plane.normal.y) * 180.0 / M_PI;
    INFO("camera height " << height << " m, pitch " << pitch_deg << " deg, roll component " << plane.normal.x << ", rms " << rms << " m");
    CHECK(height > 1.5);
    CHECK(height < 2.5);
    CHECK(rms < 0.1);  // a flat road, LiDAR-densified
    CHECK(pitch_deg > 2.0);
    CHECK(pitch_deg < 15.0);
    CHECK(std::abs(plane.normal.x) < 0.1);

    // Mounted at the fitted height and pitch, T = 1 everywhere: the road 7-12 m ahead is all known.
    const std::vector<float> t(depth.size(), 1.0f);
    const vita::bev::pixel_maps<float> px{{depth.data(), rows, cols}, {t.data(), rows, cols}};
    const auto grid = vita::bev::grid_spec::centred(30, 30, 0.25);
    const vita::bev::camera_mount mount{height, pitch_deg};
    const auto map = vita::bev::rasterise(px, {k, mount.extrinsics(), {}, 20.0}, grid);
    std::size_t band = 0, known = 0;
    for (double x = 7.125; x < 12; x += 0.25)
        for (double y = -1.375; y < 1.5; y += 0.25) {
            ++band;
            known += map.known(static_cast<std::size_t>(grid.index_of(x, y)));
        }
    CHECK(band == 240);
    CHECK(known == band);
    CHECK(!map.known(static_cast<std::size_t>(grid.index_of(-3.0, 0.0))));  // behind the vehicle
    CHECK(!map.known(static_cast<std::size_t>(grid.index_of(2.0, 0.0))));   // below the bonnet: out of view
}
#endif
