#pragma once
/// @file
/// SAM2's training augmentations for one sample, and the plain square resize of evaluation.
///
/// The SAM2 fine-tuning configs (facebookresearch/sam2 `sam2/configs/sam2.1_training/`, and the
/// SAM-TP/GeNIE configs that ViTA builds on, shared/reference/sam2-notes.md §4) chain:
/// horizontal flip (p = 0.5) → RandomAffine(degrees = 25, shear = 20, bilinear) → square resize →
/// ColorJitter(brightness 0.1, contrast 0.03, saturation 0.03, hue none) → RandomGrayscale(p = 0.05)
/// → a second, per-frame ColorJitter(0.1, 0.05, 0.05). Here the geometric part (flip, affine,
/// resize) is one affine warp, so the image is interpolated once instead of twice; the
/// photometric part is one jitter (the second jitter of the video configs acts per frame and is
/// left out for single images: set the options wider to approximate it) and the greyscale draw.
///
/// Geometry, in pixel-centre coordinates (centre c = ((W−1)/2, (H−1)/2)): a point p of the input
/// goes to
/// \f[ p' = R_{S}\big(c + s\,\mathrm{Rot}(\theta)\,\mathrm{Sh}_x(\varphi)\,(F p - c)\big),\qquad
///     \mathrm{Sh}_x(\varphi) = \begin{pmatrix}1 & \tan\varphi\\ 0 & 1\end{pmatrix}, \f]
/// with F the mirror x → W−1−x (probability `flip`), θ ~ U[−rotation_deg, rotation_deg],
/// φ ~ U[−shear_deg, shear_deg] (torchvision's single-number shear: x shear only), s ~
/// U[scale_min, scale_max], and R_S the square resize to `size` × `size` with the pixel-area
/// convention x' = (x + ½)·S/W − ½. Maps: image bilinear with black outside (torchvision's fill
/// 0); label nearest with 255 (ignore) outside; depth, slope and elevation nearest with NaN
/// outside. Nearest for the float maps because bilinear would blend depth across occlusion
/// edges into values that lie on no surface and would spread NaN (and a risk stays a value that
/// the labeler produced).
///
/// Photometric (image only, in [0, 1]), in a random order as torchvision's ColorJitter:
/// brightness x·b, contrast m + c(x − m) with m the mean luma, saturation y + a(x − y) with y
/// the pixel's luma, hue rotation by h turns (HSV); b ~ U[max(0, 1−brightness), 1+brightness],
/// c, a likewise, h ~ U[−hue, hue]; each result clamped to [0, 1]. Then, with probability
/// `grayscale`, x = y = 0.299 R + 0.587 G + 0.114 B (ITU-R 601 luma) in every channel.
///
/// Randomness: one `vita::random_stream(seed)`, drawn in a fixed order, so a seed gives the same
/// bytes on any machine and thread.
///
/// @code
/// auto s = vita::data::augment(d.load(i), {}, vita::data::sample_seed(seed, epoch, i));
/// auto e = vita::data::resize_to(d.load(i), 256);
/// @endcode

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <vita/core/error.hpp>
#include <vita/core/random.hpp>
#include <vita/data/sample.hpp>

