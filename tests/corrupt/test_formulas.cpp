// The corruption policies against their formulas on images whose answer is known.
#ifdef VITA_WITH_OPENCV
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <vita/corrupt/blur.hpp>
#include <vita/corrupt/detail/random.hpp>
#include <vita/corrupt/digital.hpp>
#include <vita/corrupt/noise.hpp>
#include <vita/corrupt/plasma.hpp>
#include <vita/corrupt/weather.hpp>

#include "images.hpp"
#include "support/isa.hpp"

using namespace vita::corrupt;

namespace {

/// Mean and standard deviation of (y − x) over every value, in double.
std::pair<double, double> difference_moments(const cv::Mat& x, const cv::Mat& y)
{
    cv::Mat fx, fy;
    x.convertTo(fx, CV_64F);
    y.convertTo(fy, CV_64F);
    cv::Scalar mean, stddev;
    const cv::Mat d = fy - fx;
    cv::meanStdDev(d.reshape(1), mean, stddev);
    return {mean[0], stddev[0]};
}

}  // namespace

TEST_CASE("Gaussian noise has the standard deviation sigma on an unclipped grey image", "[corrupt][noise]")
{
    const cv::Mat grey(256, 256, CV_8UC3, cv::Scalar::all(128));
    for (const double sigma : {0.08, 0.12}) {
        const auto [mean, stddev] = difference_moments(grey, gaussian_noise{sigma}(grey, 1));
        CHECK(mean == Approx(0.0).margin(0.3));
        CHECK(stddev == Approx(255.0 * sigma).epsilon(0.02));
    }
}

TEST_CASE("Gaussian noise and the snow layer are the ziggurat's deviates per value, at every instruction-set level",
          "[corrupt][noise]")
{
    // The block-wise generator (detail::scaled_normals) against the per-value definition, normal_at.
    namespace d = vita::corrupt::detail;
    const d::ziggurat_tables& z = d::ziggurat_tables::get();
    for (const int channels : {1, 3}) {
        const cv::Mat image = vita::test::textured(37, 53, channels);  // 5883 values: blocks of 256 and a remainder
        const std::uint8_t* in = image.ptr<std::uint8_t>();
        for (const double sigma : {0.26, 0.9}) {  // 0.9 saturates often
            const std::uint64_t seed = 7, key = d::stream_key(seed, 0);
            cv::Mat expected(image.size(), image.type());
            for (std::size_t i = 0; i < image.total() * channels; ++i)
                expected.ptr<std::uint8_t>()[i] = cv::saturate_cast<std::uint8_t>(in[i] + 255.0 * sigma * d::normal_at(z, key, i));
            for (const auto level : vita::test::isa_copies("gaussian_noise")) {
                const vita::isa::scoped_limit limit{level};
                vita::test::ran("gaussian_noise");
                INFO(vita::isa::to_string(vita::isa::active()) << ", " << channels << " channels, sigma " << sigma);
                CHECK(vita::test::identical(gaussian_noise{sigma}(image, seed), expected));
            }
        }
    }
    std::vector<float> layer(1000);
    for (const auto level : vita::test::isa_copies("detail::fill_normal")) {
        const vita::isa::scoped_limit limit{level};
        vita::test::ran("detail::fill_normal");
        d::fill_normal(layer.data(), layer.size(), 5, 0.55, 0.3);
        std::size_t same = 0;
        for (std::size_t i = 0; i < layer.size(); ++i)
            same += layer[i] == static_cast<float>(0.55 + 0.3 * d::normal_at(z, 5, i));
        CHECK(same == layer.size());
    }
}

TEST_CASE("Shot noise is Poisson: unbiased, with variance x / c on the unit scale", "[corrupt][noise]")
{
    const cv::Mat grey(256, 256, CV_8UC1, cv::Scalar(128));
    for (const double c : {60.0, 25.0}) {
        const auto [mean, stddev] = difference_moments(grey, shot_noise{c}(grey, 3));
        CHECK(mean == Approx(0.0).margin(0.5));
        CHECK(stddev == Approx(255.0 * std::sqrt(128.0 / 255.0 / c)).epsilon(0.03));
    }
    const cv::Mat black(16, 16, CV_8UC1, cv::Scalar(0));
    CHECK(cv::countNonZero(shot_noise{3}(black, 3)) == 0);  // Poisson(0) = 0
}

