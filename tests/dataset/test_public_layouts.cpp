// Readers of the published layouts (GOOSE 2D, Cityscapes, ACDC, ORFD) on tiny fixture trees
// built here in exactly those layouts: samples found, labels pixel for pixel, broken trees
// failing with errors that name the file.
#ifdef VITA_WITH_OPENCV
#include <catch2/catch.hpp>

#include <cmath>

#include <vita/data/acdc.hpp>
#include <vita/data/cityscapes.hpp>
#include <vita/data/goose.hpp>
#include <vita/data/orfd.hpp>

#include "fixtures.hpp"

namespace fs = std::filesystem;
using namespace vita::data;
using Catch::Matchers::Contains;

namespace {

const fs::path goose_remap = fs::path(VITA_TEST_DATA_DIR) / ".." / ".." / "data" / "remaps" / "goose_traversable.json";

/// A 4 x 5 label whose columns hold `ids` (one id per column, 5 columns).
cv::Mat columns(const std::vector<int>& ids)
{
    return vita::test::gray(4, 5, [&](int, int c) { return ids[static_cast<std::size_t>(c)]; });
}

void check_columns(const cv::Mat& label, const std::vector<int>& want)
{
    REQUIRE(label.rows == 4);
    REQUIRE(label.cols == 5);
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 5; ++c)
            CHECK(static_cast<int>(label.at<std::uint8_t>(r, c)) == want[static_cast<std::size_t>(c)]);
}

fs::path make_goose()
{
    const auto root = vita::test::fresh_dir("goose");
    vita::test::write_text(root / "goose_label_mapping.csv",
                           "class_name,label_key,has_instance,hex\nundefined,0,0,#000000\ntree_trunk,28,1,#ffaa92\n"
                           "asphalt,23,0,#ff2f80\nlow_grass,50,0,#0cbd66\nsky,53,0,#b77b68\n");
    for (const std::string scenario : {"2022-07-22_flight", "2023-01-20_aying"})
        for (int k = 0; k < 2; ++k) {
            const std::string prefix = scenario + "__000" + std::to_string(k) + "_16581";
            const auto img = root / "images" / "train" / scenario / (prefix + "_windshield_vis.png");
            const auto lbl = root / "labels" / "train" / scenario;
            vita::test::write_png(img, vita::test::colourful(4, 5, k));
            vita::test::write_png(lbl / (prefix + "_labelids.png"), columns({0, 28, 23, 50, 53}));
            vita::test::write_png(lbl / (prefix + "_color.png"), vita::test::colourful(4, 5));
            vita::test::write_png(lbl / (prefix + "_instanceids.png"), columns({0, 1, 0, 0, 0}));
        }
    return root;
}

}  // namespace

TEST_CASE("open_goose pairs images with their labelids and remaps classes by name with the shipped remap",
          "[dataset][goose]")
{
    const auto root = make_goose();
    const auto d = open_goose(root, "train", goose_remap);
    CHECK(d->name() == "goose-train");
    REQUIRE(d->size() == 4);
    CHECK(d->files(0).id == "train/2022-07-22_flight/2022-07-22_flight__0000_16581_windshield_vis");
    CHECK(d->files(0).label.filename() == "2022-07-22_flight__0000_16581_labelids.png");
    CHECK_FALSE(d->depth_kind());
    validate(*d, false);
    // undefined → ignore, tree_trunk → 0, asphalt (road) → 1, low_grass (drivable vegetation) → 1, sky → 0
    check_columns(d->load(3).label, {255, 0, 1, 1, 0});
    CHECK(d->encoding().value_of(23) == std::uint8_t{1});
}

TEST_CASE("Broken GOOSE trees name the file", "[dataset][goose]")
{
    const auto root = make_goose();
    SECTION("a class the remap does not decide")
    {
        std::ofstream(root / "goose_label_mapping.csv", std::ios::app) << "hover_board,70,0,#123456\n";
        CHECK_THROWS_WITH(open_goose(root, "train", goose_remap),
                          Contains("does not decide the class 'hover_board' (id 70)") && Contains("goose_traversable.json"));
        CHECK(open_goose(root, "train", goose_remap, std::uint8_t{0})->size() == 4);  // with a declared default
    }
    SECTION("a label id outside the class table")
    {
        const auto label = root / "labels" / "train" / "2023-01-20_aying" / "2023-01-20_aying__0001_16581_labelids.png";
        vita::test::write_png(label, columns({0, 28, 23, 50, 61}));
        CHECK_THROWS_WITH(validate(*open_goose(root, "train", goose_remap), false),
                          Contains(label.string() + "' has value 61 at (row 0, column 4)"));
    }
    SECTION("a missing label")
    {
        fs::remove(root / "labels" / "train" / "2022-07-22_flight" / "2022-07-22_flight__0001_16581_labelids.png");
        CHECK_THROWS_WITH(open_goose(root, "train", goose_remap),
                          Contains("2022-07-22_flight__0001_16581_windshield_vis.png' has no label partner"));
    }
    SECTION("a missing class table or split")
    {
        CHECK_THROWS_WITH(open_goose(root, "val", goose_remap), Contains("images/val' does not exist"));
        fs::remove(root / "goose_label_mapping.csv");
        CHECK_THROWS_WITH(open_goose(root, "train", goose_remap), Contains("goose_label_mapping.csv"));
    }
    SECTION("a class table without the label_key column")
    {
        vita::test::write_text(root / "goose_label_mapping.csv", "class_name,id\nundefined,0\n");
        CHECK_THROWS_WITH(open_goose(root, "train", goose_remap), Contains("has no column 'label_key'"));
    }
}