namespace vita::data {

/// The augmentation parameters; defaults are SAM2's (see the file comment).
struct augment_options
{
    int size = 256;                      ///< output side (square resize, the model's input); > 0
    double flip = 0.5;                   ///< horizontal flip probability, in [0, 1]
    double rotation_deg = 25;            ///< rotation θ ~ U[−x, x] degrees, ≥ 0
    double shear_deg = 20;               ///< x shear φ ~ U[−x, x] degrees, in [0, 80]
    double scale_min = 1, scale_max = 1; ///< isotropic scale s ~ U[min, max], 0 < min ≤ max (SAM2: none)
    double brightness = 0.1;             ///< ≥ 0
    double contrast = 0.03;              ///< ≥ 0
    double saturation = 0.03;            ///< ≥ 0
    double hue = 0;                      ///< in [0, 0.5] turns (SAM2: none)
    double grayscale = 0.05;             ///< greyscale probability, in [0, 1]
};

/// Throws `argument_error` naming the first option out of its range.
inline void check(const augment_options& o)
{
    const auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
    const auto fail = [](const char* name, double v, const char* range) {
        throw argument_error("augment option '" + std::string(name) + "' is " + std::to_string(v) + " but must be " + range);
    };
    if (o.size <= 0)
        fail("size", o.size, "> 0");
    if (!in(o.flip, 0, 1))
        fail("flip", o.flip, "in [0, 1]");
    if (!in(o.rotation_deg, 0, 180))
        fail("rotation_deg", o.rotation_deg, "in [0, 180]");
    if (!in(o.shear_deg, 0, 80))
        fail("shear_deg", o.shear_deg, "in [0, 80]");
    if (!(o.scale_min > 0) || !in(o.scale_max, o.scale_min, 1e6))
        fail("scale_min", o.scale_min, "> 0 and <= scale_max");
    if (!in(o.brightness, 0, 1e6))
        fail("brightness", o.brightness, ">= 0");
    if (!in(o.contrast, 0, 1e6))
        fail("contrast", o.contrast, ">= 0");
    if (!in(o.saturation, 0, 1e6))
        fail("saturation", o.saturation, ">= 0");
    if (!in(o.hue, 0, 0.5))
        fail("hue", o.hue, "in [0, 0.5]");
    if (!in(o.grayscale, 0, 1))
        fail("grayscale", o.grayscale, "in [0, 1]");
}

namespace detail {

inline constexpr double pi = 3.14159265358979323846;

/// The forward 2 × 3 affine map of the file comment.
inline ::cv::Matx23d geometric_map(int rows, int cols, int size, bool flip, double theta_deg, double shear_deg, double scale)
{
    const double cx = (cols - 1) / 2.0, cy = (rows - 1) / 2.0;
    const double t = theta_deg * detail::pi / 180.0, k = std::tan(shear_deg * detail::pi / 180.0);
    const double ct = std::cos(t), st = std::sin(t);
    // A = s·Rot(θ)·Sh_x(φ)
    const double a00 = scale * ct, a01 = scale * (ct * k - st), a10 = scale * st, a11 = scale * (st * k + ct);
    // F p: x → (W−1) − x
    const double f0 = flip ? -1.0 : 1.0, f2 = flip ? cols - 1.0 : 0.0;
    // q = c + A (F p − c)
    const double m00 = a00 * f0, m01 = a01, m02 = cx + a00 * (f2 - cx) + a01 * (-cy);
    const double m10 = a10 * f0, m11 = a11, m12 = cy + a10 * (f2 - cx) + a11 * (-cy);
    // R_S: x' = (x + ½)·S/W − ½
    const double sx = static_cast<double>(size) / cols, sy = static_cast<double>(size) / rows;
    return {sx * m00, sx * m01, sx * (m02 + 0.5) - 0.5, sy * m10, sy * m11, sy * (m12 + 0.5) - 0.5};
}

inline ::cv::Mat warp(const ::cv::Mat& m, const ::cv::Matx23d& map, int size, int interpolation, const ::cv::Scalar& border)
{
    if (m.empty())
        return {};
    ::cv::Mat out;
    ::cv::warpAffine(m, out, ::cv::Mat(map), {size, size}, interpolation, ::cv::BORDER_CONSTANT, border);
    return out;
}

/// Every map of `s` through the forward map `map` to size × size.
inline sample warp_sample(const sample& s, const ::cv::Matx23d& map, int size)
{
    const double nan = std::numeric_limits<double>::quiet_NaN();
    sample out;
    out.id = s.id;
    out.image = warp(s.image, map, size, ::cv::INTER_LINEAR, ::cv::Scalar::all(0));
    out.label = warp(s.label, map, size, ::cv::INTER_NEAREST, ::cv::Scalar::all(label_value::ignore));
    out.depth = warp(s.depth, map, size, ::cv::INTER_NEAREST, ::cv::Scalar::all(nan));
    out.slope = warp(s.slope, map, size, ::cv::INTER_NEAREST, ::cv::Scalar::all(nan));
    out.elevation = warp(s.elevation, map, size, ::cv::INTER_NEAREST, ::cv::Scalar::all(nan));
    return out;
}

inline void check_input(const sample& s)
{
    if (s.image.empty() || s.image.type() != CV_8UC3)
        throw argument_error("sample '" + s.id + "' has no CV_8UC3 image to augment");
    const auto same = [&](const ::cv::Mat& m, const char* name, int type) {
        if (!m.empty() && (m.rows != s.image.rows || m.cols != s.image.cols || m.type() != type))
            throw argument_error("sample '" + s.id + "': map '" + name + "' is " + std::to_string(m.rows) + " x " +
                                 std::to_string(m.cols) + " of type " + std::to_string(m.type()) + "; expected " +
                                 std::to_string(s.image.rows) + " x " + std::to_string(s.image.cols) + " of type " +
                                 std::to_string(type));
    };
    same(s.label, "label", CV_8UC1);
    same(s.depth, "depth", CV_32FC1);
    same(s.slope, "slope", CV_32FC1);
    same(s.elevation, "elevation", CV_32FC1);
}

inline float luma(float r, float g, float b) { return 0.299f * r + 0.587f * g + 0.114f * b; }
inline float clamp01(float v) { return std::min(1.0f, std::max(0.0f, v)); }

/// Rotates the hue of (r, g, b) in [0, 1] by `turns` (HSV hexcone model).
inline void rotate_hue(float& r, float& g, float& b, float turns)
{
    const float mx = std::max({r, g, b}), mn = std::min({r, g, b}), chroma = mx - mn;
    if (chroma <= 0.0f)
        return;
    float h;  // in [0, 6)
    if (mx == r)
        h = std::fmod((g - b) / chroma + 6.0f, 6.0f);
    else if (mx == g)
        h = (b - r) / chroma + 2.0f;
    else
        h = (r - g) / chroma + 4.0f;
    h = std::fmod(h + 6.0f * turns + 12.0f, 6.0f);
    const float x = chroma * (1.0f - std::fabs(std::fmod(h, 2.0f) - 1.0f));
    float rr = 0, gg = 0, bb = 0;
    switch (static_cast<int>(h)) {
    case 0: rr = chroma, gg = x; break;
    case 1: rr = x, gg = chroma; break;
    case 2: gg = chroma, bb = x; break;
    case 3: gg = x, bb = chroma; break;
    case 4: rr = x, bb = chroma; break;
    default: rr = chroma, bb = x; break;
    }
    r = rr + mn, g = gg + mn, b = bb + mn;
}

/// The photometric draws of one sample.
struct photometric
{
    float brightness, contrast, saturation, hue;
    std::array<int, 4> order;  ///< 0 brightness, 1 contrast, 2 saturation, 3 hue
    bool grayscale;

