#pragma once
/// @file
/// The 15 corruptions of ImageNet-C (the paper's GOOSE-val-C, Sec. IV-A, Table II) at severities
/// 1–5: their names, the published parameters per severity, the per-image seed, and `apply`.
///
/// @code
/// using namespace vita::corrupt;
/// const auto seed = corruption_seed(/*user seed=*/0, "2022-08-01/000123.png", corruption::fog, 3);
/// cv::Mat foggy = apply(image, corruption::fog, 3, seed);       // = fog{2.5, 1.7}(image, seed)
/// @endcode
///
/// The tables are those of imagecorruptions (github.com/bethgelab/imagecorruptions,
/// `imagecorruptions/corruptions.py`, which generalised ImageNet-C's 224-pixel ones to any size):
/// D. Hendrycks, T. Dietterich, "Benchmarking Neural Network Robustness to Common Corruptions and
/// Perturbations", ICLR 2019:
/// @code
/// @inproceedings{hendrycks2019robustness, title = {Benchmarking Neural Network Robustness to Common
///   Corruptions and Perturbations}, author = {Hendrycks, Dan and Dietterich, Thomas}, booktitle = {ICLR}, year = {2019}}
/// @endcode
/// `apply` has no state: it is safe to call from any number of threads, once per image.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>

#include <opencv2/core.hpp>

#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/core/random.hpp>
#include <vita/corrupt/blur.hpp>
#include <vita/corrupt/detail/image.hpp>
#include <vita/corrupt/digital.hpp>
#include <vita/corrupt/noise.hpp>
#include <vita/corrupt/weather.hpp>

