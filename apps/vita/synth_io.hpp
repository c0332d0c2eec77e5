#pragma once
// Image output of `vita synth` through OpenCV: the PNG writer that vita::synth::write_sample is
// given, and the contact sheet (RGB, teacher depth, semantics, every annotator's label and the
// evaluation label for a few scenes). Kept in the app so that include/vita/synth needs no OpenCV.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <vita/core/error.hpp>
#include <vita/synth/classes.hpp>
#include <vita/synth/dataset.hpp>

namespace vita::app {

/// Writes 8-bit PNGs, first under a temporary name, so no truncated file is left under the final one.
struct png_writer
{
    void write_rgb(const std::string& path, int width, int height, const std::uint8_t* rgb) const
    {
        cv::Mat bgr;
        cv::cvtColor(cv::Mat(height, width, CV_8UC3, const_cast<std::uint8_t*>(rgb)), bgr, cv::COLOR_RGB2BGR);
        write(path, bgr);
    }
    void write_gray(const std::string& path, int width, int height, const std::uint8_t* gray) const
    {
        write(path, cv::Mat(height, width, CV_8UC1, const_cast<std::uint8_t*>(gray)));
    }
    static void write(const std::string& path, const cv::Mat& image)
    {
        const std::string tmp = path.substr(0, path.size() - 4) + ".part.png";
        if (!cv::imwrite(tmp, image))
            throw io_error("cannot write '" + tmp + "'");
        if (std::rename(tmp.c_str(), path.c_str()) != 0)
            throw io_error("cannot rename '" + tmp + "' to '" + path + "'");
    }
};

namespace detail {

inline cv::Mat rgb_tile(const synth::frame& f)
{
    cv::Mat bgr;
    cv::cvtColor(cv::Mat(f.height, f.width, CV_8UC3, const_cast<std::uint8_t*>(f.rgb.data())), bgr, cv::COLOR_RGB2BGR);
    return bgr;
}

/// A relative inverse depth map in the turbo colour map, stretched between its 2nd and 98th percentiles.
inline cv::Mat depth_tile(const std::vector<float>& d, int width, int height)
{
    std::vector<float> finite;
    for (float v : d)
        if (std::isfinite(v))
            finite.push_back(v);
    float lo = 0.0f, hi = 1.0f;
    if (!finite.empty()) {
        std::sort(finite.begin(), finite.end());
        lo = finite[finite.size() / 50];
        hi = finite[finite.size() - 1 - finite.size() / 50];
    }
    cv::Mat gray(height, width, CV_8UC1);
    for (int i = 0; i < width * height; ++i) {
        const float v = d[static_cast<std::size_t>(i)];
        gray.data[i] = std::isfinite(v) ? cv::saturate_cast<std::uint8_t>(255.0f * (v - lo) / std::max(hi - lo, 1e-6f)) : 0;
    }
    cv::Mat out;
    cv::applyColorMap(gray, out, cv::COLORMAP_TURBO);
    for (int i = 0; i < width * height; ++i)
        if (!std::isfinite(d[static_cast<std::size_t>(i)]))
            out.at<cv::Vec3b>(i / width, i % width) = {0, 0, 0};
    return out;
}

inline cv::Mat semantic_tile(const synth::frame& f)
{
    cv::Mat out(f.height, f.width, CV_8UC3);
    for (int i = 0; i < f.width * f.height; ++i) {
        const auto c = synth::info(f.semantic[static_cast<std::size_t>(i)]).colour;
        out.at<cv::Vec3b>(i / f.width, i % f.width) = {c[2], c[1], c[0]};
    }
    return out;
}

/// A binary label over the dimmed image: positive pixels green, negative ones red.
inline cv::Mat mask_tile(const synth::frame& f, const std::vector<std::uint8_t>& mask)
{
    cv::Mat out = rgb_tile(f);
    for (int i = 0; i < f.width * f.height; ++i) {
        auto& p = out.at<cv::Vec3b>(i / f.width, i % f.width);
        const cv::Vec3b tint = mask[static_cast<std::size_t>(i)] ? cv::Vec3b{40, 220, 40} : cv::Vec3b{40, 40, 200};
        for (int c = 0; c < 3; ++c)
            p[c] = static_cast<std::uint8_t>((p[c] + 2 * tint[c]) / 3);
    }
    return out;
}

inline cv::Mat caption(const std::string& text, int width, int height)
{
    cv::Mat strip(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
    const double scale = std::max(0.35, width / 600.0);
    cv::putText(strip, text, {4, height - 6}, cv::FONT_HERSHEY_SIMPLEX, scale, {0, 0, 0}, 1, cv::LINE_AA);
    return strip;
}

}  // namespace detail

/// A contact sheet: one row per sample (RGB, teacher depth, semantics, annotators, evaluation
/// label), with a caption above every column and the scene's split and biome on the left.
inline cv::Mat contact_sheet(const std::vector<const synth::sample*>& samples, const std::vector<synth::annotator>& annotators)
{
    if (samples.empty())
        throw argument_error("argument 'samples' is empty; a contact sheet needs at least one sample");
    const int W = samples[0]->truth.width, H = samples[0]->truth.height;
    const int caption_h = std::max(18, H / 10), side_w = std::max(90, W / 2);
    std::vector<std::string> titles{"RGB", "teacher inv. depth", "semantics"};
    for (const auto& a : annotators)
        titles.push_back("annotator: " + a.name);
    titles.push_back("evaluation label");
    std::vector<cv::Mat> header{cv::Mat(caption_h, side_w, CV_8UC3, cv::Scalar(255, 255, 255))};
    for (const auto& t : titles)
        header.push_back(detail::caption(t, W, caption_h));
    std::vector<cv::Mat> rows(1);
    cv::hconcat(header, rows[0]);
    for (const synth::sample* s : samples) {
        const synth::frame& f = s->truth;
        cv::Mat side(H, side_w, CV_8UC3, cv::Scalar(255, 255, 255));
        const double scale = std::max(0.35, W / 600.0);
        cv::putText(side, s->record.ticket.split, {4, H / 2 - 8}, cv::FONT_HERSHEY_SIMPLEX, scale, {0, 0, 0}, 1, cv::LINE_AA);
        cv::putText(side, std::string(synth::name_of(s->record.ticket.biome)), {4, H / 2 + 12}, cv::FONT_HERSHEY_SIMPLEX, scale,
                    {0, 0, 0}, 1, cv::LINE_AA);
        cv::putText(side, s->record.ticket.id(), {4, H / 2 + 32}, cv::FONT_HERSHEY_SIMPLEX, scale, {90, 90, 90}, 1, cv::LINE_AA);
        std::vector<cv::Mat> tiles{side, detail::rgb_tile(f), detail::depth_tile(s->teacher.inverse_depth, W, H),
                                   detail::semantic_tile(f)};
        for (const auto& a : s->annotators)
            tiles.push_back(detail::mask_tile(f, a));
        tiles.push_back(detail::mask_tile(f, s->evaluation));
        cv::Mat row;
        cv::hconcat(tiles, row);
        rows.push_back(row);
    }
    cv::Mat sheet;
    cv::vconcat(rows, sheet);
    return sheet;
}

}  // namespace vita::app
