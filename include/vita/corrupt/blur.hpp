#pragma once
/// @file
/// The blur corruptions of ImageNet-C: defocus (a disk kernel), glass (blur, local pixel shuffle,
/// blur), motion (a one-sided Gaussian line kernel at a random angle) and zoom (the mean of centre
/// zooms). The per-severity values: corruption.hpp.
///
/// @code
/// cv::Mat blurred = vita::corrupt::defocus_blur{6, 0.5}(image);          // severity 3
/// cv::Mat moved = vita::corrupt::motion_blur{15, 8}.at_angle(image, 30.0);
/// @endcode
///
/// Reference: Hendrycks & Dietterich, ICLR 2019; github.com/bethgelab/imagecorruptions
/// (`imagecorruptions/corruptions.py`). Differences from the reference: docs/corruptions.md.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <vita/core/check.hpp>
#include <vita/corrupt/detail/image.hpp>
#include <vita/corrupt/detail/random.hpp>

namespace vita::corrupt {

namespace detail {

/// `skimage.filters.gaussian(x, sigma)`: a Gaussian of standard deviation σ truncated at
/// round(4σ) pixels, edges replicated (skimage's mode 'nearest').
inline ::cv::Mat gaussian_filter(const ::cv::Mat& x, double sigma)
{
    const int r = static_cast<int>(4.0 * sigma + 0.5);
    ::cv::Mat out;
    ::cv::GaussianBlur(x, out, ::cv::Size(2 * r + 1, 2 * r + 1), sigma, sigma, ::cv::BORDER_REPLICATE);
    return out;
}

/// The motion blur of ImageMagick's `MotionBlurImage` (which the reference calls through Wand) on
/// a float image: \f$ y(p) = \sum_{i<w} k_i\, x(p - d_i) \f$ with w = 2r + 1 taps,
/// \f$ k_i \propto e^{-i^2 / 2\sigma^2} \f$ normalised over the taps, and the integer offsets
/// \f$ d_i = -(\lceil i \sin a - \tfrac12 \rceil, \lceil i \cos a - \tfrac12 \rceil) \f$ (rows, columns);
/// edges replicated. Taps whose offset leaves the image are dropped, as in the reference.
inline ::cv::Mat motion_blur_unit(const ::cv::Mat& x, int radius, double sigma, double angle_degrees)
{
    const int width = 2 * radius + 1;
    const double a = angle_degrees * 3.141592653589793 / 180.0;
    double norm = 0.0;
    for (int i = 0; i < width; ++i)
        norm += std::exp(-0.5 * i * i / (sigma * sigma));
    const int pad = width - 1;
    ::cv::Mat padded;
    ::cv::copyMakeBorder(x, padded, pad, pad, pad, pad, ::cv::BORDER_REPLICATE);
    ::cv::Mat acc = ::cv::Mat::zeros(x.size(), x.type());
    for (int i = 0; i < width; ++i) {
        const int dy = -static_cast<int>(std::ceil(i * std::sin(a) - 0.5));
        const int dx = -static_cast<int>(std::ceil(i * std::cos(a) - 0.5));
        if (std::abs(dy) >= x.rows || std::abs(dx) >= x.cols)
            break;
        const double k = std::exp(-0.5 * i * i / (sigma * sigma)) / norm;
        ::cv::scaleAdd(padded(::cv::Rect(pad - dx, pad - dy, x.cols, x.rows)), k, acc, acc);
    }
    return acc;
}

/// The reference's `clipped_zoom`: the centre crop of ceil(H/z) × ceil(W/z) pixels scaled by z with
/// bilinear interpolation on scipy's corner-aligned grid (`scipy.ndimage.zoom(order=1)`: output
/// pixel o samples the crop at o · (n_in − 1)/(n_out − 1), n_out = round(n_in · z)), cut to H × W.
/// OpenCV's warp resolves positions to 1/32 pixel.
inline ::cv::Mat clipped_zoom(const ::cv::Mat& x, double zoom)
{
    auto axis = [zoom](int n) {
        const int crop = static_cast<int>(std::ceil(n / zoom));
        const int top = (n - crop) / 2;
        const double zoomed = std::nearbyint(crop * zoom);
        return std::pair<double, double>{zoomed > 1 ? (crop - 1) / (zoomed - 1) : 0.0, top};
    };
    const auto [sy, ty] = axis(x.rows);
    const auto [sx, tx] = axis(x.cols);
    const ::cv::Matx23d to_source(sx, 0, tx, 0, sy, ty);
    ::cv::Mat out;
    ::cv::warpAffine(x, out, to_source, x.size(), ::cv::INTER_LINEAR | ::cv::WARP_INVERSE_MAP, ::cv::BORDER_REPLICATE);
    return out;
}

}  // namespace detail

/// Defocus blur: \f$ y = x * (D_r * G_s) \f$, the normalised disk \f$ D_r = [i^2 + j^2 \le r^2] \f$ on a
/// (2·max(r, 8) + 1)² grid, anti-aliased by a Gaussian of σ = s (3×3 for r <= 8, else 5×5);
/// borders reflected (OpenCV's default, as the reference's `cv2.filter2D`).
/// Severities 1–5: (r, s) = (3, 0.1), (4, 0.5), (6, 0.5), (8, 0.5), (10, 0.5).
struct defocus_blur
{
    int radius = 3;           ///< r, disk radius in pixels, >= 1
    double alias_blur = 0.1;  ///< s, σ of the anti-aliasing Gaussian, > 0

