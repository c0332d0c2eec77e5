#pragma once
/// @file
/// The digital corruptions of ImageNet-C: contrast (pulled towards the channel means), elastic
/// transform (a smooth random displacement field), pixelate (box-downsampled, nearest-upsampled)
/// and JPEG compression. The per-severity values: corruption.hpp.
///
/// @code
/// cv::Mat blocky = vita::corrupt::jpeg_compression{15}(image);   // severity 3
/// @endcode
///
/// Reference: Hendrycks & Dietterich, ICLR 2019; github.com/bethgelab/imagecorruptions
/// (`imagecorruptions/corruptions.py`). Differences from the reference: docs/corruptions.md.

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/corrupt/detail/image.hpp>
#include <vita/corrupt/detail/random.hpp>

namespace vita::corrupt {

/// Contrast: \f$ y = (x - \bar x_k)\,c + \bar x_k \f$ with \f$\bar x_k\f$ the mean of channel k over the
/// image. Severities 1–5: c = 0.4, 0.3, 0.2, 0.1, 0.05.
struct contrast
{
    double factor = 0.4;  ///< c, in [0, 1] (0 = flat, 1 = unchanged)

    ::cv::Mat operator()(const ::cv::Mat& image) const
    {
        detail::check_image(image);
        check_arg(factor >= 0.0 && factor <= 1.0, "factor", "is " + std::to_string(factor) + " but must be in [0, 1]");
        const ::cv::Scalar mean = ::cv::mean(image);  // exact: integer sums
        const int cn = image.channels();
        float offset[3];
        for (int k = 0; k < cn; ++k)
            offset[k] = static_cast<float>(mean[k] * (1.0 - factor));
        const auto gain = static_cast<float>(factor);
        ::cv::Mat out(image.size(), image.type());
        for (int r = 0; r < image.rows; ++r) {
            const std::uint8_t* in = image.ptr<std::uint8_t>(r);
            std::uint8_t* o = out.ptr<std::uint8_t>(r);
            for (int i = 0; i < image.cols * cn; ++i)
                o[i] = ::cv::saturate_cast<std::uint8_t>(in[i] * gain + offset[i % cn]);
        }
        return out;
    }
};

/// Elastic transform (imagecorruptions' version, resolution-relative):
/// \f[ y(p) = x\big(p + \alpha\,(G_\Sigma * u)(p)\big),\quad u \sim U(-m, m)^2 \text{ per pixel},\quad
///     m = 0.005\,H,\ \Sigma = 0.01\,(H, W) \f]
/// (the Gaussian truncated at 3σ, borders reflected), bilinear sampling with reflected borders.
/// Severities 1–5: α = 250 · (0.05, 0.065, 0.085, 0.1, 0.12).
struct elastic_transform
{
    double alpha = 12.5;              ///< α, displacement gain, >= 0
    double smoothing = 0.01;          ///< Σ as a fraction of (H, W), > 0
    double max_displacement = 0.005;  ///< m as a fraction of H, >= 0

    ::cv::Mat operator()(const ::cv::Mat& image, std::uint64_t seed) const
    {
        detail::check_image(image);
        check_at_least(alpha, 0.0, "alpha");
        check_greater(smoothing, 0.0, "smoothing");
        check_at_least(max_displacement, 0.0, "max_displacement");
        const double m = max_displacement * image.rows;
        const double sigma_y = smoothing * image.rows, sigma_x = smoothing * image.cols;
        const ::cv::Size kernel(2 * static_cast<int>(3.0 * sigma_x + 0.5) + 1, 2 * static_cast<int>(3.0 * sigma_y + 0.5) + 1);
        auto field = [&](std::uint64_t stream) {
            ::cv::Mat u(image.size(), CV_32F);
            const std::uint64_t key = detail::stream_key(seed, stream);
            float* p = u.ptr<float>();
            for (std::size_t i = 0; i < u.total(); ++i)
                p[i] = static_cast<float>(m * (2.0 * detail::uniform_at(key, i) - 1.0));
            ::cv::GaussianBlur(u, u, kernel, sigma_x, sigma_y, ::cv::BORDER_REFLECT);
            return u;
        };
        const ::cv::Mat dx = field(0), dy = field(1);
        ::cv::Mat map_x(image.size(), CV_32F), map_y(image.size(), CV_32F);
        for (int r = 0; r < image.rows; ++r)
            for (int c = 0; c < image.cols; ++c) {
                map_x.at<float>(r, c) = static_cast<float>(c + alpha * dx.at<float>(r, c));
                map_y.at<float>(r, c) = static_cast<float>(r + alpha * dy.at<float>(r, c));
            }
        ::cv::Mat out;
        ::cv::remap(image, out, map_x, map_y, ::cv::INTER_LINEAR, ::cv::BORDER_REFLECT);
        return out;
    }
};

/// Pixelate: box-filtered down to ⌊f W⌋ × ⌊f H⌋ (at least 1 × 1; PIL's `BOX` = OpenCV's `INTER_AREA`)
/// and back with nearest-neighbour sampling at pixel centres (PIL's `NEAREST` = `INTER_NEAREST_EXACT`).
/// Severities 1–5: f = 0.6, 0.5, 0.4, 0.3, 0.25.
struct pixelate
{
    double factor = 0.6;  ///< f, in (0, 1]

    ::cv::Mat operator()(const ::cv::Mat& image) const
    {
        detail::check_image(image);
        check_arg(factor > 0.0 && factor <= 1.0, "factor", "is " + std::to_string(factor) + " but must be in (0, 1]");
        const ::cv::Size small(std::max(1, static_cast<int>(image.cols * factor)), std::max(1, static_cast<int>(image.rows * factor)));
        ::cv::Mat down, up;
        ::cv::resize(image, down, small, 0, 0, ::cv::INTER_AREA);
        ::cv::resize(down, up, image.size(), 0, 0, ::cv::INTER_NEAREST_EXACT);
        return up;
    }
};

/// JPEG compression: encoded at quality q by OpenCV's libjpeg (4:2:0 chroma, the IJG tables scaled by
/// q, as PIL) and decoded. Severities 1–5: q = 25, 18, 15, 10, 7.
struct jpeg_compression
{
    int quality = 25;  ///< q, in [1, 100]

    ::cv::Mat operator()(const ::cv::Mat& image) const
    {
        detail::check_image(image);
        check_arg(quality >= 1 && quality <= 100, "quality", "is " + std::to_string(quality) + " but must be in [1, 100]");
        std::vector<std::uint8_t> bytes;
        if (!::cv::imencode(".jpg", image, bytes, {::cv::IMWRITE_JPEG_QUALITY, quality}))
            throw io_error("JPEG encoding failed (OpenCV built without libjpeg?)");
        return ::cv::imdecode(bytes, ::cv::IMREAD_UNCHANGED);
    }
};

}  // namespace vita::corrupt
