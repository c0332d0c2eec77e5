// The synth-split and plain-folder readers, and validate: samples found, labels pixel for
// pixel, and every kind of broken tree failing with an error that names the file.
#ifdef VITA_WITH_OPENCV
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>

#include <vita/data/dataset.hpp>
#include <vita/data/folder.hpp>
#include <vita/data/read.hpp>
#include <vita/data/synth_split.hpp>

#include "fixtures.hpp"
#include "support/errors.hpp"
#include "support/png.hpp"

namespace fs = std::filesystem;
using namespace vita::data;
using Catch::Matchers::Contains;

TEST_CASE("open_synth_split reads a rendered synth dataset: ids, images, both labels and the teacher depth", "[dataset][synth]")
{
    const auto root = vita::test::fresh_dir("synth_reader");
    const auto rendered = vita::test::render_synth(root, 10, 24);
    std::vector<std::string> names;
    for (const auto& [name, samples] : rendered)
        names.push_back(name);
    CHECK(synth_splits(root) == names);  // manifest order: train, val, test, test-<biome>...
    REQUIRE(names.front() == "train");

    const auto& truth = rendered.front().second;
    const auto train = open_synth_split(root, "train");
    const auto eval = open_synth_split(root, "train", synth_label::eval);
    CHECK(train->name() == "train");
    REQUIRE(train->size() == truth.size());
    REQUIRE(train->depth_kind() == vita::geometry::depth_kind::inverse_depth);
    validate(*train, /*need_depth=*/true);
    for (std::size_t i = 0; i < truth.size(); ++i) {
        const auto& t = truth[i];
        const sample s = train->load(i);
        const sample e = eval->load(i);
        CHECK(s.id == "train/" + t.record.ticket.id());
        REQUIRE(s.image.type() == CV_8UC3);
        REQUIRE(s.label.type() == CV_8UC1);
        REQUIRE(s.depth.type() == CV_32FC1);
        const auto& picked = t.annotators[t.record.picked_annotator];
        bool rgb_ok = true, label_ok = true, eval_ok = true, depth_ok = true;
        for (int r = 0; r < 24; ++r)
            for (int c = 0; c < 24; ++c) {
                const std::size_t k = static_cast<std::size_t>(r) * 24 + c;
                const auto px = s.image.at<cv::Vec3b>(r, c);
                rgb_ok &= px[0] == t.truth.rgb[3 * k] && px[1] == t.truth.rgb[3 * k + 1] && px[2] == t.truth.rgb[3 * k + 2];
                label_ok &= s.label.at<std::uint8_t>(r, c) == picked[k];
                eval_ok &= e.label.at<std::uint8_t>(r, c) == t.evaluation[k];
                const float d = s.depth.at<float>(r, c), want = t.teacher.inverse_depth[k];
                depth_ok &= (std::isnan(d) && std::isnan(want)) || d == want;
            }
        CHECK(rgb_ok);
        CHECK(label_ok);
        CHECK(eval_ok);
        CHECK(depth_ok);
    }
    CHECK_THROWS_WITH(open_synth_split(root, "nope"), Contains("no split 'nope'") && Contains("train"));
    CHECK_THROWS_WITH(synth_splits(root / "train"), Contains("manifest.json"));
}

namespace {

/// root/images, root/labels (0/255), root/depth (16-bit PNG): n samples of 6 x 5.
fs::path make_folder(const std::string& name, int n)
{
    const auto root = vita::test::fresh_dir(name);
    for (int i = 0; i < n; ++i) {
        const std::string stem = "img" + std::to_string(i);
        vita::test::write_png(root / "images" / (stem + ".png"), vita::test::colourful(6, 5, i));
        vita::test::write_png(root / "labels" / (stem + ".png"), vita::test::gray(6, 5, [&](int r, int c) { return (r + c + i) % 3 ? 255 : 0; }));
        cv::Mat depth(6, 5, CV_16UC1);
        for (int r = 0; r < 6; ++r)
            for (int c = 0; c < 5; ++c)
                depth.at<std::uint16_t>(r, c) = static_cast<std::uint16_t>(r == 0 && c == 0 ? 0 : 1000 + 10 * r + c);
        vita::test::write_png(root / "depth" / (stem + ".png"), depth);
    }
    return root;
}

folder_options binary_depth()
{
    folder_options o{label_encoding::binary_0_255()};
    o.depth_kind = vita::geometry::depth_kind::depth;
    o.depth_scale = 0.001;
    return o;
}

}  // namespace

