#pragma once
/// @file
/// The official SAM2 pre- and post-processing (`sam2/utils/transforms.py: SAM2Transforms` and
/// `SAM2ImagePredictor`): RGB uint8 → [0, 1] → square resize (bilinear, antialiased, aspect
/// ratio ignored) → ImageNet normalisation; prompt coordinates scaled to the network input; mask
/// logits resized bilinearly back to the original image size.

#include <cstdint>

#include <torch/torch.h>

#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/nn/sam2/utils.hpp>

namespace vita::nn::sam2 {

/// The ImageNet mean and std that SAM2 normalises with (RGB order).
inline constexpr float image_mean[3] = {0.485f, 0.456f, 0.406f};
inline constexpr float image_std[3] = {0.229f, 0.224f, 0.225f};

/// Preprocesses one RGB image for a SAM2 model of input size S:
/// \f[ x = \frac{\mathrm{resize}_{S\times S}(I/255) - \mu}{\sigma}, \f]
/// with a bilinear, antialiased, align_corners=false resize (torchvision ≥ 0.17 `Resize` on a
/// tensor; an older torchvision would not antialias). There is no padding: the image is stretched
/// to a square, unlike SAM 1.
///
/// Shapes: image (H, W, 3) uint8 RGB (HWC, as decoded images come) → (1, 3, S, S) float32 on the
/// image's device. Throws `vita::shape_error` naming 'image' for another shape or dtype. For an
/// OpenCV image see `<vita/nn/sam2/transforms_opencv.hpp>`.
///
/// @code
/// auto x = vita::nn::sam2::preprocess_image(rgb_hwc_u8, 512);
/// auto features = model->encode_image(x);
/// @endcode
inline torch::Tensor preprocess_image(const torch::Tensor& image, std::int64_t resolution)
{
    namespace F = torch::nn::functional;
    check_tensor(image, "image", {"H", "W", "3"});
    check_extent(image, "image", 2, "channel", 3);
    if (image.scalar_type() != torch::kUInt8)
        throw shape_error("argument 'image' has dtype " + std::string(c10::toString(image.scalar_type())) +
                          " but expected uint8 RGB (H, W, 3)");
    check_greater(static_cast<double>(resolution), 0, "resolution");
    auto x = image.permute({2, 0, 1}).to(torch::kFloat32).div(255).unsqueeze(0);
    x = F::interpolate(x, F::InterpolateFuncOptions()
                              .size(std::vector<std::int64_t>{resolution, resolution})
                              .mode(torch::kBilinear)
                              .align_corners(false)
                              .antialias(true));
    const auto opts = x.options();
    const auto mean = torch::tensor({image_mean[0], image_mean[1], image_mean[2]}, opts).view({1, 3, 1, 1});
    const auto std = torch::tensor({image_std[0], image_std[1], image_std[2]}, opts).view({1, 3, 1, 1});
    return (x - mean) / std;
}

/// Maps prompt coordinates (..., 2) given as (x, y) in original-image pixels of size
/// `orig_hw` = (H, W) to network-input pixels: (x / W · S, y / H · S) (official
/// `transform_coords(normalize=True)`). Returns float32.
inline torch::Tensor transform_coords(const torch::Tensor& coords, size_hw orig_hw, std::int64_t resolution)
{
    if (!coords.defined() || coords.dim() < 1 || coords.size(-1) != 2)
        throw shape_error("argument 'coords' must have shape (..., 2) as (x, y)");
    check_greater(static_cast<double>(orig_hw.first), 0, "orig_hw");
    check_greater(static_cast<double>(orig_hw.second), 0, "orig_hw");
    const auto scale = torch::tensor({static_cast<float>(resolution) / static_cast<float>(orig_hw.second),
                                      static_cast<float>(resolution) / static_cast<float>(orig_hw.first)},
                                     coords.options().dtype(torch::kFloat32));
    return coords.to(torch::kFloat32) * scale;
}

/// Boxes (B, 4) as (x0, y0, x1, y1) in original pixels → network-input pixels (B, 4).
inline torch::Tensor transform_boxes(const torch::Tensor& boxes, size_hw orig_hw, std::int64_t resolution)
{
    check_tensor(boxes, "boxes", {"B", "4"});
    check_extent(boxes, "boxes", 1, "last", 4);
    return transform_coords(boxes.reshape({-1, 2, 2}), orig_hw, resolution).reshape({-1, 4});
}

/// Resizes low-resolution mask logits (B, M, h, w) to the original image size `orig_hw`
/// (bilinear, align_corners=false, no antialias; official `postprocess_masks` without the
/// optional hole/sprinkle removal). Threshold the result at 0 for binary masks.
inline torch::Tensor postprocess_masks(const torch::Tensor& masks, size_hw orig_hw)
{
    namespace F = torch::nn::functional;
    check_tensor(masks, "masks", {"B", "M", "h", "w"});
    return F::interpolate(masks.to(torch::kFloat32), F::InterpolateFuncOptions()
                                                         .size(std::vector<std::int64_t>{orig_hw.first, orig_hw.second})
                                                         .mode(torch::kBilinear)
                                                         .align_corners(false));
}

}  // namespace vita::nn::sam2