    /// The anti-aliased disk kernel (sums to 1).
    ::cv::Mat kernel() const
    {
        check_arg(radius >= 1, "radius", "is " + std::to_string(radius) + " but must be >= 1");
        check_greater(alias_blur, 0.0, "alias_blur");
        const int half = std::max(radius, 8);
        ::cv::Mat disk(2 * half + 1, 2 * half + 1, CV_32F);
        for (int i = -half; i <= half; ++i)
            for (int j = -half; j <= half; ++j)
                disk.at<float>(i + half, j + half) = i * i + j * j <= radius * radius ? 1.0f : 0.0f;
        disk /= ::cv::sum(disk)[0];
        const int k = radius <= 8 ? 3 : 5;
        ::cv::Mat smooth;
        ::cv::GaussianBlur(disk, smooth, ::cv::Size(k, k), alias_blur);
        return smooth;
    }

    ::cv::Mat operator()(const ::cv::Mat& image) const
    {
        detail::check_image(image);
        ::cv::Mat out;
        ::cv::filter2D(detail::to_unit(image), out, -1, kernel());
        return detail::from_unit(out);
    }
};

/// Glass blur: \f$ y = G_\sigma * \mathrm{shuffle}(\lfloor 255\, G_\sigma * x + 10^{-3} \rfloor / 255) \f$ (the 10⁻³
/// keeps float rounding from truncating an exact integer to the one below), where the
/// shuffle visits the pixels (h, w) with δ < h <= H − δ and δ < w <= W − δ, bottom-right to top-left, `iterations`
/// times, and swaps each with (h + dy, w + dx), dx, dy uniform integers in [−δ, δ) (numpy's `randint`).
/// \f$G_\sigma\f$ is `skimage.filters.gaussian`. Severities 1–5: (σ, δ, iterations) = (0.7, 1, 2),
/// (0.9, 2, 1), (1, 2, 3), (1.1, 3, 2), (1.5, 4, 2).
struct glass_blur
{
    double sigma = 0.7;  ///< σ of both Gaussian blurs, > 0
    int max_delta = 1;   ///< δ, the largest displacement of a swap, >= 1
    int iterations = 2;  ///< shuffle passes, >= 0