    bool is_identity() const
    {
        return brightness == 1.0f && contrast == 1.0f && saturation == 1.0f && hue == 0.0f && !grayscale;
    }

    void apply(::cv::Mat& rgb) const  // CV_8UC3, in place
    {
        if (is_identity())
            return;
        ::cv::Mat f;
        rgb.convertTo(f, CV_32FC3, 1.0 / 255.0);
        const auto pixels = [&](auto op) {
            for (int r = 0; r < f.rows; ++r) {
                auto* p = f.ptr<::cv::Vec3f>(r);
                for (int c = 0; c < f.cols; ++c)
                    op(p[c][0], p[c][1], p[c][2]);
            }
        };
        for (int step : order) {
            if (step == 0 && brightness != 1.0f)
                pixels([&](float& r, float& g, float& b) {
                    r = clamp01(r * brightness), g = clamp01(g * brightness), b = clamp01(b * brightness);
                });
            if (step == 1 && contrast != 1.0f) {
                double sum = 0.0;  // the mean luma, accumulated in double
                pixels([&](float& r, float& g, float& b) { sum += luma(r, g, b); });
                const auto m = static_cast<float>(sum / static_cast<double>(f.total()));
                pixels([&](float& r, float& g, float& b) {
                    r = clamp01(m + contrast * (r - m)), g = clamp01(m + contrast * (g - m)), b = clamp01(m + contrast * (b - m));
                });
            }
            if (step == 2 && saturation != 1.0f)
                pixels([&](float& r, float& g, float& b) {
                    const float y = luma(r, g, b);
                    r = clamp01(y + saturation * (r - y)), g = clamp01(y + saturation * (g - y)), b = clamp01(y + saturation * (b - y));
                });
            if (step == 3 && hue != 0.0f)
                pixels([&](float& r, float& g, float& b) { rotate_hue(r, g, b, hue); });
        }
        if (grayscale)
            pixels([&](float& r, float& g, float& b) { r = g = b = luma(r, g, b); });
        f.convertTo(rgb, CV_8UC3, 255.0);  // rounds to nearest and saturates
    }
};

}  // namespace detail

/// The augmented copy of `s` (size × size; see the file comment). Deterministic in `seed`.
/// Throws `argument_error` for invalid options or a sample whose maps disagree with its image.
inline sample augment(const sample& s, const augment_options& o, std::uint64_t seed)
{
    check(o);
    detail::check_input(s);
    vita::random_stream rng(seed);
    // every draw is made whatever the options, so changing one option leaves the others' draws alone
    const bool flip = rng.bernoulli(o.flip);
    const double theta = rng.uniform(-o.rotation_deg, o.rotation_deg);
    const double shear = rng.uniform(-o.shear_deg, o.shear_deg);
    const double scale = rng.uniform(o.scale_min, o.scale_max);
    detail::photometric p{};
    p.brightness = static_cast<float>(rng.uniform(std::max(0.0, 1.0 - o.brightness), 1.0 + o.brightness));
    p.contrast = static_cast<float>(rng.uniform(std::max(0.0, 1.0 - o.contrast), 1.0 + o.contrast));
    p.saturation = static_cast<float>(rng.uniform(std::max(0.0, 1.0 - o.saturation), 1.0 + o.saturation));
    p.hue = static_cast<float>(rng.uniform(-o.hue, o.hue));
    p.order = {0, 1, 2, 3};
    for (int i = 3; i > 0; --i)
        std::swap(p.order[i], p.order[rng.integer(0, i)]);
    p.grayscale = rng.bernoulli(o.grayscale);

    sample out = detail::warp_sample(s, detail::geometric_map(s.image.rows, s.image.cols, o.size, flip, theta, shear, scale), o.size);
    p.apply(out.image);
    return out;
}

/// `s` resized to size × size without any random transform (evaluation): the image bilinear,
/// the label and the float maps nearest (the same warp as `augment`).
inline sample resize_to(const sample& s, int size)
{
    if (size <= 0)
        throw argument_error("argument 'size' is " + std::to_string(size) + " but must be > 0");
    detail::check_input(s);
    return detail::warp_sample(s, detail::geometric_map(s.image.rows, s.image.cols, size, false, 0, 0, 1), size);
}

}  // namespace vita::data
