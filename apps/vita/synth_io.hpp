#pragma once
// Image output of `vita synth` through vita::cv (OpenCV): the PNG writer that
// vita::synth::write_sample is given, the tiles of the previews (class colours, label overlays,
// colour-mapped maps) and the contact sheet (RGB, teacher depth, semantics, every annotator's
// label and the evaluation label for a few scenes).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <vita/core/check.hpp>
#include <vita/cv/colormap.hpp>
#include <vita/cv/image_io.hpp>
#include <vita/cv/panel.hpp>
#include <vita/synth/classes.hpp>
#include <vita/synth/dataset.hpp>

namespace vita::app {

using bgr_image = cv::raster<std::uint8_t>;

/// Writes 8-bit PNGs atomically (vita::cv::write_image); RGB input is stored as such.
struct png_writer
{
    void write_rgb(const std::string& path, int width, int height, const std::uint8_t* rgb) const
    {
        const auto n = static_cast<std::size_t>(width) * height;
        std::vector<std::uint8_t> bgr(3 * n);
        for (std::size_t i = 0; i < n; ++i) {
            bgr[3 * i] = rgb[3 * i + 2];
            bgr[3 * i + 1] = rgb[3 * i + 1];
            bgr[3 * i + 2] = rgb[3 * i];
        }
        cv::write_image(path, bgr.data(), {height, width, 3});
    }
    void write_gray(const std::string& path, int width, int height, const std::uint8_t* gray) const
    {
        cv::write_image(path, gray, {height, width, 1});
    }
};

inline bgr_image rgb_tile(const synth::frame& f)
{
    bgr_image out{{f.height, f.width, 3}, std::vector<std::uint8_t>(f.rgb.size())};
    for (std::size_t i = 0; i < f.pixels(); ++i)
        for (int c = 0; c < 3; ++c)
            out.values[3 * i + c] = f.rgb[3 * i + 2 - c];
    return out;
}

/// A map through the turbo colour map, stretched between its 2nd and 98th percentiles (black where not finite).
inline bgr_image stretched_tile(const std::vector<float>& values, int width, int height)
{
    std::vector<float> finite;
    for (float v : values)
        if (std::isfinite(v))
            finite.push_back(v);
    double lo = 0.0, hi = 1.0;
    if (!finite.empty()) {
        std::sort(finite.begin(), finite.end());
        lo = finite[finite.size() / 50];
        hi = std::max(static_cast<double>(finite[finite.size() - 1 - finite.size() / 50]), lo + 1e-6);
    }
    return cv::colorize(values.data(), {height, width, 1}, lo, hi);
}

inline bgr_image semantic_tile(const synth::frame& f)
{
    bgr_image out{{f.height, f.width, 3}, std::vector<std::uint8_t>(3 * f.pixels())};
    for (std::size_t i = 0; i < f.pixels(); ++i) {
        const auto c = synth::info(f.semantic[i]).colour;
        out.values[3 * i] = c[2];
        out.values[3 * i + 1] = c[1];
        out.values[3 * i + 2] = c[0];
    }
    return out;
}

/// A binary label over the image: positive pixels tinted green, negative ones red.
inline bgr_image mask_tile(const synth::frame& f, const std::vector<std::uint8_t>& mask)
{
    bgr_image out = rgb_tile(f);
    for (std::size_t i = 0; i < f.pixels(); ++i) {
        const std::uint8_t tint[3] = {40, static_cast<std::uint8_t>(mask[i] ? 220 : 40), static_cast<std::uint8_t>(mask[i] ? 40 : 200)};
        for (int c = 0; c < 3; ++c)
            out.values[3 * i + c] = static_cast<std::uint8_t>((out.values[3 * i + c] + 2 * tint[c]) / 3);
    }
    return out;
}

/// Stacks panels of equal width top to bottom.
inline bgr_image stack_rows(const std::vector<bgr_image>& rows)
{
    check_arg(!rows.empty(), "rows", "must not be empty");
    bgr_image out{{0, rows[0].extent.cols, 3}, {}};
    for (const auto& r : rows) {
        check_arg(r.extent.cols == out.extent.cols && r.extent.channels == 3, "rows", "must be 3-channel panels of one width");
        out.extent.rows += r.extent.rows;
        out.values.insert(out.values.end(), r.values.begin(), r.values.end());
    }
    return out;
}

/// The caption of a scene's first tile: "<split> · <biome> · <id>".
inline std::string scene_caption(const synth::scene_record& r)
{
    return r.ticket.split + " / " + std::string(synth::name_of(r.ticket.biome)) + " / " + r.ticket.id();
}

/// A contact sheet: one captioned row per sample (RGB, teacher depth, semantics, annotators,
/// evaluation label).
inline bgr_image contact_sheet(const std::vector<const synth::sample*>& samples, const std::vector<synth::annotator>& annotators)
{
    check_arg(!samples.empty(), "samples", "must not be empty; a contact sheet needs at least one sample");
    std::vector<bgr_image> rows;
    for (const synth::sample* s : samples) {
        const synth::frame& f = s->truth;
        std::vector<cv::captioned> tiles{{scene_caption(s->record), rgb_tile(f)},
                                         {"teacher inverse depth", stretched_tile(s->teacher.inverse_depth, f.width, f.height)},
                                         {"semantics", semantic_tile(f)}};
        for (std::size_t a = 0; a < annotators.size(); ++a)
            tiles.push_back({"annotator " + annotators[a].name, mask_tile(f, s->annotators[a])});
        tiles.push_back({"evaluation label", mask_tile(f, s->evaluation)});
        rows.push_back(cv::compose_panel(tiles, 0, std::max(18, f.height / 12)));
    }
    return stack_rows(rows);
}

}  // namespace vita::app
