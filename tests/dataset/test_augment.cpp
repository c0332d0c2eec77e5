// SAM2's training augmentations: deterministic in the seed, labels stay {0, 1, 255}, the flip
// is an exact mirror, and one geometric transform moves image, label and maps together.
#ifdef VITA_WITH_OPENCV
#include <catch2/catch.hpp>

#include <cmath>

#include <vita/data/augment.hpp>

#include "fixtures.hpp"

using namespace vita::data;
using vita::test::same_bytes;

namespace {

/// A 40 x 56 sample: colourful image, label in {0, 1, 255} by region, depth with NaNs, risks.
sample make_sample()
{
    sample s;
    s.id = "s";
    s.image = vita::test::colourful(40, 56, 3);
    s.label = vita::test::gray(40, 56, [](int r, int c) { return r < 5 ? 255 : (c > 20 && r > 15) ? 1 : 0; });
    s.depth.create(40, 56, CV_32FC1);
    for (int r = 0; r < 40; ++r)
        for (int c = 0; c < 56; ++c)
            s.depth.at<float>(r, c) = (r * 56 + c) % 17 == 0 ? NAN : 1.0f + 0.01f * r + 0.1f * c;
    s.slope = s.depth * 0.1;
    s.elevation = s.depth * 0.2;
    return s;
}

augment_options geometric_only()
{
    augment_options o;
    o.brightness = o.contrast = o.saturation = o.hue = o.grayscale = 0;
    return o;
}

}  // namespace

TEST_CASE("augment is deterministic in the seed and differs between seeds", "[dataset][augment]")
{
    const sample s = make_sample();
    augment_options o;
    o.size = 32;
    o.hue = 0.05;
    const sample a = augment(s, o, 42), b = augment(s, o, 42), c = augment(s, o, 43);
    CHECK(same_bytes(a.image, b.image));
    CHECK(same_bytes(a.label, b.label));
    CHECK(same_bytes(a.depth, b.depth));
    CHECK(same_bytes(a.slope, b.slope));
    CHECK(same_bytes(a.elevation, b.elevation));
    CHECK_FALSE(same_bytes(a.image, c.image));
    CHECK(a.image.rows == 32);
    CHECK(a.image.cols == 32);
    CHECK(a.label.type() == CV_8UC1);
    CHECK(a.depth.type() == CV_32FC1);
}

TEST_CASE("augmented labels hold only 0, 1 and 255, with 255 outside the warped image", "[dataset][augment]")
{
    const sample s = make_sample();
    augment_options o;
    o.size = 48;
    bool saw_border = false;
    for (std::uint64_t seed = 0; seed < 20; ++seed) {
        const sample a = augment(s, o, seed);
        for (int r = 0; r < a.label.rows; ++r)
            for (int c = 0; c < a.label.cols; ++c) {
                const auto v = a.label.at<std::uint8_t>(r, c);
                REQUIRE((v == 0 || v == 1 || v == 255));
            }
        // a corner outside the rotated/sheared input is ignore in the label and NaN in the maps
        if (a.label.at<std::uint8_t>(47, 47) == 255 && std::isnan(a.depth.at<float>(47, 47)))
            saw_border = true;
    }
    CHECK(saw_border);
}

TEST_CASE("A flip-only augment equals the mirrored sample exactly", "[dataset][augment]")
{
    const sample s = make_sample();
    augment_options o = geometric_only();
    o.rotation_deg = o.shear_deg = 0;
    o.flip = 1.0;
    o.size = 56;  // the warp is 56 / 56 wide; the rows are scaled 40 → 56, so compare at the input size
    sample square = s;
    for (cv::Mat* m : {&square.image, &square.label, &square.depth, &square.slope, &square.elevation}) {
        cv::Mat r;
        cv::resize(*m, r, {56, 56}, 0, 0, cv::INTER_NEAREST);
        *m = r;
    }
    const sample a = augment(square, o, 1);
    const auto mirrored = [](const cv::Mat& m) {
        cv::Mat f;
        cv::flip(m, f, 1);
        return f;
    };
    CHECK(same_bytes(a.image, mirrored(square.image)));
    CHECK(same_bytes(a.label, mirrored(square.label)));
    CHECK(same_bytes(a.depth, mirrored(square.depth)));
    CHECK(same_bytes(a.slope, mirrored(square.slope)));
    CHECK(same_bytes(a.elevation, mirrored(square.elevation)));
    o.flip = 0.0;
    CHECK(same_bytes(augment(square, o, 1).image, square.image));
}