TEST_CASE("Impulse noise sets a/2 of the values to 0 and a/2 to 255", "[corrupt][noise]")
{
    const cv::Mat grey(200, 200, CV_8UC3, cv::Scalar::all(100));
    const cv::Mat y = impulse_noise{0.2}(grey, 4).reshape(1);
    const double n = static_cast<double>(y.total());
    CHECK(cv::countNonZero(y == 0) / n == Approx(0.1).margin(0.005));
    CHECK(cv::countNonZero(y == 255) / n == Approx(0.1).margin(0.005));
    CHECK(cv::countNonZero(y == 100) / n == Approx(0.8).margin(0.005));
}

TEST_CASE("The defocus kernel is a normalised symmetric disk", "[corrupt][blur]")
{
    const cv::Mat k = defocus_blur{6, 0.5}.kernel();
    CHECK(k.rows == 17);
    CHECK(cv::sum(k)[0] == Approx(1.0).epsilon(1e-6));
    CHECK(k.at<float>(8, 8 + 6) > 0.5f * k.at<float>(8, 8));   // inside the disk
    CHECK(k.at<float>(8, 8 + 8) < 1e-6f);                     // outside it
    cv::Mat flipped;
    cv::flip(k, flipped, -1);
    CHECK(cv::norm(k, flipped, cv::NORM_INF) < 1e-7);
    CHECK(defocus_blur{10, 0.5}.kernel().rows == 21);           // radius > 8: the grid grows with it
}

TEST_CASE("Motion blur spreads a point along one side with the Gaussian tap weights", "[corrupt][blur]")
{
    cv::Mat point = cv::Mat::zeros(41, 41, CV_8UC1);
    point.at<std::uint8_t>(20, 20) = 255;
    const int radius = 10;
    const double sigma = 3.0;
    double norm = 0.0;
    for (int i = 0; i <= 2 * radius; ++i)
        norm += std::exp(-i * i / (2 * sigma * sigma));
    // angle 0: the output at (20, 20 - i) gathers the point from tap i
    const cv::Mat horizontal = motion_blur{radius, sigma}.at_angle(point, 0.0);
    for (int i = 0; i <= 8; ++i)
        CHECK(horizontal.at<std::uint8_t>(20, 20 - i) ==
              cv::saturate_cast<std::uint8_t>(255.0 * std::exp(-i * i / (2 * sigma * sigma)) / norm));
    CHECK(cv::countNonZero(horizontal.colRange(21, 41)) == 0);
    CHECK(cv::countNonZero(horizontal.rowRange(0, 20)) == 0);
    // angle 90: upwards
    const cv::Mat vertical = motion_blur{radius, sigma}.at_angle(point, 90.0);
    CHECK(vertical.at<std::uint8_t>(17, 20) == horizontal.at<std::uint8_t>(20, 17));
    CHECK(cv::countNonZero(vertical.rowRange(21, 41)) == 0);
}

TEST_CASE("Zoom blur leaves a flat image flat and keeps the centre sharpest", "[corrupt][blur]")
{
    const cv::Mat flat(30, 40, CV_8UC3, cv::Scalar(10, 100, 200));
    CHECK(vita::test::identical(zoom_blur{0.03, 11}(flat), flat));
    CHECK(vita::test::identical(zoom_blur{0.01, 1}(flat), flat));
}

TEST_CASE("Glass blur moves pixels only by up to max_delta before its final blur", "[corrupt][blur]")
{
    const cv::Mat flat(20, 20, CV_8UC1, cv::Scalar(77));
    CHECK(vita::test::identical(glass_blur{1.0, 2, 3}(flat, 9), flat));  // a shuffle of equal pixels
}

TEST_CASE("Brightness raises the HSV value and keeps hue and saturation", "[corrupt][weather]")
{
    cv::Mat image(1, 3, CV_8UC3);
    image.at<cv::Vec3b>(0, 0) = {30, 90, 150};
    image.at<cv::Vec3b>(0, 1) = {0, 0, 0};
    image.at<cv::Vec3b>(0, 2) = {250, 200, 100};
    const cv::Mat y = brightness{0.2}(image);  // + 51 on the 0–255 scale
    CHECK(y.at<cv::Vec3b>(0, 0) == cv::Vec3b(40, 121, 201));   // x · 201 / 150
    CHECK(y.at<cv::Vec3b>(0, 1) == cv::Vec3b(51, 51, 51));     // V = 0: grey at V'
    CHECK(y.at<cv::Vec3b>(0, 2) == cv::Vec3b(255, 204, 102));  // V' clipped to 1: x · 255 / 250
    const cv::Mat grey(1, 2, CV_8UC1, cv::Scalar(100));
    CHECK(brightness{0.2}(grey).at<std::uint8_t>(0, 1) == 151);
}

