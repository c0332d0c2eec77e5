// Label encodings: raw label pixels to {0, 1, 255}, always explicit, errors naming the file.
#ifdef VITA_WITH_OPENCV
#include <catch2/catch.hpp>

#include <vita/data/label_encoding.hpp>

#include "fixtures.hpp"

using vita::data::label_encoding;
using Catch::Matchers::Contains;

TEST_CASE("binary_0_255 maps 0 to 0 and 255 to 1 and rejects anything else, naming the file", "[dataset][label_encoding]")
{
    const auto enc = label_encoding::binary_0_255();
    const cv::Mat raw = vita::test::gray(2, 3, [](int r, int c) { return (r + c) % 2 ? 255 : 0; });
    const cv::Mat out = enc.apply(raw, "a.png");
    REQUIRE(out.type() == CV_8UC1);
    for (int r = 0; r < 2; ++r)
        for (int c = 0; c < 3; ++c)
            CHECK(out.at<std::uint8_t>(r, c) == (r + c) % 2);
    cv::Mat bad = raw.clone();
    bad.at<std::uint8_t>(1, 2) = 1;  // a 0/1 label read as 0/255
    CHECK_THROWS_AS(enc.apply(bad, "labels/x.png"), vita::argument_error);
    CHECK_THROWS_WITH(enc.apply(bad, "labels/x.png"),
                      Contains("labels/x.png") && Contains("value 1 at (row 1, column 2)") && Contains("binary 0/255"));
}

TEST_CASE("binary_0_1 keeps 0, 1 and the ignore value 255 and rejects 2", "[dataset][label_encoding]")
{
    const auto enc = label_encoding::binary_0_1();
    const cv::Mat raw = vita::test::gray(1, 3, [](int, int c) { return c == 0 ? 0 : c == 1 ? 1 : 255; });
    const cv::Mat out = enc.apply(raw, "a.png");
    CHECK(out.at<std::uint8_t>(0, 0) == 0);
    CHECK(out.at<std::uint8_t>(0, 1) == 1);
    CHECK(out.at<std::uint8_t>(0, 2) == 255);
    CHECK_THROWS_WITH(enc.apply(vita::test::gray(1, 1, [](int, int) { return 2; }), "b.png"),
                      Contains("'b.png' has value 2"));
    cv::Mat colour(2, 2, CV_8UC3, cv::Scalar::all(0));
    CHECK_THROWS_WITH(enc.apply(colour, "c.png"), Contains("'c.png' has 3 channels"));
}

TEST_CASE("class_map maps 16-bit class ids, with an error or a declared default for unmapped ids", "[dataset][label_encoding]")
{
    cv::Mat raw(1, 4, CV_16UC1);
    raw.at<std::uint16_t>(0, 0) = 7;
    raw.at<std::uint16_t>(0, 1) = 300;
    raw.at<std::uint16_t>(0, 2) = 0;
    raw.at<std::uint16_t>(0, 3) = 9;
    const std::map<std::int64_t, std::uint8_t> map{{7, 1}, {300, 0}, {0, 255}};
    CHECK_THROWS_WITH(label_encoding::class_map(map).apply(raw, "ids.png"), Contains("'ids.png' has value 9"));
    const cv::Mat out = label_encoding::class_map(map, std::uint8_t{0}).apply(raw, "ids.png");
    CHECK(out.at<std::uint8_t>(0, 0) == 1);
    CHECK(out.at<std::uint8_t>(0, 1) == 0);
    CHECK(out.at<std::uint8_t>(0, 2) == 255);
    CHECK(out.at<std::uint8_t>(0, 3) == 0);
    CHECK_THROWS_WITH(label_encoding::class_map({{1, "x", 2}}), Contains("value 2; expected 0, 1 or 255"));
    CHECK_THROWS_WITH(label_encoding::class_map({{1, "x", 1}, {1, "y", 0}}), Contains("class id 1 twice"));
    CHECK_THROWS_AS(label_encoding::class_map({{70000, "x", 1}}), vita::argument_error);
}

TEST_CASE("class_map_file reads an id -> value object and the synth class table", "[dataset][label_encoding]")
{
    const auto dir = vita::test::fresh_dir("label_encoding");
    vita::test::write_text(dir / "ids.json", R"({"0": 255, "3": 1, "8": 0})");
    const auto ids = label_encoding::class_map_file(dir / "ids.json");
    CHECK(ids.value_of(0) == std::uint8_t{255});
    CHECK(ids.value_of(3) == std::uint8_t{1});
    CHECK(ids.value_of(8) == std::uint8_t{0});
    CHECK_FALSE(ids.value_of(4));

    vita::test::write_text(dir / "classes.json",
                           R"({"classes": [{"id": 0, "name": "unlabelled"}, {"id": 2, "name": "dirt_trail"}, {"id": 8, "name": "rock"}],
                               "traversable": [2]})");
    const auto synth = label_encoding::class_map_file(dir / "classes.json");
    CHECK(synth.value_of(0) == std::uint8_t{0});
    CHECK(synth.value_of(2) == std::uint8_t{1});
    CHECK(synth.value_of(8) == std::uint8_t{0});
    CHECK_FALSE(synth.value_of(5));
    REQUIRE(synth.entries().size() == 3);
    CHECK(synth.entries()[1].name == "dirt_trail");

    vita::test::write_text(dir / "bad_value.json", R"({"3": 2})");
    CHECK_THROWS_WITH(label_encoding::class_map_file(dir / "bad_value.json"), Contains("bad_value.json") && Contains("value 2"));
    vita::test::write_text(dir / "bad_key.json", R"({"road": 1})");
    CHECK_THROWS_WITH(label_encoding::class_map_file(dir / "bad_key.json"), Contains("bad_key.json") && Contains("not an integer"));
    vita::test::write_text(dir / "broken.json", R"({"3": )");
    CHECK_THROWS_WITH(label_encoding::class_map_file(dir / "broken.json"), Contains("broken.json") && Contains("not valid JSON"));
    CHECK_THROWS_WITH(label_encoding::class_map_file(dir / "missing.json"), Contains("missing.json"));
}
#endif
