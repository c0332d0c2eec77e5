// The per-image file work of `vita pseudo-labels`: a tiny generated folder in, files out that
// match the labeler's own results; images of the cv/ helpers round-trip.
#ifdef VITA_WITH_OPENCV
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <vita/cv/colormap.hpp>
#include <vita/cv/image_io.hpp>
#include <vita/cv/panel.hpp>
#include <vita/cv/pseudo_label_files.hpp>
#include <vita/geometry/pseudo_labels.hpp>
#include <vita/io/npy.hpp>

#include "scene.hpp"
#include "support/errors.hpp"
#include "support/png.hpp"

using namespace vita::geometry;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name)
{
    const fs::path dir = fs::temp_directory_path() / ("vita_test_" + name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

}  // namespace

TEST_CASE("8- and 16-bit images round-trip through write_image and read_image", "[geometry][cv][io]")
{
    const fs::path dir = fresh_dir("image_io");
    std::vector<std::uint16_t> deep(6 * 5);
    for (std::size_t i = 0; i < deep.size(); ++i)
        deep[i] = static_cast<std::uint16_t>(i * 2000);
    vita::cv::write_image((dir / "deep.png").string(), deep.data(), {6, 5, 1});
    const auto back = vita::cv::read_image<std::uint16_t>((dir / "deep.png").string());
    CHECK(back.extent.rows == 6);
    CHECK(back.extent.cols == 5);
    CHECK(back.values == deep);
    CHECK_THROWS_AS(vita::cv::read_image<std::uint8_t>((dir / "deep.png").string()), vita::io_error);
    CHECK_THROWS_WITH(vita::cv::read_image<std::uint8_t>((dir / "deep.png").string()),
                      Catch::Matchers::Contains("holds 16-bit unsigned values; expected 8-bit unsigned"));
    CHECK_THROWS_AS(vita::cv::read_image<std::uint8_t>((dir / "missing.png").string()), vita::io_error);
    std::ofstream(dir / "garbage.png") << "not a PNG";
    CHECK_THROWS_AS(vita::cv::read_image<std::uint8_t>((dir / "garbage.png").string()), vita::io_error);
    CHECK(vita::test::throws_exactly<vita::corrupt_file_error>(
        [&] { vita::cv::read_image<std::uint8_t>((dir / "garbage.png").string()); }));
    CHECK(vita::test::throws_exactly<vita::io_error>(
        [&] { vita::cv::read_image<std::uint8_t>((dir / "missing.png").string()); }));
    for (const auto& e : fs::directory_iterator(dir))
        CHECK(e.path().string().find(".part") == std::string::npos);
}

TEST_CASE("colorize maps the range through the colour map and blacks out invalid pixels", "[geometry][cv][colormap]")
{
    const std::vector<float> values{0.0f, 0.5f, 1.0f, NAN}, valid{1, 1, 0, 1};
    const auto bgr = vita::cv::colorize(values.data(), {1, 4, 1}, 0.0, 1.0, vita::cv::gray, valid.data());
    CHECK(bgr.extent.channels == 3);
    CHECK(bgr.values == std::vector<std::uint8_t>{0, 0, 0, 128, 128, 128, 0, 0, 0, 0, 0, 0});
    CHECK(vita::cv::turbo(0.0) != vita::cv::turbo(1.0));
    CHECK_THROWS_AS(vita::cv::colorize(values.data(), {1, 4, 1}, 1.0, 1.0), vita::argument_error);
    const auto panel = vita::cv::compose_panel({{"a", bgr}, {"b", {{2, 8, 1}, std::vector<std::uint8_t>(16, 255)}}}, 4, 10);
    CHECK(panel.extent.rows == 14);
    CHECK(panel.extent.cols == 16 + 4 + 16);
}

TEST_CASE("label_files writes the labeler's results and the tool's resume test sees them", "[geometry][cv][files]")
{
    const fs::path dir = fresh_dir("pseudo_label_files");
    vita::test::scene s;
    s.boxes.push_back({});
    const auto scene = vita::test::render(s);
    const auto depth = vita::test::as_kind<float>(scene.depth, false);
    vita::io::write_npy((dir / "000001.npy").string(), depth.values.data(), {depth.rows, depth.cols});
    // class ids: ground = 3, box = 7, sky = 0; only 3 is traversable
    std::vector<std::uint8_t> ids(scene.label.values.size());
    for (std::size_t i = 0; i < ids.size(); ++i)
        ids[i] = scene.label.values[i] == vita::test::surface::ground ? 3 : scene.label.values[i] == vita::test::surface::box ? 7 : 0;
    vita::cv::write_image((dir / "000001.png").string(), ids.data(), {depth.rows, depth.cols, 1});

    vita::cv::pseudo_label_job job{"000001", (dir / "000001.npy").string(), (dir / "000001.png").string(), "",
                                   (dir / "out").string()};
    fs::create_directories(job.out_dir);
    vita::cv::pseudo_label_file_options options;
    options.traversable_classes = std::vector<std::int64_t>{3};
    options.preview = true;
    const paper_pseudo_labeler labeler{depth_kind::depth};
    const auto outputs = vita::cv::pseudo_label_outputs(job, options);
    REQUIRE(outputs.size() == 4);
    for (const auto& p : outputs)
        CHECK_FALSE(fs::exists(p));

    const auto summary = vita::cv::label_files(labeler, job, options);
    const auto expected = labeler(depth.view(), scene.mask(vita::test::surface::ground).view());
    CHECK(summary.pixels == depth.rows * depth.cols);
    CHECK(summary.valid_pixels == expected.valid_pixels);
    for (const auto& p : outputs)
        CHECK(fs::is_regular_file(p));
    CHECK(vita::io::read_npy<float>(outputs[0]).values == expected.slope.values);
    CHECK(vita::io::read_npy<float>(outputs[1]).values == expected.elevation.values);
    const auto valid = vita::cv::read_image<std::uint8_t>(outputs[2]);
    for (std::size_t i = 0; i < valid.values.size(); ++i)
        REQUIRE(valid.values[i] == (expected.valid.values[i] != 0 ? 255 : 0));

    // 16-bit PNG risk maps hold round(risk · 65535)
    options.format = vita::cv::risk_format::png16;
    options.preview = false;
    vita::cv::label_files(labeler, job, options);
    const auto slope16 = vita::cv::read_image<std::uint16_t>(vita::cv::pseudo_label_outputs(job, options)[0]);
    for (std::size_t i = 0; i < slope16.values.size(); ++i)
        REQUIRE(std::abs(slope16.values[i] / 65535.0 - expected.slope.values[i]) <= 0.5 / 65535 + 1e-7);

    // 16-bit depth PNGs are scaled; a mask of another size fails with the shapes named
    std::vector<std::uint16_t> mm(depth.values.size());
    for (std::size_t i = 0; i < mm.size(); ++i)
        mm[i] = std::isfinite(depth.values[i]) ? static_cast<std::uint16_t>(std::lround(depth.values[i] * 1000)) : 0;
    vita::cv::write_image((dir / "mm.png").string(), mm.data(), {depth.rows, depth.cols, 1});
    const auto read_back = vita::cv::read_depth((dir / "mm.png").string(), 0.001);
    CHECK(read_back.values[static_cast<std::size_t>(90 * depth.cols + 10)] ==
          Approx(depth.values[static_cast<std::size_t>(90 * depth.cols + 10)]).margin(1e-3));
    std::vector<std::uint8_t> small(10 * 10, 1);
    vita::cv::write_image((dir / "small.png").string(), small.data(), {10, 10, 1});
    job.label_path = (dir / "small.png").string();
    CHECK_THROWS_AS(vita::cv::label_files(labeler, job, options), vita::shape_error);
    CHECK(vita::test::throws_exactly<vita::shape_mismatch_error>([&] { vita::cv::label_files(labeler, job, options); }));
    std::ofstream(dir / "broken.png") << "not a PNG";
    job.label_path = (dir / "broken.png").string();
    CHECK(vita::test::throws_exactly<vita::corrupt_file_error>([&] { vita::cv::label_files(labeler, job, options); }));
}
#endif

// Inputs of the fuzzing campaign (docs/fuzzing.md, "Findings"): OpenCV allocates the image its header declares
// before it decodes a byte, and throws cv::Exception past its own pixel limit.
TEST_CASE("an image whose header declares more pixels than its bytes hold is refused before decoding",
          "[geometry][cv][io][errors]")
{
    const auto dir = fresh_dir("oversized_png");
    const auto path = (dir / "big.png").string();
    const auto write = [&](const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; };
    // 30000 x 30000 grey pixels in a 67-byte file: OpenCV allocated 900 MB before failing.
    write(vita::test::png_declaring(30000, 30000, 8, 0, std::string(10, '\0')));
    CHECK_THROWS_MATCHES(vita::cv::read_image<std::uint8_t>(path), vita::io_error,
                         Catch::Matchers::Message("vita: cannot read image '" + path + "': its header declares 30000 x "
                                                  "30000 pixels (900030000 bytes of image data) but a PNG of 67 bytes "
                                                  "holds at most 1032 times its size"));
    CHECK_THROWS_AS(vita::cv::read_traversable(path, std::nullopt), vita::io_error);
    CHECK_THROWS_WITH(vita::cv::read_depth(path, 0.001), Catch::Matchers::Contains("its header declares 30000 x 30000"));
    CHECK_THROWS_AS(vita::cv::read_image<std::uint16_t>(path), vita::io_error);
    CHECK_THROWS_WITH(vita::cv::read_image<std::uint16_t>(path), Catch::Matchers::Contains("holds at most 1032 times its size"));
    // The largest header a PNG can declare (2^32 - 1 squared, 16-bit RGBA): more bytes of image data
    // than 64 bits count, which the size check once converted to an integer (undefined behaviour,
    // found by fuzz_image).
    write(vita::test::png_declaring(4294967295u, 4294967295u, 16, 6, std::string(10, '\0')));
    CHECK_THROWS_AS(vita::cv::read_image<std::uint8_t>(path), vita::corrupt_file_error);
    CHECK_THROWS_WITH(vita::cv::read_image<std::uint8_t>(path),
                      Catch::Matchers::Contains("its header declares 4294967295 x 4294967295 pixels (") &&
                          Catch::Matchers::Contains(" bytes of image data)"));
    // Just over OpenCV's 2^30-pixel limit in a file large enough to hold it (1 MB): cv::imread
    // threw cv::Exception, which is not a vita error.
    write(vita::test::png_declaring(32768, 32769, 8, 0, std::string(1100000, '\0')));
    CHECK_THROWS_AS(vita::cv::read_image<std::uint8_t>(path), vita::io_error);
    CHECK_THROWS_WITH(vita::cv::read_image<std::uint8_t>(path),
                      Catch::Matchers::Contains("cannot read image '" + path + "'") &&
                          Catch::Matchers::Contains("CV_IO_MAX_IMAGE_PIXELS"));
    CHECK_THROWS_AS(vita::cv::read_traversable(path, std::nullopt), vita::io_error);
    // A PNG whose size its bytes can hold is decoded as before.
    const ::cv::Mat grey(300, 200, CV_8UC1, ::cv::Scalar(7));
    REQUIRE(::cv::imwrite(path, grey));
    CHECK(vita::cv::read_image<std::uint8_t>(path).extent.rows == 300);
    fs::remove_all(dir);
}