TEST_CASE("open_folder pairs images, labels and 16-bit depth by stem", "[dataset][folder]")
{
    const auto root = make_folder("folder_reader", 3);
    const auto d = open_folder(root, binary_depth());
    CHECK(d->name() == "vita_test_data_folder_reader");
    REQUIRE(d->size() == 3);
    validate(*d, true);
    const sample s = d->load(1);
    CHECK(s.id == "img1");
    const cv::Mat bgr = vita::test::colourful(6, 5, 1);
    CHECK(s.image.at<cv::Vec3b>(2, 3)[0] == bgr.at<cv::Vec3b>(2, 3)[2]);  // RGB order
    CHECK(s.image.at<cv::Vec3b>(2, 3)[2] == bgr.at<cv::Vec3b>(2, 3)[0]);
    for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 5; ++c)
            CHECK(s.label.at<std::uint8_t>(r, c) == ((r + c + 1) % 3 ? 1 : 0));
    CHECK(std::isnan(s.depth.at<float>(0, 0)));  // 0 = missing
    CHECK(s.depth.at<float>(3, 4) == Approx(1.034f));
    auto named = binary_depth();
    named.name = "my-domain";
    CHECK(open_folder(root, named)->name() == "my-domain");
}

TEST_CASE("Broken trees fail up front with an error naming the file", "[dataset][folder][validate]")
{
    SECTION("an image without its label")
    {
        const auto root = make_folder("broken_partner", 2);
        fs::remove(root / "labels" / "img1.png");
        CHECK_THROWS_WITH(open_folder(root, binary_depth()), Contains("img1.png' has no label partner"));
    }
    SECTION("a label without its image")
    {
        const auto root = make_folder("broken_orphan", 2);
        fs::remove(root / "images" / "img0.png");
        CHECK_THROWS_WITH(open_folder(root, binary_depth()), Contains("labels/img0.png' has no image"));
    }
    SECTION("a label value the encoding does not map")
    {
        const auto root = make_folder("broken_value", 2);
        vita::test::write_png(root / "labels" / "img1.png", vita::test::gray(6, 5, [](int r, int) { return r == 4 ? 1 : 0; }));
        const auto d = open_folder(root, binary_depth());
        CHECK_THROWS_AS(validate(*d, false), vita::argument_error);
        CHECK_THROWS_WITH(validate(*d, false), Contains("labels/img1.png' has value 1 at (row 4, column 0)"));
    }
    SECTION("a corrupt image")
    {
        const auto root = make_folder("broken_image", 2);
        vita::test::write_text(root / "images" / "img1.png", "\x89PNG garbage, not an image");
        const auto d = open_folder(root, binary_depth());
        CHECK(vita::test::throws_exactly<vita::corrupt_file_error>([&] { validate(*d, false); }));
        CHECK_THROWS_WITH(validate(*d, false), Contains("cannot read image") && Contains("images/img1.png"));
    }
    SECTION("a label of another size")
    {
        const auto root = make_folder("broken_size", 2);
        vita::test::write_png(root / "labels" / "img0.png", vita::test::gray(5, 5, [](int, int) { return 0; }));
        const auto d = open_folder(root, binary_depth());
        CHECK_THROWS_WITH(validate(*d, false), Contains("labels/img0.png' is 5 x 5") && Contains("images/img0.png' is 6 x 5"));
    }
    SECTION("an empty split")
    {
        const auto root = vita::test::fresh_dir("broken_empty");
        fs::create_directories(root / "images");
        fs::create_directories(root / "labels");
        folder_options o{label_encoding::binary_0_1()};
        o.name = "empty-domain";
        const auto d = open_folder(root, o);
        CHECK_THROWS_WITH(validate(*d, false), Contains("dataset 'empty-domain' has no samples"));
    }
    SECTION("need_depth without depth")
    {
        const auto root = make_folder("broken_no_depth", 2);
        fs::remove_all(root / "depth");
        const auto d = open_folder(root, binary_depth());
        validate(*d, false);
        CHECK_THROWS_WITH(validate(*d, true), Contains("has no teacher depth"));
    }
    SECTION("a depth map missing for one image of a synth split")
    {
        const auto root = vita::test::fresh_dir("broken_synth_depth");
        vita::test::render_synth(root, 4, 16);
        const auto first = open_synth_split(root, "train")->files(0);
        fs::remove(first.depth);
        const auto d = open_synth_split(root, "train");
        CHECK_THROWS_WITH(validate(*d, true), Contains(first.image.string() + "' of dataset 'train' has no depth map"));
        validate(*d, false);
    }
    SECTION("depth files without a depth kind")
    {
        const auto root = make_folder("broken_kind", 1);
        CHECK_THROWS_WITH(open_folder(root, folder_options{label_encoding::binary_0_255()}), Contains("depth_kind is not set"));
    }
    SECTION("a missing images folder")
    {
        CHECK_THROWS_WITH(open_folder(vita::test::fresh_dir("broken_nothing"), binary_depth()),
                          Contains("images folder") && Contains("does not exist"));
    }
}