    ::cv::Mat operator()(const ::cv::Mat& image, std::uint64_t seed) const
    {
        detail::check_image(image);
        check_greater(sigma, 0.0, "sigma");
        check_arg(max_delta >= 1, "max_delta", "is " + std::to_string(max_delta) + " but must be >= 1");
        check_arg(iterations >= 0, "iterations", "is " + std::to_string(iterations) + " but must be >= 0");
        // The reference truncates the first blur to uint8 (np.uint8) before shuffling.
        const ::cv::Mat blurred = detail::gaussian_filter(detail::to_unit(image), sigma);
        ::cv::Mat shuffled(blurred.size(), image.type());
        for (int r = 0; r < shuffled.rows; ++r)
            for (int c = 0; c < shuffled.cols * shuffled.channels(); ++c)
                shuffled.ptr<std::uint8_t>(r)[c] = static_cast<std::uint8_t>(  // truncation, as np.uint8,
                    std::min(255.0f, 255.0f * blurred.ptr<float>(r)[c] + 1e-3f));   // of float-exact integers too
        const int d = max_delta, rows = shuffled.rows, cols = shuffled.cols, cn = shuffled.channels();
        const std::uint64_t key = detail::stream_key(seed, 0);
        for (int it = 0; it < iterations; ++it)
            for (int h = rows - d; h > d; --h)
                for (int w = cols - d; w > d; --w) {
                    const std::uint64_t bits =
                        detail::bits_at(key, (static_cast<std::uint64_t>(it) * rows + h) * cols + w);
                    const long dx = detail::integer_from(static_cast<std::uint32_t>(bits >> 32), -d, d);
                    const long dy = detail::integer_from(static_cast<std::uint32_t>(bits), -d, d);
                    std::uint8_t* p = shuffled.ptr<std::uint8_t>(h) + w * cn;
                    std::uint8_t* q = shuffled.ptr<std::uint8_t>(h + dy) + (w + dx) * cn;
                    std::swap_ranges(p, p + cn, q);
                }
        return detail::from_unit(detail::gaussian_filter(detail::to_unit(shuffled), sigma));
    }
};

/// Motion blur: the ImageMagick line kernel of `detail::motion_blur_unit` (radius r, σ) at an angle
/// drawn uniformly from [−45°, 45°) per seed. Severities 1–5: (r, σ) = (10, 3), (15, 5), (15, 8),
/// (15, 12), (20, 15).
struct motion_blur
{
    int radius = 10;     ///< r: the kernel has 2r + 1 taps, >= 0
    double sigma = 3.0;  ///< σ of the tap weights in pixels, > 0

    ::cv::Mat operator()(const ::cv::Mat& image, std::uint64_t seed) const
    {
        return at_angle(image, -45.0 + 90.0 * detail::uniform_at(detail::stream_key(seed, 0), 0));
    }

    /// The blur along `angle_degrees` (0 = the blur trails to the left, 90 = upwards).
    ::cv::Mat at_angle(const ::cv::Mat& image, double angle_degrees) const
    {
        detail::check_image(image);
        check_arg(radius >= 0, "radius", "is " + std::to_string(radius) + " but must be >= 0");
        check_greater(sigma, 0.0, "sigma");
        return detail::from_unit(detail::motion_blur_unit(detail::to_unit(image), radius, sigma, angle_degrees));
    }
};

/// Zoom blur: \f$ y = \big(x + \sum_{k<n} Z_{1 + k s}(x)\big) / (n + 1) \f$ with \f$Z_z\f$ the
/// reference's centre zoom by z (`detail::clipped_zoom`). Severities 1–5: (s, n) = (0.01, 12),
/// (0.01, 16), (0.02, 11), (0.02, 13), (0.03, 11): the lengths of the reference's
/// `np.arange(1, 1.11, 0.01)`, … (the first ends at 1.11, a floating-point artefact kept as published).
struct zoom_blur
{
    double step = 0.01;  ///< s, the zoom increment between layers, > 0
    int layers = 12;     ///< n, zooms 1, 1 + s, …, 1 + (n − 1)s, >= 1

    ::cv::Mat operator()(const ::cv::Mat& image) const
    {
        detail::check_image(image);
        check_greater(step, 0.0, "step");
        check_arg(layers >= 1, "layers", "is " + std::to_string(layers) + " but must be >= 1");
        const ::cv::Mat x = detail::to_unit(image);
        ::cv::Mat sum = x.clone();
        for (int k = 0; k < layers; ++k)
            sum += detail::clipped_zoom(x, 1.0 + k * step);
        return detail::from_unit(sum / (layers + 1));
    }
};

}  // namespace vita::corrupt
