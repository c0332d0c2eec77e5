#pragma once
/// @file
/// The prompts of SAM's promptable-segmentation training, sampled from ground-truth masks: a
/// point uniformly inside the mask, a noisy box around it, and corrective clicks in the error
/// region of a prediction (Kirillov et al., "Segment Anything", ICCV 2023, Sec. 3 and App. A;
/// SAM2's `sam2/modeling/sam2_utils.py: sample_box_points, sample_random_points_from_errors`).
///
/// Every function takes a `torch::Generator` (CPU), so a run is a function of its seed.
/// Coordinates are (x, y) in pixels of the masks' grid, integers as SAM2 samples them (x = column,
/// y = row; the prompt encoder adds the half pixel). Masks are (N, H, W) of bool or {0, 1}.
///
/// @code
/// auto gen = at::detail::createCPUGenerator(7);
/// auto xy = vita::nn::pretrain::sample_points_in(masks, gen);        // (N, 2)
/// auto box = vita::nn::pretrain::box_prompt{}(masks, gen);            // (N, 4)
/// auto fix = vita::nn::pretrain::sample_corrections(pred, masks, gen);  // .coords (N, 1, 2), .labels (N, 1)
/// @endcode

#include <cstdint>
#include <string>

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/nn/sam2/utils.hpp>

namespace vita::nn::pretrain {

namespace detail {

/// `masks` as bool (N, H, W), checked.
inline torch::Tensor as_masks(const torch::Tensor& masks, const char* name)
{
    sam2::check_tensor(masks, name, {"N", "H", "W"});
    check_arg(masks.size(1) > 0 && masks.size(2) > 0, name, "must have H, W > 0");
    return masks.to(torch::kBool);
}

/// One pixel per row of `region` (N, H, W) bool, uniformly among its true pixels (rows without a
/// true pixel: uniformly among all pixels), as the flat index (N,): the argmax of uniform noise
/// masked by the region, SAM2's way of sampling from a mask.
inline torch::Tensor uniform_pixel(const torch::Tensor& region, torch::Generator& gen)
{
    const auto flat = region.flatten(1);
    auto noise = torch::rand(flat.sizes(), gen, torch::TensorOptions().dtype(torch::kFloat32));
    const auto empty = flat.any(1).logical_not().unsqueeze(1);
    return torch::where(flat.logical_or(empty), noise + 1.0, noise * 0.0).argmax(1);
}

/// Flat indices (N,) of a grid of width `w` → (N, 2) float (x, y).
inline torch::Tensor to_xy(const torch::Tensor& index, std::int64_t w)
{
    return torch::stack({index.remainder(w), index.div(w, "floor")}, 1).to(torch::kFloat32);
}

}  // namespace detail

/// A point uniformly inside each mask: (N, H, W) → (N, 2) float (x, y). SAM: "a foreground
/// point ... sampled uniformly from the ground truth mask". Throws `vita::argument_error` for an
/// empty mask (it has no point to click).
inline torch::Tensor sample_points_in(const torch::Tensor& masks, torch::Generator gen)
{
    const auto m = detail::as_masks(masks, "masks");
    check_arg(m.flatten(1).any(1).all().item<bool>(), "masks", "has an empty mask; every mask needs a pixel to click");
    return detail::to_xy(detail::uniform_pixel(m, gen), m.size(2));
}

/// The tight box of each mask, (N, H, W) → (N, 4) float (x0, y0, x1, y1) with x1, y1 the last
/// column and row of the mask (SAM2's `mask_to_box`). Throws `vita::argument_error` for an
/// empty mask.
inline torch::Tensor mask_boxes(const torch::Tensor& masks)
{
    const auto m = detail::as_masks(masks, "masks");
    const auto cols = m.any(1), rows = m.any(2);  // (N, W), (N, H)
    check_arg(cols.any(1).all().item<bool>(), "masks", "has an empty mask; an empty mask has no box");
    const auto first = [](const torch::Tensor& line) { return line.to(torch::kFloat32).argmax(1); };
    const auto last = [](const torch::Tensor& line) {
        return line.size(1) - 1 - line.flip(1).to(torch::kFloat32).argmax(1);
    };
    return torch::stack({first(cols), first(rows), last(cols), last(rows)}, 1).to(torch::kFloat32);
}

/// SAM's box prompt: the mask's tight box with each coordinate moved by uniform noise in
/// ±min(`noise` · side, `noise_bound`) (the side along that coordinate's axis), then clamped to
/// the image (SAM2's `sample_box_points`).
///
/// Parameters: `noise` = 0.1 (SAM: "noise with standard deviation equal to 10% of the box
/// sidelength"; SAM2 draws it uniform within ±10 %), ≥ 0; `noise_bound` = 20 pixels (SAM2's
/// bound at 1024², scale it with the image: `box_prompt::for_image(S)`), ≥ 0.
struct box_prompt
{
    double noise = 0.1;
    double noise_bound = 20.0;