TEST_CASE("open_cityscapes reads leftImg8bit with gtFine labelIds: road positive, void ignored", "[dataset][cityscapes]")
{
    const auto root = vita::test::fresh_dir("cityscapes");
    for (const std::string city : {"frankfurt", "lindau"}) {
        const std::string stem = city + "_000000_000019";
        vita::test::write_png(root / "leftImg8bit" / "val" / city / (stem + "_leftImg8bit.png"), vita::test::colourful(4, 5));
        vita::test::write_png(root / "gtFine" / "val" / city / (stem + "_gtFine_labelIds.png"), columns({7, 0, 26, 6, 8}));
        vita::test::write_png(root / "gtFine" / "val" / city / (stem + "_gtFine_color.png"), vita::test::colourful(4, 5));
    }
    const auto d = open_cityscapes(root, "val");
    CHECK(d->name() == "cityscapes-val");
    REQUIRE(d->size() == 2);
    CHECK(d->files(1).id == "val/lindau/lindau_000000_000019");
    validate(*d, false);
    // road 7 → 1, unlabeled 0 → 255, car 26 → 0, ground 6 (void) → 255, sidewalk 8 → 0
    check_columns(d->load(0).label, {1, 255, 0, 255, 0});
    fs::remove(root / "gtFine" / "val" / "lindau" / "lindau_000000_000019_gtFine_labelIds.png");
    CHECK_THROWS_WITH(open_cityscapes(root, "val"), Contains("lindau_000000_000019_leftImg8bit.png' has no label partner") &&
                                                        Contains("lindau_000000_000019_gtFine_labelIds.png"));
}

TEST_CASE("open_acdc reads one condition with Cityscapes labelIds", "[dataset][acdc]")
{
    const auto root = vita::test::fresh_dir("acdc");
    const std::string stem = "GOPR0351_frame_000159";
    vita::test::write_png(root / "rgb_anon" / "night" / "val" / "GOPR0351" / (stem + "_rgb_anon.png"), vita::test::colourful(4, 5));
    vita::test::write_png(root / "gt" / "night" / "val" / "GOPR0351" / (stem + "_gt_labelIds.png"), columns({7, 7, 23, 1, 11}));
    vita::test::write_png(root / "gt" / "night" / "val" / "GOPR0351" / (stem + "_gt_invIds.png"), columns({0, 0, 0, 0, 0}));
    const auto d = open_acdc(root, "night", "val");
    CHECK(d->name() == "acdc-night-val");
    REQUIRE(d->size() == 1);
    CHECK(d->files(0).id == "night/val/GOPR0351/GOPR0351_frame_000159");
    check_columns(d->load(0).label, {1, 1, 0, 255, 0});
    CHECK_THROWS_WITH(open_acdc(root, "sandstorm", "val"), Contains("no condition 'sandstorm'"));
    CHECK_THROWS_WITH(open_acdc(root, "fog", "val"), Contains("rgb_anon/fog/val' does not exist"));
    vita::test::write_png(root / "gt" / "night" / "val" / "GOPR0351" / (stem + "_gt_labelIds.png"), columns({7, 7, 40, 1, 11}));
    CHECK_THROWS_WITH(validate(*open_acdc(root, "night", "val"), false), Contains("has value 40"));
}

TEST_CASE("open_orfd reads image_data, the colour gt_image masks and dense depth", "[dataset][orfd]")
{
    const auto root = vita::test::fresh_dir("orfd");
    for (const std::string seq : {"y0609_1923", "y0613_1242"}) {
        const auto dir = root / "testing" / seq;
        vita::test::write_png(dir / "image_data" / "1623170982893.png", vita::test::colourful(4, 5));
        // traversable where blue > 200 (BGR): white and blue pass, black and red do not
        cv::Mat gt(4, 5, CV_8UC3, cv::Scalar(0, 0, 0));
        gt.col(0).setTo(cv::Scalar(255, 255, 255));
        gt.col(1).setTo(cv::Scalar(201, 0, 0));
        gt.col(2).setTo(cv::Scalar(200, 0, 0));
        gt.col(3).setTo(cv::Scalar(0, 0, 255));
        vita::test::write_png(dir / "gt_image" / "1623170982893_fillcolor.png", gt);
        cv::Mat depth(4, 5, CV_16UC1, cv::Scalar(512));
        depth.at<std::uint16_t>(1, 1) = 0;
        vita::test::write_png(dir / "dense_depth" / "1623170982893.png", depth);
    }
    const auto d = open_orfd(root, "testing");
    CHECK(d->name() == "orfd-testing");
    REQUIRE(d->size() == 2);
    CHECK(d->files(1).id == "testing/y0613_1242/1623170982893");
    REQUIRE(d->depth_kind() == vita::geometry::depth_kind::depth);
    validate(*d, true);
    const sample s = d->load(0);
    check_columns(s.label, {1, 1, 0, 0, 0});
    CHECK(s.depth.at<float>(0, 0) == 2.0f);  // 512 / 256
    CHECK(std::isnan(s.depth.at<float>(1, 1)));

    fs::remove(root / "testing" / "y0609_1923" / "dense_depth" / "1623170982893.png");
    const auto partial = open_orfd(root, "testing");
    validate(*partial, false);
    CHECK_THROWS_WITH(validate(*partial, true), Contains("y0609_1923/image_data/1623170982893.png' of dataset 'orfd-testing' has no depth"));
    fs::remove(root / "testing" / "y0613_1242" / "gt_image" / "1623170982893_fillcolor.png");
    CHECK_THROWS_WITH(open_orfd(root, "testing"), Contains("has no label partner") && Contains("1623170982893_fillcolor.png"));
    CHECK_THROWS_WITH(open_orfd(root, "training"), Contains("training' does not exist"));
}
#endif
