// The 15 corruptions through `apply`: severity increases a measured distortion monotonically, the
// seed alone decides the random ones, any size and 1 or 3 channels work, bad input throws.
#ifdef VITA_WITH_OPENCV
#include <catch2/catch.hpp>

#include <functional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <vita/corrupt/corruption.hpp>

#include "images.hpp"

using namespace vita::corrupt;
using vita::test::identical;
using Catch::Matchers::Contains;

namespace {

/// The distortion that each corruption's severity controls, measured against the clean image.
struct distortion
{
    const char* what;
    std::function<double(const cv::Mat& clean, const cv::Mat& corrupted)> measure;
    bool increasing;  ///< true: grows with severity; false: shrinks
    bool on_fine_detail = false;  ///< measured on `textured` (pixel-scale detail) instead of `natural`
};

distortion distortion_of(corruption c)
{
    const distortion error{"mean squared error", vita::test::mean_squared_difference, true};
    const distortion signal_lost{"1 - correlation with the clean image", vita::test::decorrelation, true};
    const distortion high_frequencies{"high-frequency energy",
                                      [](const cv::Mat&, const cv::Mat& y) { return vita::test::high_frequency_energy(y); }, false};
    switch (c) {
    case corruption::gaussian_noise:
    case corruption::shot_noise:
    case corruption::impulse_noise: return {"noise variance", vita::test::mean_squared_difference, true};
    case corruption::defocus_blur:
    case corruption::motion_blur:
    case corruption::zoom_blur: return high_frequencies;
    // Glass blur's severities 1 and 2 trade a second shuffle for a wider one: they differ on
    // pixel-scale detail, not on the smooth texture.
    case corruption::glass_blur: return {high_frequencies.what, high_frequencies.measure, false, true};
    // Frost and fog overlay their own structure (ice, a rougher plasma at higher severity), which
    // raises local contrast and high frequencies: what grows is the share of the image that is lost.
    // Snow's flakes also hide less of the image at severity 5 than at 4 (smaller zoom), so its
    // measure is the snow cover: the share of white pixels.
    case corruption::snow: return {"snow cover", [](const cv::Mat&, const cv::Mat& y) { return vita::test::white_share(y); }, true};
    case corruption::frost:
    case corruption::fog: return signal_lost;
    case corruption::brightness: return {"mean", [](const cv::Mat&, const cv::Mat& y) { return vita::test::mean_value(y); }, true};
    case corruption::contrast:
        return {"local contrast ratio",
                [](const cv::Mat& x, const cv::Mat& y) { return vita::test::local_contrast(y) / vita::test::local_contrast(x); }, false};
    case corruption::jpeg_compression: return {"JPEG error", vita::test::mean_squared_difference, true};
    case corruption::elastic_transform:
    case corruption::pixelate: return error;
    }
    return error;
}

}  // namespace

TEST_CASE("Every corruption's distortion grows monotonically with the severity", "[corrupt]")
{
    const cv::Mat smooth = vita::test::natural(96, 128, 3), detailed = vita::test::textured(96, 128, 3);
    for (const corruption c : all_corruptions) {
        const distortion d = distortion_of(c);
        const cv::Mat& clean = d.on_fine_detail ? detailed : smooth;
        INFO(name(c) << ": " << d.what);
        // The random corruptions: the distortion's mean over eight seeds (one draw of snow on a
        // small image can cover less at severity 3 than at 2).
        const int seeds = is_random(c) ? 8 : 1;
        std::vector<double> values;
        for (int s = 1; s <= 5; ++s) {
            double sum = 0.0;
            for (int seed = 0; seed < seeds; ++seed)
                sum += d.measure(clean, apply(clean, c, s, 2024 + seed));
            values.push_back(sum / seeds);
        }
        for (int s = 1; s < 5; ++s) {
            INFO("severity " << s << " -> " << s + 1 << ": " << values[s - 1] << " -> " << values[s]);
            if (d.increasing)
                CHECK(values[s] > values[s - 1]);
            else
                CHECK(values[s] < values[s - 1]);
        }
        const double clean_value = d.measure(clean, clean);
        INFO("clean: " << clean_value << ", severity 1: " << values[0]);
        CHECK((d.increasing ? values[0] > clean_value : values[0] < clean_value));
    }
}

TEST_CASE("The same seed gives identical bytes; another changes exactly the random corruptions", "[corrupt]")
{
    const cv::Mat image = vita::test::textured(40, 56, 3);
    const std::set<corruption> random{corruption::gaussian_noise, corruption::shot_noise, corruption::impulse_noise,
                                      corruption::glass_blur,     corruption::motion_blur, corruption::snow,
                                      corruption::frost,          corruption::fog,         corruption::elastic_transform};
    for (const corruption c : all_corruptions) {
        INFO(name(c));
        CHECK(is_random(c) == (random.count(c) == 1));
        for (int s = 1; s <= 5; ++s) {
            INFO("severity " << s);
            const cv::Mat a = apply(image, c, s, 11), b = apply(image, c, s, 11), other = apply(image, c, s, 12);
            CHECK(identical(a, b));
            CHECK(identical(a, other) == !is_random(c));
        }
    }
}