    /// SAM2's bound scaled from 1024² to an image side of `image_size` pixels.
    static box_prompt for_image(std::int64_t image_size)
    {
        box_prompt b;
        b.noise_bound = 20.0 * static_cast<double>(image_size) / 1024.0;
        return b;
    }

    torch::Tensor operator()(const torch::Tensor& masks, torch::Generator gen) const
    {
        check_at_least(noise, 0.0, "noise");
        check_at_least(noise_bound, 0.0, "noise_bound");
        const auto box = mask_boxes(masks);
        const auto w = box.select(1, 2) - box.select(1, 0), h = box.select(1, 3) - box.select(1, 1);
        const auto dx = (w * noise).clamp_max(noise_bound), dy = (h * noise).clamp_max(noise_bound);
        const auto u = torch::rand({box.size(0), 4}, gen, torch::TensorOptions().dtype(torch::kFloat32)) * 2.0 - 1.0;
        const auto noisy = box + u * torch::stack({dx, dy, dx, dy}, 1);
        const auto hi = torch::tensor({static_cast<float>(masks.size(2) - 1), static_cast<float>(masks.size(1) - 1),
                                       static_cast<float>(masks.size(2) - 1), static_cast<float>(masks.size(1) - 1)});
        return torch::max(torch::min(noisy, hi), torch::zeros_like(hi));
    }
};

/// Corrective clicks.
struct corrections
{
    torch::Tensor coords;  ///< (N, 1, 2) float (x, y)
    torch::Tensor labels;  ///< (N, 1) int64: 1 = positive (a missed pixel), 0 = negative (a false alarm)
};

/// One corrective click per mask from the error region of a prediction (SAM: "subsequent points
/// are selected uniformly from the error region between the previous mask prediction and the
/// ground truth mask. Each new point is foreground or background if the error region is a false
/// negative or false positive"): uniformly over FN ∪ FP, positive where the pixel is a false
/// negative. Where the prediction is exact, a pixel uniformly over the image, labelled by the
/// ground truth (SAM2's rule). `predicted` and `truth` are (N, H, W), bool or {0, 1}.
inline corrections sample_corrections(const torch::Tensor& predicted, const torch::Tensor& truth, torch::Generator gen)
{
    const auto p = detail::as_masks(predicted, "predicted");
    const auto t = detail::as_masks(truth, "truth");
    check_same_shape(sam2::shape_of(p), "predicted", sam2::shape_of(t), "the shape of 'truth'");
    const auto error = p.logical_xor(t);
    const auto index = detail::uniform_pixel(error, gen);
    const auto positive = t.flatten(1).gather(1, index.unsqueeze(1));  // a false negative, or an exact mask's object pixel
    return {detail::to_xy(index, p.size(2)).unsqueeze(1), positive.to(torch::kInt64)};
}

}  // namespace vita::nn::pretrain
