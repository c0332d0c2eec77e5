#pragma once
/// @file
/// Geometric pseudo-labels from files to files: one depth map and its label mask in, slope and
/// elevation risk maps, a validity mask and optionally a preview panel out. This is the per-image
/// work of `vita pseudo-labels`; the tool adds the folder walk, threads, sharding and the summary.
///
/// Inputs: depth as float32/float64 `.npy` or 16-bit PNG (value × `depth_scale`); the mask as a
/// `.npy` or 8/16-bit PNG, either binary (non-zero = traversable) or class ids mapped through
/// `traversable_classes`. Outputs in `out_dir`: `<stem>_slope`, `<stem>_elevation` (`.npy` float32,
/// or 16-bit PNG holding round(risk · 65535)), `<stem>_valid.png` (0/255) and, on request,
/// `<stem>_preview.png` (image, depth, slope, elevation, validity side by side). Every file is
/// written under a temporary name and renamed, so an output that exists is complete.
///
/// @code
/// vita::cv::pseudo_label_job job{"000001", "depth/000001.npy", "labels/000001.png", "", "out"};
/// auto s = vita::cv::label_files(vita::geometry::paper_pseudo_labeler{vita::geometry::depth_kind::depth}, job, {});
/// @endcode

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/cv/colormap.hpp>
#include <vita/cv/image_io.hpp>
#include <vita/cv/panel.hpp>
#include <vita/geometry/image_view.hpp>
#include <vita/io/npy.hpp>

namespace vita::cv {

/// How the risk maps are stored.
enum class risk_format
{
    npy,    ///< float32 `.npy`: exact
    png16,  ///< 16-bit PNG of round(risk · 65535): a quarter of the size, resolution 1.5·10⁻⁵
};

/// One image's files.
struct pseudo_label_job
{
    std::string stem;        ///< output name prefix
    std::string depth_path;  ///< `.npy` or 16-bit `.png`
    std::string label_path;  ///< `.npy` or 8/16-bit `.png`
    std::string image_path;  ///< the RGB image for the preview; empty if there is none
    std::string out_dir;
};

/// File conventions of a batch (the geometry conventions live in the labeler).
struct pseudo_label_file_options
{
    double depth_scale = 1.0;  ///< 16-bit PNG depth: stored value × depth_scale (e.g. 0.001 for millimetres); > 0
    /// Class ids that are traversable; none (default): the mask is binary, non-zero = traversable.
    std::optional<std::vector<std::int64_t>> traversable_classes;
    risk_format format = risk_format::npy;
    bool preview = false;
};

/// What one image produced.
struct pseudo_label_file_summary
{
    std::int64_t pixels = 0;
    std::int64_t valid_pixels = 0;
    bool used_fallback = false;
};

namespace detail {
inline bool ends_with(const std::string& s, const std::string& suffix)
{
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}
inline std::string risk_extension(risk_format f) { return f == risk_format::npy ? ".npy" : ".png"; }
}  // namespace detail

/// The files `label_files` writes for `job` (an image is done when all of them exist).
inline std::vector<std::string> pseudo_label_outputs(const pseudo_label_job& job, const pseudo_label_file_options& options)
{
    const std::string base = job.out_dir + "/" + job.stem;
    std::vector<std::string> out{base + "_slope" + detail::risk_extension(options.format),
                                 base + "_elevation" + detail::risk_extension(options.format), base + "_valid.png"};
    if (options.preview)
        out.push_back(base + "_preview.png");
    return out;
}

/// Reads an (H, W) depth map: float `.npy`, or a 1-channel 16-bit PNG scaled by `depth_scale`.
inline geometry::image<float> read_depth(const std::string& path, double depth_scale)
{
    check_greater(depth_scale, 0.0, "depth_scale");
    geometry::image<float> out;
    if (detail::ends_with(path, ".npy")) {
        auto a = io::read_npy<float>(path);
        if (a.shape.size() != 2)
            throw io_error("depth map '" + path + "' has shape " + to_string(a.shape) + "; expected (H, W)");
        out.rows = a.shape[0];
        out.cols = a.shape[1];
        out.values = std::move(a.values);
        return out;
    }
    const auto png = read_image<std::uint16_t>(path);
    if (png.extent.channels != 1)
        throw io_error("depth map '" + path + "' has " + std::to_string(png.extent.channels) + " channels; expected 1");
    out = geometry::image<float>(png.extent.rows, png.extent.cols);
    std::transform(png.values.begin(), png.values.end(), out.values.begin(),
                   [depth_scale](std::uint16_t v) { return static_cast<float>(v * depth_scale); });
    return out;
}

/// Reads an (H, W) traversable mask (1 = traversable) from a `.npy` or 1-channel 8/16-bit PNG of
/// binary values or class ids (`traversable_classes`).
inline geometry::image<std::uint8_t> read_traversable(const std::string& path,
                                                      const std::optional<std::vector<std::int64_t>>& traversable_classes)
{
    geometry::image<std::int64_t> ids;
    if (detail::ends_with(path, ".npy")) {
        auto a = io::read_npy<std::int64_t>(path);
        if (a.shape.size() != 2)
            throw io_error("label mask '" + path + "' has shape " + to_string(a.shape) + "; expected (H, W)");
        ids.rows = a.shape[0];
        ids.cols = a.shape[1];
        ids.values = std::move(a.values);
    } else {
        const ::cv::Mat m = detail::imread_bounded(path, ::cv::IMREAD_UNCHANGED, "label mask");
        if (m.channels() != 1 || (m.depth() != CV_8U && m.depth() != CV_16U))
            throw io_error("label mask '" + path + "' must be a 1-channel 8- or 16-bit image");
        ::cv::Mat wide;
        m.convertTo(wide, CV_32S);
        ids = geometry::image<std::int64_t>(m.rows, m.cols);
        for (int r = 0; r < m.rows; ++r)
            for (int c = 0; c < m.cols; ++c)
                ids(r, c) = wide.at<std::int32_t>(r, c);
    }
    geometry::image<std::uint8_t> out(ids.rows, ids.cols);
    for (std::size_t i = 0; i < ids.values.size(); ++i) {
        const auto v = ids.values[i];
        out.values[i] = traversable_classes ? std::find(traversable_classes->begin(), traversable_classes->end(), v) !=
                                                  traversable_classes->end()
                                            : v != 0;
    }
    return out;
}

namespace detail {

inline void write_risk(const std::string& path, const geometry::image<float>& risk, risk_format format)
{
    if (format == risk_format::npy) {
        io::write_npy(path, risk.values.data(), {risk.rows, risk.cols});
        return;
    }
    std::vector<std::uint16_t> q(risk.values.size());
    std::transform(risk.values.begin(), risk.values.end(), q.begin(), [](float v) {
        return static_cast<std::uint16_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 65535.0f));
    });
    write_image(path, q.data(), {risk.rows, risk.cols, 1});
}

