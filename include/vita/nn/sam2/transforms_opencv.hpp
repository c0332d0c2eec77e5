#pragma once
/// @file
/// `preprocess_image` for OpenCV images. The only SAM2 header that includes OpenCV; use it with
/// the `vita::opencv` target.

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <torch/torch.h>

#include <vita/core/error.hpp>
#include <vita/nn/sam2/transforms.hpp>

namespace vita::nn::sam2 {

/// The channel order of an 8-bit, 3-channel `cv::Mat`: OpenCV decodes images as BGR.
enum class channel_order { bgr, rgb };

/// Preprocesses a CV_8UC3 image (BGR by default, as `cv::imread` returns it) exactly as
/// `preprocess_image` does for an RGB tensor: (1, 3, S, S) float32. The Mat is read in place when it
/// is RGB and continuous, else copied once; it may be a non-continuous ROI. Throws `vita::shape_error` naming 'image' unless
/// it is a non-empty CV_8UC3 Mat.
///
/// @code
/// auto x = vita::nn::sam2::preprocess_image(cv::imread("scene.jpg"), 512);
/// @endcode
inline torch::Tensor preprocess_image(const ::cv::Mat& image, std::int64_t resolution,
                                      channel_order order = channel_order::bgr)
{
    if (image.empty() || image.type() != CV_8UC3)
        throw shape_error("argument 'image' must be a non-empty CV_8UC3 ::cv::Mat (8-bit, 3 channels); got type " +
                          std::to_string(image.type()) + " with " + std::to_string(image.rows) + "x" +
                          std::to_string(image.cols) + " pixels");
    ::cv::Mat rgb;
    if (order == channel_order::bgr)
        ::cv::cvtColor(image, rgb, ::cv::COLOR_BGR2RGB);
    else
        rgb = image.isContinuous() ? image : image.clone();
    const auto hwc = torch::from_blob(rgb.data, {rgb.rows, rgb.cols, 3}, torch::kUInt8);
    return preprocess_image(hwc, resolution);  // does not alias `rgb`: it returns a new tensor
}

}  // namespace vita::nn::sam2
