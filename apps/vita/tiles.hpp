#pragma once
// The tiles of the qualitative panels of `vita eval` and `vita diversity`: maps in turbo, labels in
// gray, images as they are (<vita/cv/panel.hpp> composes them).
#include <cstdint>

#include <opencv2/core.hpp>
#include <torch/torch.h>

#include <vita/cv/colormap.hpp>
#include <vita/cv/image_io.hpp>

namespace vita::app {

/// A map (1, H, W) or (H, W) in turbo over [low, high] (default [0, 1]).
inline cv::raster<std::uint8_t> colour(const torch::Tensor& m, double low = 0.0, double high = 1.0)
{
    const auto f = m.to(torch::kFloat32).contiguous();
    return cv::colorize(f.data_ptr<float>(), {f.size(-2), f.size(-1), 1}, low, high);
}

/// A label map (0 black, 1 white, ignore mid-gray).
inline cv::raster<std::uint8_t> label_tile(const ::cv::Mat& label)
{
    cv::raster<std::uint8_t> r;
    r.extent = {label.rows, label.cols, 1};
    r.values.resize(static_cast<std::size_t>(label.total()));
    for (int y = 0; y < label.rows; ++y)
        for (int x = 0; x < label.cols; ++x) {
            const auto v = label.at<std::uint8_t>(y, x);
            r.values[static_cast<std::size_t>(y * label.cols + x)] = v == 1 ? 255 : v == 0 ? 0 : 128;
        }
    return r;
}

/// An RGB sample image as a BGR tile.
inline cv::raster<std::uint8_t> image_tile(const ::cv::Mat& rgb)
{
    cv::raster<std::uint8_t> r;
    r.extent = {rgb.rows, rgb.cols, 3};
    r.values.resize(static_cast<std::size_t>(rgb.total() * 3));
    for (int y = 0; y < rgb.rows; ++y)
        for (int x = 0; x < rgb.cols; ++x) {
            const auto p = rgb.at<::cv::Vec3b>(y, x);
            auto* o = &r.values[static_cast<std::size_t>((y * rgb.cols + x) * 3)];
            o[0] = p[2], o[1] = p[1], o[2] = p[0];  // RGB sample → BGR tile
        }
    return r;
}

}  // namespace vita::app
