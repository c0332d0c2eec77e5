#pragma once
/// @file
/// The weather corruptions of ImageNet-C: snow (a streaked, zoomed noise layer), frost (an ice
/// texture blended in), fog (a plasma fractal added and renormalised) and brightness (HSV value
/// raised). The per-severity values: corruption.hpp.
///
/// @code
/// cv::Mat foggy = vita::corrupt::fog{2.5, 1.7}(image, seed);   // severity 3
/// @endcode
///
/// Reference: Hendrycks & Dietterich, ICLR 2019; github.com/bethgelab/imagecorruptions
/// (`imagecorruptions/corruptions.py`). Differences from the reference: docs/corruptions.md.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <vita/config.hpp>
#include <vita/core/check.hpp>
#include <vita/core/isa.hpp>
#include <vita/corrupt/blur.hpp>
#include <vita/corrupt/detail/image.hpp>
#include <vita/corrupt/detail/random.hpp>
#include <vita/corrupt/frost_texture.hpp>
#include <vita/corrupt/plasma.hpp>

namespace vita::corrupt {

/// Snow. A layer \f$ s \sim \mathcal N(\mu, \sigma_s) \f$ per pixel is zoomed by z (`detail::clipped_zoom`),
/// zeroed below the threshold t, clipped to [0, 1], motion-blurred (radius r, σ_b, angle uniform in
/// [−135°, −45°)) and rounded to 1/255; then
/// \f[ x' = b\,x + (1 - b)\max(x, 1.5\,\mathrm{gray}(x) + 0.5),\qquad y = \mathrm{clip}(x' + s + \mathrm{rot}_{180}(s), 0, 1) \f]
/// (gray = the luma of BGR, or x itself for one channel).
/// Severities 1–5: (μ, σ_s, z, t, r, σ_b, b) = (0.1, 0.3, 3, 0.5, 10, 4, 0.8), (0.2, 0.3, 2, 0.5, 12, 4, 0.7),
/// (0.55, 0.3, 4, 0.9, 12, 8, 0.7), (0.55, 0.3, 4.5, 0.85, 12, 8, 0.65), (0.55, 0.3, 2.5, 0.85, 12, 12, 0.55).
struct snow
{
    double mean = 0.1;         ///< μ of the flake layer
    double stddev = 0.3;       ///< σ_s of the flake layer, >= 0
    double zoom = 3.0;         ///< z, flake size, >= 1
    double threshold = 0.5;    ///< t, layer values below it are no flake
    int blur_radius = 10;      ///< r of the flakes' motion blur, >= 0
    double blur_sigma = 4.0;   ///< σ_b of the flakes' motion blur, > 0
    double blend = 0.8;        ///< b, weight of the image against its whitened copy, in [0, 1]

    ::cv::Mat operator()(const ::cv::Mat& image, std::uint64_t seed) const
    {
        detail::check_image(image);
        check_at_least(stddev, 0.0, "stddev");
        check_at_least(zoom, 1.0, "zoom");
        check_arg(blur_radius >= 0, "blur_radius", "is " + std::to_string(blur_radius) + " but must be >= 0");
        check_greater(blur_sigma, 0.0, "blur_sigma");
        check_arg(blend >= 0.0 && blend <= 1.0, "blend", "is " + std::to_string(blend) + " but must be in [0, 1]");
        ::cv::Mat layer(image.size(), CV_32F);
        detail::fill_normal(layer.ptr<float>(), layer.total(), detail::stream_key(seed, 0), mean, stddev);
        layer = detail::clipped_zoom(layer, zoom);
        ::cv::threshold(layer, layer, threshold, 0.0, ::cv::THRESH_TOZERO);  // zero where <= t (the reference: < t)
        layer = ::cv::min(layer, 1.0);
        const double angle = -135.0 + 90.0 * detail::uniform_at(detail::stream_key(seed, 1), 0);
        layer = detail::motion_blur_unit(layer, blur_radius, blur_sigma, angle);
        layer.convertTo(layer, CV_8U, 255.0);  // rounded to 1/255, as the reference
        ::cv::Mat flakes, flipped;
        ::cv::flip(layer, flipped, -1);
        ::cv::add(layer, flipped, flakes, ::cv::noArray(), CV_32F);
        flakes /= 255.0;

        const ::cv::Mat x = detail::to_unit(image);
        ::cv::Mat gray = x;
        if (x.channels() == 3)
            ::cv::cvtColor(x, gray, ::cv::COLOR_BGR2GRAY);
        const ::cv::Mat whitened = gray * 1.5 + 0.5;
        ::cv::Mat out(x.size(), x.type());
        const int cn = x.channels();
        for (int r = 0; r < x.rows; ++r) {
            const float* px = x.ptr<float>(r);
            const float* pw = whitened.ptr<float>(r);
            const float* pf = flakes.ptr<float>(r);
            float* po = out.ptr<float>(r);
            for (int c = 0; c < x.cols; ++c)
                for (int k = 0; k < cn; ++k) {
                    const float v = px[c * cn + k];
                    po[c * cn + k] = static_cast<float>(blend * v + (1.0 - blend) * std::max(v, pw[c])) + pf[c];
                }
        }
        return detail::from_unit(out);
    }
};

/// Frost: \f$ y = \mathrm{clip}(a\,x + b\,F, 0, 255) \f$ on the 0–255 scale, F the procedural ice of
/// `frost_texture` (the reference crops one of six photographs at a random place instead).
/// Severities 1–5: (a, b) = (1, 0.4), (0.8, 0.6), (0.7, 0.7), (0.65, 0.7), (0.6, 0.75).
struct frost
{
    double image_weight = 1.0;  ///< a, >= 0
    double frost_weight = 0.4;  ///< b, >= 0

