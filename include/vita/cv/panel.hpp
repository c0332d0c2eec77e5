#pragma once
/// @file
/// Side-by-side preview panels: BGR tiles scaled to a common height, each under a caption strip.
///
/// @code
/// auto panel = vita::cv::compose_panel({{"depth", depth_bgr}, {"slope", slope_bgr}});
/// vita::cv::write_image("preview.png", panel);
/// @endcode

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <vita/core/check.hpp>
#include <vita/cv/image_io.hpp>

namespace vita::cv {

/// One tile of a panel: a caption and an 8-bit image with 1 or 3 channels.
struct captioned
{
    std::string caption;
    raster<std::uint8_t> image;
};

/// Places the tiles left to right, each resized (aspect kept) to `height` rows (0: the tallest
/// tile's height), with a `caption_height`-row black strip carrying the caption in white above it
/// and a 4-pixel gap between tiles. Throws `vita::argument_error` for an empty list or an empty
/// tile or one whose channel count is not 1 or 3.
inline raster<std::uint8_t> compose_panel(const std::vector<captioned>& tiles, int height = 0, int caption_height = 24)
{
    check_arg(!tiles.empty(), "tiles", "must not be empty");
    int h = height;
    for (const auto& t : tiles) {
        check_arg(t.image.extent.rows > 0 && t.image.extent.cols > 0, "tiles", "must not hold an empty image ('" + t.caption + "')");
        check_arg(t.image.extent.channels == 1 || t.image.extent.channels == 3, "tiles",
                  "must hold 1- or 3-channel images ('" + t.caption + "' has " + std::to_string(t.image.extent.channels) + ")");
        if (height == 0)
            h = std::max(h, static_cast<int>(t.image.extent.rows));
    }
    constexpr int gap = 4;
    std::vector<::cv::Mat> scaled;
    int width = 0;
    for (const auto& t : tiles) {
        const auto& e = t.image.extent;
        const ::cv::Mat src(static_cast<int>(e.rows), static_cast<int>(e.cols), CV_8UC(static_cast<int>(e.channels)),
                            const_cast<std::uint8_t*>(t.image.values.data()));
        ::cv::Mat bgr;
        if (e.channels == 1)
            ::cv::cvtColor(src, bgr, ::cv::COLOR_GRAY2BGR);
        else
            bgr = src;
        const int w = std::max(1, static_cast<int>(std::lround(static_cast<double>(e.cols) * h / static_cast<double>(e.rows))));
        ::cv::Mat resized;
        ::cv::resize(bgr, resized, {w, h}, 0, 0, e.rows > h ? ::cv::INTER_AREA : ::cv::INTER_NEAREST);
        width += w + (scaled.empty() ? 0 : gap);
        scaled.push_back(resized);
    }
    ::cv::Mat panel(h + caption_height, width, CV_8UC3, ::cv::Scalar(0, 0, 0));
    int x = 0;
    for (std::size_t k = 0; k < scaled.size(); ++k) {
        scaled[k].copyTo(panel(::cv::Rect(x, caption_height, scaled[k].cols, h)));
        const double scale = 0.5 * caption_height / 24.0;
        ::cv::putText(panel, tiles[k].caption, {x + 4, caption_height - 7}, ::cv::FONT_HERSHEY_SIMPLEX, scale,
                      ::cv::Scalar(255, 255, 255), 1, ::cv::LINE_AA);
        x += scaled[k].cols + gap;
    }
    raster<std::uint8_t> out{{panel.rows, panel.cols, 3}, {}};
    out.values.assign(panel.data, panel.data + panel.total() * 3);
    return out;
}

}  // namespace vita::cv