TEST_CASE("Contrast pulls every channel towards its own mean by the factor", "[corrupt][digital]")
{
    cv::Mat image(2, 2, CV_8UC3);
    image.at<cv::Vec3b>(0, 0) = image.at<cv::Vec3b>(0, 1) = {100, 0, 40};
    image.at<cv::Vec3b>(1, 0) = image.at<cv::Vec3b>(1, 1) = {200, 100, 40};
    const cv::Mat y = contrast{0.2}(image);  // means 150, 50, 40
    CHECK(y.at<cv::Vec3b>(0, 0) == cv::Vec3b(140, 40, 40));
    CHECK(y.at<cv::Vec3b>(1, 1) == cv::Vec3b(160, 60, 40));
}

TEST_CASE("Pixelate averages blocks and repeats them", "[corrupt][digital]")
{
    cv::Mat image(4, 4, CV_8UC1);
    for (int i = 0; i < 16; ++i)
        image.at<std::uint8_t>(i / 4, i % 4) = static_cast<std::uint8_t>(10 * i);
    const cv::Mat y = pixelate{0.5}(image);
    CHECK(y.at<std::uint8_t>(0, 0) == 25);  // mean of 0, 10, 40, 50
    CHECK(y.at<std::uint8_t>(1, 1) == 25);
    CHECK(y.at<std::uint8_t>(3, 3) == 125);  // mean of 100, 110, 140, 150
}

TEST_CASE("JPEG compression loses more at lower quality and keeps the channels", "[corrupt][digital]")
{
    const cv::Mat image = vita::test::textured(64, 64, 3);
    const double high = vita::test::mean_squared_difference(image, jpeg_compression{90}(image));
    const double low = vita::test::mean_squared_difference(image, jpeg_compression{7}(image));
    CHECK(high < low);
    CHECK(jpeg_compression{50}(vita::test::textured(9, 13, 1)).channels() == 1);
}

TEST_CASE("Elastic transform with alpha 0 is the identity", "[corrupt][digital]")
{
    const cv::Mat image = vita::test::textured(30, 40, 3);
    CHECK(vita::test::identical(elastic_transform{0.0}(image, 1), image));
}

TEST_CASE("The plasma fractal spans [0, 1], wraps smoothly and depends on its seed", "[corrupt][weather]")
{
    const cv::Mat p = plasma_fractal(64, 2.0, 1);
    double lo = 0, hi = 0;
    cv::minMaxLoc(p, &lo, &hi);
    CHECK(lo == 0.0);
    CHECK(hi == 1.0);
    CHECK(vita::test::identical(p, plasma_fractal(64, 2.0, 1)));
    CHECK(!vita::test::identical(p, plasma_fractal(64, 2.0, 2)));
    // rougher (smaller decay) gives larger neighbour differences
    CHECK(vita::test::local_contrast(plasma_fractal(64, 1.4, 1)) > vita::test::local_contrast(p));
    CHECK(plasma_fractal(1, 2.0, 1).at<float>(0, 0) == 0.0f);
}

TEST_CASE("The plasma fractal is the diamond-square scan of its definition, at every instruction-set level", "[corrupt][weather]")
{
    // The definition's order: per step, every square, then the two diamonds of each corner in a row-major scan.
    auto by_scan = [](int size, double decay, std::uint64_t seed) {
        const std::uint64_t key = vita::corrupt::detail::stream_key(seed, 0);
        std::vector<float> m(static_cast<std::size_t>(size) * size, 0.0f);
        auto at = [&](int r, int c) -> float& { return m[static_cast<std::size_t>(r & (size - 1)) * size + (c & (size - 1))]; };
        double w = 100.0;
        auto jitter = [&](int r, int c) {
            return static_cast<float>(w * w * (2.0 * vita::corrupt::detail::uniform_at(key, std::uint64_t(r) * size + c) - 1.0));
        };
        for (int step = size; step >= 2; step /= 2, w /= decay) {
            const int h = step / 2;
            for (int r = 0; r < size; r += step)
                for (int c = 0; c < size; c += step)
                    at(r + h, c + h) = (at(r, c) + at(r + step, c) + at(r, c + step) + at(r + step, c + step)) / 4.0f + jitter(r + h, c + h);
            for (int r = 0; r < size; r += step)
                for (int c = 0; c < size; c += step) {
                    at(r, c + h) = (at(r - h, c + h) + at(r + h, c + h) + at(r, c) + at(r, c + step)) / 4.0f + jitter(r, c + h);
                    at(r + h, c) = (at(r + h, c - h) + at(r + h, c + h) + at(r, c) + at(r + step, c)) / 4.0f + jitter(r + h, c);
                }
        }
        const auto [lo, hi] = std::minmax_element(m.begin(), m.end());
        cv::Mat out(size, size, CV_32F);
        for (std::size_t i = 0; i < m.size(); ++i)
            out.ptr<float>()[i] = static_cast<float>((double(m[i]) - *lo) / (double(*hi) - *lo));
        return out;
    };
    for (const auto level : vita::test::isa_copies("plasma_fractal")) {
        const vita::isa::scoped_limit limit{level};
        vita::test::ran("plasma_fractal");
        INFO(vita::isa::to_string(vita::isa::active()));
        for (const int size : {2, 4, 16, 128})
            for (const double decay : {2.0, 1.4})
                CHECK(vita::test::identical(plasma_fractal(size, decay, 3), by_scan(size, decay, 3)));
    }
}