    ::cv::Mat operator()(const ::cv::Mat& image, std::uint64_t seed) const
    {
        detail::check_image(image);
        check_at_least(image_weight, 0.0, "image_weight");
        check_at_least(frost_weight, 0.0, "frost_weight");
        ::cv::Mat out;
        ::cv::addWeighted(image, image_weight, frost_texture(image.size(), image.channels(), seed), frost_weight, 0.0, out);
        return out;
    }
};

/// Fog: \f$ y = \mathrm{clip}\big((x + a\,p)\, M / (M + a), 0, 1\big) \f$ with M = max x over the image and
/// p the plasma fractal (`plasma_fractal`, decay d) of the next power of two above the longer side,
/// cropped to the image's top-left. Severities 1–5: (a, d) = (1.5, 2), (2, 2), (2.5, 1.7), (2.5, 1.5), (3, 1.4).
///
/// Computed in one float pass over the image on the 0–255 scale, the plasma normalised on the way:
/// 255 y = (255 x + A (m − m_min)) s with m the heights, A = 255 a / (m_max − m_min), s = M / (M + a).
struct fog
{
    double thickness = 1.5;  ///< a, > 0
    double decay = 2.0;      ///< d, the plasma's roughness decay (smaller = rougher), > 0

    ::cv::Mat operator()(const ::cv::Mat& image, std::uint64_t seed) const
    {
        detail::check_image(image);
        check_greater(thickness, 0.0, "thickness");
        check_greater(decay, 0.0, "decay");
        int size = 1;
        while (size < std::max(image.rows, image.cols))
            size *= 2;
        const detail::plasma_heights plasma = detail::diamond_square(size, decay, seed);
        double max_value = 0.0;
        ::cv::minMaxLoc(image.reshape(1), nullptr, &max_value);
        const double m = max_value / 255.0, range = static_cast<double>(plasma.hi) - plasma.lo;
        const auto s = static_cast<float>(m / (m + thickness));
        const auto gain = static_cast<float>(range > 0.0 ? 255.0 * thickness / range : 0.0);  // A
        const float lo = plasma.lo;
        ::cv::Mat out(image.size(), image.type());
        const int cn = image.channels(), values = image.cols * cn;
        std::vector<float> buffer(static_cast<std::size_t>(values));
        isa::run([&]() VITA_INLINE_LAMBDA {
            float* fog_line = buffer.data();  // A (m - m_min), then 255 y: stored, so that no copy fuses a product into an addition
            const int rows = image.rows, cols = image.cols, n = values;  // locals: the 8-bit stores could alias captures
            for (int r = 0; r < rows; ++r) {
                const float* heights = plasma.values.ptr<float>(r);
                if (cn == 1)
                    for (int c = 0; c < cols; ++c)
                        fog_line[c] = gain * (heights[c] - lo);
                else
                    for (int c = 0; c < cols; ++c) {
                        const float f = gain * (heights[c] - lo);
                        fog_line[3 * c] = f;
                        fog_line[3 * c + 1] = f;
                        fog_line[3 * c + 2] = f;
                    }
                const std::uint8_t* in = image.ptr<std::uint8_t>(r);
                for (int j = 0; j < n; ++j)
                    fog_line[j] = (static_cast<float>(in[j]) + fog_line[j]) * s;
                std::uint8_t* o = out.ptr<std::uint8_t>(r);
                for (int j = 0; j < n; ++j)
                    o[j] = detail::round_to_u8(fog_line[j]);
            }
        });
        return out;
    }
};

/// Brightness: the HSV value raised, \f$ V' = \min(V + c, 1) \f$ with hue and saturation kept. With
/// V = max over channels this is exactly \f$ y = x \cdot V'/V \f$ (and y = V' on every channel where
/// V = 0, where skimage's saturation is 0); one channel: \f$ y = \min(x + c, 1) \f$.
/// Severities 1–5: c = 0.1, 0.2, 0.3, 0.4, 0.5.
struct brightness
{
    double shift = 0.1;  ///< c, added to V, in [0, 1]

    ::cv::Mat operator()(const ::cv::Mat& image) const
    {
        detail::check_image(image);
        check_arg(shift >= 0.0 && shift <= 1.0, "shift", "is " + std::to_string(shift) + " but must be in [0, 1]");
        // gain[V] = V'/V on the 0–255 scale; for V = 0 every channel becomes V'.
        float gain[256];
        for (int v = 1; v < 256; ++v)
            gain[v] = static_cast<float>(std::min(v + 255.0 * shift, 255.0) / v);
        const float lift = static_cast<float>(255.0 * shift);
        const ::cv::Mat src = image.isContinuous() ? image : image.clone();
        ::cv::Mat out(src.size(), src.type());
        const std::uint8_t* in = src.ptr<std::uint8_t>();
        std::uint8_t* o = out.ptr<std::uint8_t>();
        const int cn = src.channels();
        const std::size_t n = src.total();
        for (std::size_t i = 0; i < n; ++i) {
            const std::uint8_t* p = in + i * cn;
            const std::uint8_t v = cn == 3 ? std::max({p[0], p[1], p[2]}) : p[0];
            for (int k = 0; k < cn; ++k)
                o[i * cn + k] = ::cv::saturate_cast<std::uint8_t>(v ? p[k] * gain[v] : lift);
        }
        return out;
    }
};

}  // namespace vita::corrupt