TEST_CASE("A sample's corrupt file is a corrupt_file_error and a vanished one an io_error, naming the file",
          "[dataset][folder][read][errors]")
{
    const auto truncate_to_half = [](const fs::path& file) {
        std::ifstream in(file, std::ios::binary);
        const std::string bytes{std::istreambuf_iterator<char>(in), {}};
        in.close();
        vita::test::write_text(file, bytes.substr(0, bytes.size() / 2));
    };
    const auto load_1 = [](const fs::path& root) { return [d = open_folder(root, binary_depth())] { (void)d->load(1); }; };
    SECTION("a truncated PNG image")
    {
        const auto root = make_folder("corrupt_image", 2);
        truncate_to_half(root / "images" / "img1.png");
        const auto load = load_1(root);
        CHECK(vita::test::throws_exactly<vita::corrupt_file_error>(load));
        CHECK_THROWS_WITH(load(), "vita: cannot read image '" + (root / "images" / "img1.png").string() +
                                      "' (not an image format OpenCV decodes, or corrupt)");
    }
    SECTION("a truncated PNG label")
    {
        const auto root = make_folder("corrupt_label", 2);
        truncate_to_half(root / "labels" / "img1.png");
        const auto load = load_1(root);
        CHECK(vita::test::throws_exactly<vita::corrupt_file_error>(load));
        CHECK_THROWS_WITH(load(), Contains("cannot read label '" + (root / "labels" / "img1.png").string() + "'"));
    }
    SECTION("a corrupt .npy depth map")
    {
        const auto root = make_folder("corrupt_npy", 2);
        fs::remove(root / "depth" / "img1.png");
        vita::test::write_text(root / "depth" / "img1.npy", "not a numpy file");
        const auto load = load_1(root);
        REQUIRE_THROWS_AS(load(), vita::corrupt_file_error);
        CHECK(vita::test::throws_exactly<vita::corrupt_file_error>(load));
        CHECK_THROWS_WITH(load(), "vita: '" + (root / "depth" / "img1.npy").string() + "' is not a .npy file (bad magic)");
    }
    SECTION("a truncated .npy depth map")
    {
        const auto root = make_folder("truncated_npy", 2);
        fs::remove(root / "depth" / "img1.png");
        vita::test::write_npy(root / "depth" / "img1.npy", cv::Mat(6, 5, CV_32FC1, cv::Scalar(2.0f)));
        truncate_to_half(root / "depth" / "img1.npy");
        const auto load = load_1(root);
        CHECK(vita::test::throws_exactly<vita::corrupt_file_error>(load));
        CHECK_THROWS_WITH(load(), Contains((root / "depth" / "img1.npy").string() + "' is truncated"));
    }
    SECTION("a partner file removed after the dataset was opened")
    {
        const auto root = make_folder("vanished_partner", 2);
        const auto load = load_1(root);
        fs::remove(root / "labels" / "img1.png");
        REQUIRE_THROWS_AS(load(), vita::io_error);
        CHECK(vita::test::throws_exactly<vita::io_error>(load));
        CHECK_THROWS_WITH(load(), "vita: cannot open label '" + (root / "labels" / "img1.png").string() + "': no such file");
    }
    SECTION("a depth map removed after the dataset was opened")
    {
        const auto root = make_folder("vanished_depth", 2);
        const auto load = load_1(root);
        fs::remove(root / "depth" / "img1.png");
        CHECK(vita::test::throws_exactly<vita::io_error>(load));
        CHECK_THROWS_WITH(load(), Contains("cannot open depth map '" + (root / "depth" / "img1.png").string() + "'"));
    }
    SECTION("a label that decodes but has 3 channels stays an argument_error")
    {
        const auto root = make_folder("colour_label", 2);
        vita::test::write_png(root / "labels" / "img1.png", vita::test::colourful(6, 5));
        const auto load = load_1(root);
        CHECK(vita::test::throws_exactly<vita::argument_error>(load));
        CHECK_THROWS_WITH(load(), Contains((root / "labels" / "img1.png").string() + "' has 3 channels"));
    }
}