/// The 1st and 99th percentile of the valid values (a robust colour range), or (0, 1).
inline std::pair<double, double> robust_range(const geometry::image<float>& values, const geometry::image<float>& valid)
{
    std::vector<float> v;
    for (std::size_t i = 0; i < values.values.size(); ++i)
        if (valid.values[i] != 0 && std::isfinite(values.values[i]))
            v.push_back(values.values[i]);
    if (v.size() < 2)
        return {0.0, 1.0};
    const auto at = [&](double q) {
        auto k = v.begin() + static_cast<std::ptrdiff_t>(q * static_cast<double>(v.size() - 1));
        std::nth_element(v.begin(), k, v.end());
        return static_cast<double>(*k);
    };
    const double lo = at(0.01), hi = at(0.99);
    return hi > lo ? std::pair{lo, hi} : std::pair{lo, lo + 1.0};
}

}  // namespace detail

/// Labels one image: reads `job`'s depth and mask, runs `labeler` (any `geometry::pseudo_labeler`),
/// writes the outputs of `pseudo_label_outputs`. Throws `vita::io_error` for unreadable or
/// mismatched files and the labeler's `vita::error`s for unusable content.
template <class Labeler>
pseudo_label_file_summary label_files(const Labeler& labeler, const pseudo_label_job& job,
                                      const pseudo_label_file_options& options)
{
    const geometry::image<float> depth = read_depth(job.depth_path, options.depth_scale);
    const geometry::image<std::uint8_t> mask = read_traversable(job.label_path, options.traversable_classes);
    const auto labels = labeler(depth.view(), mask.view());
    const auto outputs = pseudo_label_outputs(job, options);
    detail::write_risk(outputs[0], labels.slope, options.format);
    detail::write_risk(outputs[1], labels.elevation, options.format);
    std::vector<std::uint8_t> valid(labels.valid.values.size());
    std::transform(labels.valid.values.begin(), labels.valid.values.end(), valid.begin(),
                   [](float v) { return static_cast<std::uint8_t>(v != 0 ? 255 : 0); });
    const image_extent extent{depth.rows, depth.cols, 1};
    write_image(outputs[2], valid.data(), extent);
    if (options.preview) {
        std::vector<captioned> tiles;
        if (!job.image_path.empty())
            tiles.push_back({"image", read_image<std::uint8_t>(job.image_path)});
        const auto [lo, hi] = detail::robust_range(depth, labels.valid);
        tiles.push_back({"depth", colorize(depth.values.data(), extent, lo, hi, turbo, labels.valid.values.data())});
        tiles.push_back({"slope", colorize(labels.slope.values.data(), extent, 0.0, 1.0, turbo, labels.valid.values.data())});
        tiles.push_back({"elevation", colorize(labels.elevation.values.data(), extent, 0.0, 1.0, turbo,
                                               labels.valid.values.data())});
        tiles.push_back({"valid", {extent, valid}});
        write_image(outputs[3], compose_panel(tiles, static_cast<int>(std::min<std::int64_t>(depth.rows, 512))));
    }
    return {depth.rows * depth.cols, labels.valid_pixels, labels.used_fallback};
}

}  // namespace vita::cv