TEST_CASE("One geometric transform keeps image and label aligned", "[dataset][augment]")
{
    // the image's red channel encodes the label: 200 on traversable, 40 elsewhere (blocks)
    sample s;
    s.id = "aligned";
    s.label = vita::test::gray(64, 64, [](int r, int c) { return ((r / 16) + (c / 16)) % 2; });
    s.image.create(64, 64, CV_8UC3);
    for (int r = 0; r < 64; ++r)
        for (int c = 0; c < 64; ++c)
            s.image.at<cv::Vec3b>(r, c) = s.label.at<std::uint8_t>(r, c) ? cv::Vec3b{200, 0, 0} : cv::Vec3b{40, 0, 0};
    s.depth.create(64, 64, CV_32FC1);
    for (int r = 0; r < 64; ++r)
        for (int c = 0; c < 64; ++c)
            s.depth.at<float>(r, c) = s.label.at<std::uint8_t>(r, c) ? 2.0f : 5.0f;
    const augment_options o = [] {
        augment_options g = geometric_only();
        g.size = 48;
        g.scale_min = 0.8;
        g.scale_max = 1.2;
        return g;
    }();
    for (std::uint64_t seed = 0; seed < 10; ++seed) {
        const sample a = augment(s, o, seed);
        std::size_t labelled = 0, agree = 0, depth_agree = 0;
        for (int r = 0; r < 48; ++r)
            for (int c = 0; c < 48; ++c) {
                const auto v = a.label.at<std::uint8_t>(r, c);
                if (v == 255)
                    continue;
                ++labelled;
                const bool bright = a.image.at<cv::Vec3b>(r, c)[0] > 120;
                agree += bright == (v == 1);
                depth_agree += (a.depth.at<float>(r, c) == 2.0f) == (v == 1);
            }
        REQUIRE(labelled > 500);
        CHECK(static_cast<double>(agree) / labelled > 0.97);  // only block edges may disagree (bilinear image)
        CHECK(depth_agree == labelled);                        // nearest in both: exactly the same pixels
    }
}

TEST_CASE("Without random transforms augment is resize_to, and the photometric part acts on the image only",
          "[dataset][augment]")
{
    const sample s = make_sample();
    augment_options none = geometric_only();
    none.flip = none.rotation_deg = none.shear_deg = 0;
    none.size = 24;
    const sample r = resize_to(s, 24);
    const sample a = augment(s, none, 9);
    CHECK(same_bytes(a.image, r.image));
    CHECK(same_bytes(a.label, r.label));
    CHECK(same_bytes(a.depth, r.depth));

    augment_options grey = none;
    grey.grayscale = 1.0;
    const sample g = augment(s, grey, 9);
    CHECK(same_bytes(g.label, r.label));
    CHECK(same_bytes(g.depth, r.depth));
    bool equal_channels = true, luma_ok = true;
    for (int y = 0; y < 24; ++y)
        for (int x = 0; x < 24; ++x) {
            const auto p = g.image.at<cv::Vec3b>(y, x), q = r.image.at<cv::Vec3b>(y, x);
            equal_channels &= p[0] == p[1] && p[1] == p[2];
            const double luma = 0.299 * q[0] + 0.587 * q[1] + 0.114 * q[2];
            luma_ok &= std::abs(p[0] - luma) <= 0.51;
        }
    CHECK(equal_channels);
    CHECK(luma_ok);

    augment_options bright = none;
    bright.brightness = 0.5;
    const sample b = augment(s, bright, 9);
    CHECK_FALSE(same_bytes(b.image, r.image));
    CHECK(same_bytes(b.label, r.label));
}

TEST_CASE("augment rejects invalid options and mismatched maps", "[dataset][augment]")
{
    const sample s = make_sample();
    augment_options o;
    o.flip = 1.5;
    CHECK_THROWS_WITH(augment(s, o, 0), Catch::Matchers::Contains("'flip'"));
    o = {};
    o.size = 0;
    CHECK_THROWS_AS(augment(s, o, 0), vita::argument_error);
    sample bad = s;
    bad.label = cv::Mat(3, 3, CV_8UC1, cv::Scalar::all(0));
    CHECK_THROWS_WITH(resize_to(bad, 8), Catch::Matchers::Contains("map 'label'"));
}
#endif
