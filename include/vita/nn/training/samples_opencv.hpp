#pragma once
/// @file
/// Data samples (<vita/data/sample.hpp>, OpenCV images) to the tensors of a training or evaluation
/// step: SAM2's input normalisation and the targets of `VitaLoss`. Needs OpenCV (the
/// `vita::opencv` target) besides LibTorch.

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <torch/torch.h>

#include <vita/core/error.hpp>
#include <vita/data/sample.hpp>
#include <vita/nn/sam2/transforms_opencv.hpp>
#include <vita/nn/training/trainer.hpp>

namespace vita::nn::training {

namespace detail {
/// A single-channel Mat as a float tensor (H, W) (copied).
inline torch::Tensor mat_to_tensor(const ::cv::Mat& m, const std::string& what)
{
    ::cv::Mat f;
    if (m.type() == CV_32FC1)
        f = m.isContinuous() ? m : m.clone();
    else if (m.type() == CV_8UC1)
        m.convertTo(f, CV_32F);
    else
        throw shape_error("sample map '" + what + "' must be CV_8UC1 or CV_32FC1, got type " + std::to_string(m.type()));
    return torch::from_blob(f.data, {f.rows, f.cols}, torch::kFloat32).clone();
}
}  // namespace detail

/// A batch from samples of equal size: `image` (B, 3, S, S) normalised as SAM2's
/// `preprocess_image` at `resolution` (the samples' images are RGB), `targets.label` (B, H, W) as
/// floats {0, 1, 255}, and, where every sample has them, `targets.depth` (teacher depth, NaN =
/// missing) and `targets.slope` / `targets.elev` (pseudo-labels, NaN = invalid). Throws
/// `vita::shape_error` naming the sample for an empty batch, a missing image or mismatched sizes.
inline VitaBatch to_batch(const std::vector<::vita::data::sample>& samples, std::int64_t resolution,
                          torch::Device device = torch::kCPU)
{
    check_arg(!samples.empty(), "samples", "must hold at least one sample");
    std::vector<torch::Tensor> images, labels, depth, slope, elev;
    const auto& first = samples.front();
    for (const auto& s : samples) {
        if (s.image.empty() || s.label.empty())
            throw shape_error("sample '" + s.id + "' has no image or no label");
        if (s.label.size() != first.label.size() || s.image.size() != s.label.size())
            throw shape_error("sample '" + s.id + "' is " + std::to_string(s.image.cols) + "x" +
                              std::to_string(s.image.rows) + " but the batch's first sample '" + first.id + "' is " +
                              std::to_string(first.image.cols) + "x" + std::to_string(first.image.rows) +
                              " (resize or augment to one size first)");
        images.push_back(sam2::preprocess_image(s.image, resolution, sam2::channel_order::rgb));
        labels.push_back(detail::mat_to_tensor(s.label, s.id + " label"));
        if (!s.depth.empty())
            depth.push_back(detail::mat_to_tensor(s.depth, s.id + " depth"));
        if (!s.slope.empty() && !s.elevation.empty()) {
            slope.push_back(detail::mat_to_tensor(s.slope, s.id + " slope"));
            elev.push_back(detail::mat_to_tensor(s.elevation, s.id + " elevation"));
        }
    }
    VitaBatch b;
    b.image = torch::cat(images, 0).to(device);
    b.targets.label = torch::stack(labels).to(device);
    if (depth.size() == samples.size())
        b.targets.depth = torch::stack(depth).to(device);
    if (slope.size() == samples.size()) {
        b.targets.slope = torch::stack(slope).to(device);
        b.targets.elev = torch::stack(elev).to(device);
    }
    return b;
}

}  // namespace vita::nn::training
