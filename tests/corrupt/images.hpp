#pragma once
// Test images and the statistics that the corruption tests measure (accumulated in double).
#include <cmath>
#include <cstdint>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <vita/core/noise.hpp>

namespace vita::test {

/// A deterministic textured image: gradients, an 8-pixel checkerboard and a fine ripple, values
/// within [40, 215] so that noise rarely saturates.
inline ::cv::Mat textured(int rows, int cols, int channels)
{
    ::cv::Mat m(rows, cols, CV_8UC(channels));
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c)
            for (int k = 0; k < channels; ++k) {
                const double gradient = 40.0 * (r + k * 7) / rows + 30.0 * c / cols;
                const double checker = ((r / 8 + c / 8) % 2) ? 60.0 : 0.0;
                const double ripple = 15.0 * std::sin(0.9 * c + 0.5 * r + k);
                m.ptr<std::uint8_t>(r)[c * channels + k] = ::cv::saturate_cast<std::uint8_t>(70.0 + gradient + checker + ripple);
            }
    return m;
}

/// A deterministic natural-looking texture: value-noise fBm (5 octaves, 24-pixel cells) per
/// channel in [40, 215], no periodic structure for a resampling to alias with.
inline ::cv::Mat natural(int rows, int cols, int channels)
{
    ::cv::Mat m(rows, cols, CV_8UC(channels));
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c)
            for (int k = 0; k < channels; ++k) {
                const double n = vita::fbm_value(17 + k, c / 24.0, r / 24.0, {5, 2.0, 0.6});
                m.ptr<std::uint8_t>(r)[c * channels + k] = ::cv::saturate_cast<std::uint8_t>(127.5 + 87.5 * n);
            }
    return m;
}

/// 1 − the Pearson correlation of a and b over every value: the share of the image's signal lost.
inline double decorrelation(const ::cv::Mat& a, const ::cv::Mat& b)
{
    ::cv::Mat fa, fb;
    a.reshape(1).convertTo(fa, CV_64F);
    b.reshape(1).convertTo(fb, CV_64F);
    fa -= ::cv::mean(fa)[0];
    fb -= ::cv::mean(fb)[0];
    return 1.0 - fa.dot(fb) / std::sqrt(fa.dot(fa) * fb.dot(fb));
}

/// Mean of (a − b)² over every value.
inline double mean_squared_difference(const ::cv::Mat& a, const ::cv::Mat& b)
{
    ::cv::Mat d;
    ::cv::absdiff(a, b, d);
    d.convertTo(d, CV_64F);
    const ::cv::Scalar s = ::cv::sum(d.mul(d));
    return (s[0] + s[1] + s[2] + s[3]) / static_cast<double>(d.total() * d.channels());
}

/// Mean squared Laplacian: the high-frequency energy that a blur removes.
inline double high_frequency_energy(const ::cv::Mat& image)
{
    ::cv::Mat f, lap;
    image.convertTo(f, CV_64F);
    ::cv::Laplacian(f, lap, CV_64F);
    const ::cv::Scalar s = ::cv::sum(lap.mul(lap));
    return (s[0] + s[1] + s[2] + s[3]) / static_cast<double>(lap.total() * lap.channels());
}

/// Mean |x(r, c + 1) − x(r, c)|: the local contrast that contrast and fog scale down.
inline double local_contrast(const ::cv::Mat& image)
{
    ::cv::Mat f;
    image.convertTo(f, CV_64F);
    ::cv::Mat d;
    ::cv::absdiff(f.colRange(1, f.cols), f.colRange(0, f.cols - 1), d);
    const ::cv::Scalar s = ::cv::sum(d);
    return (s[0] + s[1] + s[2] + s[3]) / static_cast<double>(d.total() * d.channels());
}

/// The share of pixels whose luma (or grey value) is at least 250: the cover of a white overlay.
inline double white_share(const ::cv::Mat& image)
{
    ::cv::Mat grey = image;
    if (image.channels() == 3)
        ::cv::cvtColor(image, grey, ::cv::COLOR_BGR2GRAY);
    return ::cv::countNonZero(grey >= 250) / static_cast<double>(grey.total());
}

/// Mean over every value.
inline double mean_value(const ::cv::Mat& image)
{
    const ::cv::Scalar s = ::cv::sum(image);
    return (s[0] + s[1] + s[2] + s[3]) / static_cast<double>(image.total() * image.channels());
}

/// True when a and b have the same size, type and bytes.
inline bool identical(const ::cv::Mat& a, const ::cv::Mat& b)
{
    return a.size() == b.size() && a.type() == b.type() && ::cv::norm(a, b, ::cv::NORM_INF) == 0.0;
}

}  // namespace vita::test