TEST_CASE("Corruptions keep the size and type of odd-sized and 1-channel images and change them", "[corrupt]")
{
    for (const int channels : {1, 3}) {
        const cv::Mat image = vita::test::textured(37, 53, channels);
        for (const corruption c : all_corruptions)
            for (int s = 1; s <= 5; ++s) {
                INFO(name(c) << " severity " << s << ", " << channels << " channels");
                const cv::Mat out = apply(image, c, s, 5);
                REQUIRE(out.size() == image.size());
                REQUIRE(out.type() == image.type());
                CHECK(!identical(out, image));
            }
    }
    // degenerate sizes still work
    for (const cv::Size size : {cv::Size(1, 1), cv::Size(2, 3), cv::Size(7, 1)})
        for (const corruption c : all_corruptions) {
            INFO(name(c) << " at " << size.width << " x " << size.height);
            const cv::Mat out = apply(cv::Mat(size, CV_8UC3, cv::Scalar(90, 120, 150)), c, 5, 5);
            CHECK(out.size() == size);
            CHECK(out.type() == CV_8UC3);
        }
}

TEST_CASE("Severity 0 is the identity", "[corrupt]")
{
    const cv::Mat image = vita::test::textured(20, 30, 3);
    for (const corruption c : all_corruptions)
        CHECK(identical(apply(image, c, 0, 1), image));
}

TEST_CASE("A view into a larger image gives the same result as its copy", "[corrupt]")
{
    const cv::Mat big = vita::test::textured(60, 80, 3);
    const cv::Mat view = big(cv::Rect(7, 5, 41, 33));
    REQUIRE(!view.isContinuous());
    for (const corruption c : all_corruptions) {
        INFO(name(c));
        CHECK(identical(apply(view, c, 4, 3), apply(view.clone(), c, 4, 3)));
    }
}

TEST_CASE("apply is safe to call from several threads at once", "[corrupt]")
{
    const cv::Mat image = vita::test::textured(48, 64, 3);
    std::vector<cv::Mat> serial, parallel(all_corruptions.size());
    for (const corruption c : all_corruptions)
        serial.push_back(apply(image, c, 3, 99));
    std::vector<std::thread> threads;
    for (std::size_t k = 0; k < all_corruptions.size(); ++k)
        threads.emplace_back([&, k] { parallel[k] = apply(image, all_corruptions[k], 3, 99); });
    for (auto& t : threads)
        t.join();
    for (std::size_t k = 0; k < all_corruptions.size(); ++k) {
        INFO(name(all_corruptions[k]));
        CHECK(identical(serial[k], parallel[k]));
    }
}

TEST_CASE("Bad input throws an error naming the argument", "[corrupt]")
{
    const cv::Mat image = vita::test::textured(8, 8, 3);
    REQUIRE_THROWS_AS(apply(cv::Mat(), corruption::fog, 1, 0), vita::argument_error);
    REQUIRE_THROWS_WITH(apply(cv::Mat(), corruption::fog, 1, 0), Contains("argument 'image' is empty"));
    REQUIRE_THROWS_WITH(apply(image, corruption::fog, 6, 0), Contains("argument 'severity' is 6 but must be in 1..5"));
    REQUIRE_THROWS_WITH(apply(image, corruption::contrast, -1, 0), Contains("argument 'severity' is -1"));
    REQUIRE_THROWS_WITH(at_severity<fog>(0), Contains("argument 'severity' is 0 but must be in 1..5"));
    REQUIRE_THROWS_WITH(apply(cv::Mat(8, 8, CV_32FC3, cv::Scalar(0.5)), corruption::snow, 2, 0),
                        Contains("argument 'image' holds 32-bit float values; expected 8-bit unsigned (CV_8U)"));
    REQUIRE_THROWS_WITH(apply(cv::Mat(8, 8, CV_16UC1, cv::Scalar(5)), corruption::snow, 2, 0), Contains("16-bit unsigned"));
    REQUIRE_THROWS_WITH(apply(cv::Mat(8, 8, CV_8UC4, cv::Scalar(5)), corruption::frost, 2, 0),
                        Contains("argument 'image' has 4 channels; expected 1 or 3"));
    REQUIRE_THROWS_AS(corruption_from_name("fogg"), vita::argument_error);
    REQUIRE_THROWS_WITH(corruption_from_name("fogg", "--types"),
                        Contains("argument '--types' is 'fogg' but expected one of gaussian_noise, shot_noise") &&
                            Contains("jpeg_compression"));
    REQUIRE_THROWS_WITH(apply(image, static_cast<corruption>(15), 1, 0), Contains("argument 'corruption' is 15"));
    // the policies check their own parameters
    REQUIRE_THROWS_WITH(gaussian_noise{-0.1}(image, 0), Contains("argument 'sigma' is -0.1"));
    REQUIRE_THROWS_WITH(shot_noise{0.0}(image, 0), Contains("argument 'photons'"));
    REQUIRE_THROWS_WITH(impulse_noise{1.5}(image, 0), Contains("argument 'amount' is 1.5"));
    REQUIRE_THROWS_WITH(jpeg_compression{0}(image), Contains("argument 'quality' is 0 but must be in [1, 100]"));
    REQUIRE_THROWS_WITH(pixelate{0.0}(image), Contains("argument 'factor'"));
    REQUIRE_THROWS_WITH(plasma_fractal(48, 2.0, 0), Contains("argument 'size' is 48 but must be a power of two"));
}

#endif  // VITA_WITH_OPENCV