// Inputs of the fuzzing campaign (docs/fuzzing.md, "Findings"): see tests/geometry/test_pseudo_label_files.cpp.
TEST_CASE("read_rgb, read_raw_label and read_depth refuse a PNG that declares more pixels than it holds",
          "[dataset][read][errors]")
{
    const auto path = (std::filesystem::temp_directory_path() / "vita_test_readers_big.png").string();
    std::ofstream(path, std::ios::binary) << vita::test::png_declaring(30000, 30000, 16, 0, std::string(10, '\0'));
    CHECK_THROWS_MATCHES(vita::data::read_raw_label(path), vita::corrupt_file_error,
                         Catch::Matchers::Message("vita: cannot read label '" + path + "': its header declares 30000 "
                                                  "x 30000 pixels (1800030000 bytes of image data) but a PNG of 67 "
                                                  "bytes holds at most 1032 times its size"));
    CHECK(vita::test::throws_exactly<vita::corrupt_file_error>([&] { vita::data::read_rgb(path); }));
    CHECK(vita::test::throws_exactly<vita::corrupt_file_error>([&] { vita::data::read_depth(path, 0.001); }));
    CHECK_THROWS_WITH(vita::data::read_depth(path, 0.001), Catch::Matchers::Contains("cannot read depth map '" + path));
    std::filesystem::remove(path);
}

// docs/fuzzing.md #16: OpenCV chooses its decoder from the bytes; its DICOM decoder (GDCM) aborted
// the process on a malformed file, so only the signatures of the formats vita reads reach OpenCV.
TEST_CASE("the readers hand OpenCV only PNG, JPEG, TIFF, BMP, WebP and PNM files, by their first bytes",
          "[dataset][read][errors]")
{
    const auto dir = std::filesystem::temp_directory_path();
    const auto dicom = (dir / "vita_test_readers_dicom.png").string();
    std::string bytes(128, '\0');
    bytes += "DICM";
    bytes += std::string(16, '\x01');
    std::ofstream(dicom, std::ios::binary) << bytes;
    for (const auto& read : {std::function<void()>([&] { vita::data::read_rgb(dicom); }),
                             std::function<void()>([&] { vita::data::read_raw_label(dicom); }),
                             std::function<void()>([&] { vita::data::read_depth(dicom, 0.001); })}) {
        CHECK(vita::test::throws_exactly<vita::corrupt_file_error>(read));
        CHECK_THROWS_WITH(read(), Contains("'" + dicom + "': not a PNG, JPEG, TIFF, BMP, WebP or PNM file"));
    }
    // a BMP and a binary PGM are read as PNGs are
    for (const char* ext : {".bmp", ".pgm", ".jpg", ".tiff"}) {
        CAPTURE(ext);
        const auto path = (dir / (std::string("vita_test_readers_format") + ext)).string();
        cv::Mat grey(4, 6, CV_8UC1, cv::Scalar(7));
        REQUIRE(cv::imwrite(path, grey));
        const auto label = vita::data::read_raw_label(path);
        CHECK(label.rows == 4);
        CHECK(label.cols == 6);
        std::filesystem::remove(path);
    }
    std::filesystem::remove(dicom);
}
#endif