namespace vita::corrupt {

/// The corruptions, in ImageNet-C's order (noise, blur, weather, digital).
enum class corruption
{
    gaussian_noise,
    shot_noise,
    impulse_noise,
    defocus_blur,
    glass_blur,
    motion_blur,
    zoom_blur,
    snow,
    frost,
    fog,
    brightness,
    contrast,
    elastic_transform,
    pixelate,
    jpeg_compression,
};

/// The number of corruptions and of severities.
inline constexpr int corruption_count = 15;
inline constexpr int severity_count = 5;

/// The published parameters of a corruption type at severities 1–5 (`values[severity - 1]`).
/// Specialised below for each corruption; sources in each type's comment.
template <class Corruption>
struct severity_table;

template <> struct severity_table<gaussian_noise> { static constexpr std::array<gaussian_noise, 5> values{{{0.08}, {0.12}, {0.18}, {0.26}, {0.38}}}; };
template <> struct severity_table<shot_noise> { static constexpr std::array<shot_noise, 5> values{{{60}, {25}, {12}, {5}, {3}}}; };
template <> struct severity_table<impulse_noise> { static constexpr std::array<impulse_noise, 5> values{{{0.03}, {0.06}, {0.09}, {0.17}, {0.27}}}; };
template <> struct severity_table<defocus_blur> { static constexpr std::array<defocus_blur, 5> values{{{3, 0.1}, {4, 0.5}, {6, 0.5}, {8, 0.5}, {10, 0.5}}}; };
template <> struct severity_table<glass_blur> { static constexpr std::array<glass_blur, 5> values{{{0.7, 1, 2}, {0.9, 2, 1}, {1.0, 2, 3}, {1.1, 3, 2}, {1.5, 4, 2}}}; };
template <> struct severity_table<motion_blur> { static constexpr std::array<motion_blur, 5> values{{{10, 3}, {15, 5}, {15, 8}, {15, 12}, {20, 15}}}; };
template <> struct severity_table<zoom_blur> { static constexpr std::array<zoom_blur, 5> values{{{0.01, 12}, {0.01, 16}, {0.02, 11}, {0.02, 13}, {0.03, 11}}}; };
template <> struct severity_table<snow>
{
    static constexpr std::array<snow, 5> values{{{0.1, 0.3, 3.0, 0.5, 10, 4, 0.8},
                                                 {0.2, 0.3, 2.0, 0.5, 12, 4, 0.7},
                                                 {0.55, 0.3, 4.0, 0.9, 12, 8, 0.7},
                                                 {0.55, 0.3, 4.5, 0.85, 12, 8, 0.65},
                                                 {0.55, 0.3, 2.5, 0.85, 12, 12, 0.55}}};
};
template <> struct severity_table<frost> { static constexpr std::array<frost, 5> values{{{1.0, 0.4}, {0.8, 0.6}, {0.7, 0.7}, {0.65, 0.7}, {0.6, 0.75}}}; };
template <> struct severity_table<fog> { static constexpr std::array<fog, 5> values{{{1.5, 2.0}, {2.0, 2.0}, {2.5, 1.7}, {2.5, 1.5}, {3.0, 1.4}}}; };
template <> struct severity_table<brightness> { static constexpr std::array<brightness, 5> values{{{0.1}, {0.2}, {0.3}, {0.4}, {0.5}}}; };
template <> struct severity_table<contrast> { static constexpr std::array<contrast, 5> values{{{0.4}, {0.3}, {0.2}, {0.1}, {0.05}}}; };
template <> struct severity_table<elastic_transform>
{
    static constexpr std::array<elastic_transform, 5> values{{{250 * 0.05}, {250 * 0.065}, {250 * 0.085}, {250 * 0.1}, {250 * 0.12}}};
};
template <> struct severity_table<pixelate> { static constexpr std::array<pixelate, 5> values{{{0.6}, {0.5}, {0.4}, {0.3}, {0.25}}}; };
template <> struct severity_table<jpeg_compression> { static constexpr std::array<jpeg_compression, 5> values{{{25}, {18}, {15}, {10}, {7}}}; };

/// True for the corruptions that draw random numbers (their call operator takes a seed).
template <class Corruption>
inline constexpr bool is_random_v = std::is_invocable_v<const Corruption&, const ::cv::Mat&, std::uint64_t>;

namespace detail {

template <class T>
struct type_tag
{
    using type = T;
};

/// Calls `f(type_tag<T>{})` with T the policy type of `c`.
template <class F>
decltype(auto) visit(corruption c, F&& f)
{
    switch (c) {
    case corruption::gaussian_noise: return f(type_tag<gaussian_noise>{});
    case corruption::shot_noise: return f(type_tag<shot_noise>{});
    case corruption::impulse_noise: return f(type_tag<impulse_noise>{});
    case corruption::defocus_blur: return f(type_tag<defocus_blur>{});
    case corruption::glass_blur: return f(type_tag<glass_blur>{});
    case corruption::motion_blur: return f(type_tag<motion_blur>{});
    case corruption::zoom_blur: return f(type_tag<zoom_blur>{});
    case corruption::snow: return f(type_tag<snow>{});
    case corruption::frost: return f(type_tag<frost>{});
    case corruption::fog: return f(type_tag<fog>{});
    case corruption::brightness: return f(type_tag<brightness>{});
    case corruption::contrast: return f(type_tag<contrast>{});
    case corruption::elastic_transform: return f(type_tag<elastic_transform>{});
    case corruption::pixelate: return f(type_tag<pixelate>{});
    case corruption::jpeg_compression: return f(type_tag<jpeg_compression>{});
    }
    throw argument_error("argument 'corruption' is " + std::to_string(static_cast<int>(c)) +
                         ", not one of the 15 corruptions");
}

inline constexpr std::array<const char*, corruption_count> corruption_names{
    "gaussian_noise", "shot_noise", "impulse_noise", "defocus_blur", "glass_blur",
    "motion_blur",    "zoom_blur",  "snow",          "frost",        "fog",
    "brightness",     "contrast",   "elastic_transform", "pixelate", "jpeg_compression"};

/// FNV-1a, 64 bits (Fowler, Noll, Vo): h = (h ⊕ byte) · 0x100000001b3 from 0xcbf29ce484222325.
constexpr std::uint64_t fnv1a(std::string_view bytes)
{
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (const char ch : bytes)
        h = (h ^ static_cast<unsigned char>(ch)) * 0x100000001b3ull;
    return h;
}

}  // namespace detail

/// Every corruption, in order.
inline constexpr std::array<corruption, corruption_count> all_corruptions{
    corruption::gaussian_noise, corruption::shot_noise,  corruption::impulse_noise,    corruption::defocus_blur,
    corruption::glass_blur,     corruption::motion_blur, corruption::zoom_blur,        corruption::snow,
    corruption::frost,          corruption::fog,         corruption::brightness,       corruption::contrast,
    corruption::elastic_transform, corruption::pixelate, corruption::jpeg_compression};

/// ImageNet-C's name of `c` ("gaussian_noise", …, "jpeg_compression"): the output folder's name.
inline const char* name(corruption c)
{
    const auto i = static_cast<std::size_t>(c);
    check_arg(i < detail::corruption_names.size(), "corruption", "is " + std::to_string(i) + ", not one of the 15 corruptions");
    return detail::corruption_names[i];
}

/// The corruption called `text`; throws `vita::argument_error` naming `argument` and listing the names.
inline corruption corruption_from_name(std::string_view text, const char* argument = "corruption")
{
    for (const corruption c : all_corruptions)
        if (text == name(c))
            return c;
    std::string names;
    for (const corruption c : all_corruptions)
        names += std::string(names.empty() ? "" : ", ") + name(c);
    throw argument_error("argument '" + std::string(argument) + "' is '" + std::string(text) + "' but expected one of " + names);
}

/// Whether `c` draws random numbers (so its output depends on the seed).
inline bool is_random(corruption c)
{
    return detail::visit(c, [](auto tag) { return is_random_v<typename decltype(tag)::type>; });
}

/// The seed of one corrupted file: \f$ \mathrm{hash}(s, \mathrm{FNV1a}(p), c, k) \f$ with
/// `vita::hash` (SplitMix64 finalisers), s the user's seed, p the image's path relative to the
/// input folder with '/' separators, c the corruption's index in `all_corruptions` and k the severity.
/// One user seed thus gives every (image, corruption, severity) its own independent stream.
inline std::uint64_t corruption_seed(std::uint64_t seed, std::string_view relative_path, corruption c, int severity)
{
    return vita::hash(seed, detail::fnv1a(relative_path), static_cast<std::uint64_t>(c),
                       static_cast<std::uint64_t>(severity));
}

/// Throws `vita::argument_error` unless 0 <= severity <= 5.
inline void check_severity(int severity)
{
    check_arg(severity >= 0 && severity <= severity_count, "severity",
              "is " + std::to_string(severity) + " but must be in 1..5 (or 0 for the clean image)");
}

/// The published parameters of `Corruption` at `severity` (1–5).
template <class Corruption>
Corruption at_severity(int severity)
{
    check_arg(severity >= 1 && severity <= severity_count, "severity",
              "is " + std::to_string(severity) + " but must be in 1..5");
    return severity_table<Corruption>::values[static_cast<std::size_t>(severity - 1)];
}

/// `image` under corruption `c` at `severity` with the published parameters; `seed` drives the
/// random ones (derive it with `corruption_seed`) and is ignored by the others. Severity 0 is the
/// identity (a copy of the image: the clean column of a corruption benchmark).
///
/// `image`: `CV_8UC1` or `CV_8UC3` (BGR), any size; the result has the same size and type.
/// Throws `vita::argument_error` for an empty image, another depth or channel count, or a severity
/// outside 0–5.
inline ::cv::Mat apply(const ::cv::Mat& image, corruption c, int severity, std::uint64_t seed)
{
    detail::check_image(image);
    check_severity(severity);
    if (severity == 0)
        return image.clone();
    return detail::visit(c, [&](auto tag) -> ::cv::Mat {
        using policy = typename decltype(tag)::type;
        const policy p = at_severity<policy>(severity);
        if constexpr (is_random_v<policy>)
            return p(image, seed);
        else
            return p(image);
    });
}

}  // namespace vita::corrupt