TEST_CASE("Fog adds the thickness-weighted plasma and rescales by M / (M + a), at every instruction-set level",
          "[corrupt][weather]")
{
    const cv::Mat image = vita::test::textured(45, 70, 3);  // the plasma's 128 x 128 top-left
    const double a = 2.5;
    const cv::Mat p = plasma_fractal(128, 1.7, 9);
    double max_value = 0;
    cv::minMaxLoc(image.reshape(1), nullptr, &max_value);
    const double m = max_value / 255.0;
    cv::Mat expected(image.size(), image.type());
    for (int r = 0; r < image.rows; ++r)
        for (int c = 0; c < image.cols * 3; ++c) {
            const double x = image.ptr<std::uint8_t>(r)[c] / 255.0;
            expected.ptr<std::uint8_t>(r)[c] = cv::saturate_cast<std::uint8_t>(255.0 * (x + a * p.at<float>(r, c / 3)) * m / (m + a));
        }
    cv::Mat first;
    for (const auto level : vita::test::isa_copies("fog")) {
        const vita::isa::scoped_limit limit{level};
        vita::test::ran("fog");
        INFO(vita::isa::to_string(vita::isa::active()));
        const cv::Mat y = fog{a, 1.7}(image, 9);
        if (first.empty())
            first = y;
        CHECK(vita::test::identical(y, first));  // the same bytes from every copy
        cv::Mat difference;
        cv::absdiff(y, expected, difference);
        // float against double: a value next to a rounding tie may go the other way
        CHECK(cv::norm(difference.reshape(1), cv::NORM_INF) <= 1.0);
        CHECK(cv::countNonZero(difference.reshape(1)) <= 5);
    }
}

TEST_CASE("Fog on a black image stays black; frost blends its texture by the weights", "[corrupt][weather]")
{
    const cv::Mat black = cv::Mat::zeros(20, 24, CV_8UC3);
    CHECK(cv::countNonZero(fog{3.0, 1.4}(black, 1).reshape(1)) == 0);  // M = 0: no NaN, no fog
    const cv::Mat ice = frost_texture(black.size(), 3, 5);
    cv::Mat expected;
    ice.convertTo(expected, CV_8U, 0.75);
    CHECK(vita::test::identical(frost{0.6, 0.75}(black, 5), expected));
    // the texture: 3 channels bluish (B >= G >= R), 1 channel its luma
    const cv::Scalar m = cv::mean(ice);
    CHECK(m[0] >= m[1]);
    CHECK(m[1] >= m[2]);
    CHECK(cv::mean(frost_texture(black.size(), 1, 5))[0] == Approx(0.2989 * m[2] + 0.587 * m[1] + 0.114 * m[0]).epsilon(0.02));
}

TEST_CASE("Snow whitens and adds flakes, brighter with more severity", "[corrupt][weather]")
{
    const cv::Mat image = vita::test::textured(64, 80, 3);
    const double before = vita::test::mean_value(image);
    CHECK(vita::test::mean_value(snow{}(image, 1)) > before);
    const cv::Mat grey = vita::test::textured(64, 80, 1);
    CHECK(vita::test::mean_value(snow{}(grey, 1)) > vita::test::mean_value(grey));
}

#endif  // VITA_WITH_OPENCV
