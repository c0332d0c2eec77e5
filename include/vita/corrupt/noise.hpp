#pragma once
/// @file
/// The noise corruptions of ImageNet-C: Gaussian, shot (Poisson) and impulse (salt-and-pepper)
/// noise, drawn independently for every channel value from counter-based streams, so an output is
/// a pure function of (image, parameters, seed). The per-severity values: corruption.hpp.
///
/// @code
/// cv::Mat noisy = vita::corrupt::gaussian_noise{0.18}(image, seed);   // severity 3
/// @endcode
///
/// Reference: D. Hendrycks, T. Dietterich, "Benchmarking Neural Network Robustness to Common
/// Corruptions and Perturbations", ICLR 2019; the parameters of github.com/bethgelab/imagecorruptions
/// (`imagecorruptions/corruptions.py`). Differences from the reference: docs/corruptions.md.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include <vita/config.hpp>
#include <vita/core/check.hpp>
#include <vita/core/isa.hpp>
#include <vita/corrupt/detail/image.hpp>
#include <vita/corrupt/detail/random.hpp>

namespace vita::corrupt {

/// Additive Gaussian noise: \f$ y = \mathrm{clip}(x + \sigma z, 0, 1),\ z \sim \mathcal N(0, 1) \f$
/// with x = image / 255, per channel value. Severities 1–5: σ = 0.08, 0.12, 0.18, 0.26, 0.38.
struct gaussian_noise
{
    double sigma = 0.08;  ///< standard deviation in units of the full range, >= 0

    ::cv::Mat operator()(const ::cv::Mat& image, std::uint64_t seed) const
    {
        detail::check_image(image);
        check_at_least(sigma, 0.0, "sigma");
        // One pass on the 0–255 scale, a block of deviates at a time: round(clip(255 x + 255 σ z)).
        const ::cv::Mat src = image.isContinuous() ? image : image.clone();
        ::cv::Mat out(src.size(), src.type());
        const std::uint64_t key = detail::stream_key(seed, 0);
        const double scale = 255.0 * sigma;
        const detail::ziggurat_tables& z = detail::ziggurat_tables::get();
        const std::size_t n = src.total() * src.channels();
        isa::run([&]() VITA_INLINE_LAMBDA {
            const std::uint8_t* in = src.ptr<std::uint8_t>();  // locals: the 8-bit stores could alias captures
            std::uint8_t* o = out.ptr<std::uint8_t>();
            double noise[detail::normal_block];
            for (std::size_t first = 0; first < n; first += detail::normal_block) {
                const std::size_t count = std::min(detail::normal_block, n - first);
                detail::scaled_normals(z, key, first, count, scale, noise);
                for (std::size_t i = 0; i < count; ++i)
                    o[first + i] = detail::round_to_u8(in[first + i] + noise[i]);
            }
        });
        return out;
    }
};

/// Shot noise: \f$ y = \mathrm{clip}(k / c, 0, 1),\ k \sim \mathrm{Poisson}(c\,x) \f$ with x = image / 255:
/// a sensor that counts c photons at full intensity. Severities 1–5: c = 60, 25, 12, 5, 3.
///
/// Sampled by inversion of the Poisson CDF, tabulated once per call for each of the 256 input values
/// (so the cost does not grow with c) with a guide table of 64 entries per value (indexed search,
/// H. C. Chen, Y. Asau, 1974) to start the scan next to the answer; counts k >= c all saturate to
/// 255 and share one table entry.
struct shot_noise
{
    double photons = 60.0;  ///< c, photons at full intensity, > 0 (fewer = noisier)

    ::cv::Mat operator()(const ::cv::Mat& image, std::uint64_t seed) const
    {
        detail::check_image(image);
        check_greater(photons, 0.0, "photons");
        // cdf[v·K + k] = P(X <= k) for X ~ Poisson(v / 255 · c), k < K = ceil(c); beyond, the output is 255.
        const int counts = static_cast<int>(std::ceil(photons));
        constexpr int guides = 64;
        std::vector<double> cdf(256 * static_cast<std::size_t>(counts));
        std::vector<int> guide(256 * guides);  // guide[v·64 + g] = the first k with cdf > g / 64 (or K)
        for (int v = 0; v < 256; ++v) {
            double* row = cdf.data() + static_cast<std::size_t>(v) * counts;
            const double lambda = v / 255.0 * photons;
            double p = std::exp(-lambda), sum = 0.0;
            for (int k = 0; k < counts; ++k) {
                sum += p;
                row[k] = sum;
                p *= lambda / (k + 1);
            }
            for (int g = 0, k = 0; g < guides; ++g) {
                while (k < counts && row[k] <= g / static_cast<double>(guides))
                    ++k;
                guide[v * guides + g] = k;
            }
        }
        std::vector<std::uint8_t> level(static_cast<std::size_t>(counts) + 1, 255);
        for (int k = 0; k < counts; ++k)
            level[k] = ::cv::saturate_cast<std::uint8_t>(k * 255.0 / photons);
        const ::cv::Mat src = image.isContinuous() ? image : image.clone();
        ::cv::Mat out(src.size(), src.type());
        const std::uint8_t* in = src.ptr<std::uint8_t>();
        std::uint8_t* o = out.ptr<std::uint8_t>();
        const std::uint64_t key = detail::stream_key(seed, 0);
        const std::size_t n = src.total() * src.channels();
        for (std::size_t i = 0; i < n; ++i) {
            const double* row = cdf.data() + static_cast<std::size_t>(in[i]) * counts;
            const double u = detail::uniform_at(key, i);
            int k = guide[in[i] * guides + static_cast<int>(u * guides)];
            while (k < counts && row[k] <= u)
                ++k;
            o[i] = level[static_cast<std::size_t>(k)];
        }
        return out;
    }
};

/// Salt-and-pepper noise (`skimage.util.random_noise(mode='s&p')`): each channel value becomes 0 with
/// probability a/2, 255 with probability a/2, and stays otherwise. Severities 1–5: a = 0.03, 0.06,
/// 0.09, 0.17, 0.27.
struct impulse_noise
{
    double amount = 0.03;  ///< a, the share of replaced values, in [0, 1]

    ::cv::Mat operator()(const ::cv::Mat& image, std::uint64_t seed) const
    {
        detail::check_image(image);
        check_arg(amount >= 0.0 && amount <= 1.0, "amount", "is " + std::to_string(amount) + " but must be in [0, 1]");
        const ::cv::Mat src = image.isContinuous() ? image : image.clone();
        ::cv::Mat out(src.size(), src.type());
        const std::uint8_t* in = src.ptr<std::uint8_t>();
        std::uint8_t* o = out.ptr<std::uint8_t>();
        const std::uint64_t key = detail::stream_key(seed, 0);
        const std::size_t n = src.total() * src.channels();
        for (std::size_t i = 0; i < n; ++i) {
            const double u = detail::uniform_at(key, i);
            o[i] = u < 0.5 * amount ? 0 : u < amount ? 255 : in[i];
        }
        return out;
    }
};

}  // namespace vita::corrupt
