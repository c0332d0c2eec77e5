#pragma once
/// @file
/// How well a SAM2 image model segments from prompts: the IoU of its mask with the ground truth
/// for a single click, a box and a click plus two corrective clicks (SAM's evaluation protocols,
/// Kirillov et al. 2023, Sec. 7.1 and App. D), and the multimask "oracle".

#include <cstdint>
#include <string>

#include <torch/torch.h>

#include <vita/core/check.hpp>
#include <vita/nn/pretrain/interactive.hpp>
#include <vita/nn/pretrain/prompt_sampler.hpp>
#include <vita/nn/sam2/sam2_image_model.hpp>

namespace vita::nn::pretrain {

/// Per-mask IoU with the ground truth under each prompt protocol, (N,) float each.
struct PromptedIou
{
    torch::Tensor point;         ///< one click uniformly inside the mask; of the three masks, the highest predicted IoU
    torch::Tensor point_oracle;  ///< the same click, the best of the three masks by true IoU (SAM's "oracle")
    torch::Tensor box;           ///< the mask's tight box, no noise, single-mask output
    torch::Tensor corrected;     ///< the click, then `corrections` corrective clicks (error region, previous mask fed back)
};

/// Evaluates `model` on one image `x` (1, 3, S, S) and its masks (N, H, W) {0, 1}. Clicks are
/// drawn as in training (`sample_points_in`, `sample_corrections`) from `gen`, so a fixed seed
/// gives a fixed benchmark; `corrections` = 2 gives SAM's "3 points". Runs without gradients.
///
/// @code
/// auto gen = at::detail::createCPUGenerator(1);
/// auto r = vita::nn::pretrain::prompted_iou(*model, x, masks, gen);   // r.point.mean(), r.box.mean(), ...
/// @endcode
inline PromptedIou prompted_iou(sam2::Sam2ImageModelImpl& model, const torch::Tensor& x, const torch::Tensor& masks,
                                torch::Generator gen, std::int64_t corrections = 2)
{
    check_at_least(corrections, std::int64_t{0}, "corrections");
    sam2::check_tensor(x, "x", {"1", "3", "S", "S"});
    check_arg(x.size(0) == 1, "x", "must hold one image");
    sam2::check_tensor(masks, "masks", {"N", "H", "W"});
    torch::NoGradGuard no_grad;
    const bool was_training = model.is_training();
    model.eval();
    const auto truth = masks.to(torch::kBool);
    const auto h = truth.size(1), w = truth.size(2);
    const auto s = static_cast<double>(model.options.image_size());
    const auto to_input = torch::tensor({static_cast<float>(s / w), static_cast<float>(s / h)});
    const auto owner = torch::zeros({truth.size(0)}, torch::kInt64);
    const auto f = features_per_mask(model.encode_image(x), owner);

    PromptedIou r;
    PromptState click;
    click.add_click((sample_points_in(truth, gen) * to_input).unsqueeze(1), torch::ones({truth.size(0), 1}, torch::kInt64));
    auto first = predict_and_select(model, f, click, h, w);
    r.point = mask_iou(first.mask, truth);
    const auto all = vita_model::upsample_logits(first.prediction.low_res_masks, h, w).gt(0);  // (N, 3, H, W)
    r.point_oracle = r.point;
    for (std::int64_t k = 0; k < all.size(1); ++k)
        r.point_oracle = torch::max(r.point_oracle, mask_iou(all.select(1, k), truth));

    PromptState box;
    box.boxes = mask_boxes(truth) * torch::cat({to_input, to_input});
    r.box = mask_iou(predict_and_select(model, f, box, h, w).mask, truth);

    auto previous = first.mask;
    click.mask_logits = first.logits;
    for (std::int64_t c = 0; c < corrections; ++c) {
        const auto fix = sample_corrections(previous, truth, gen);
        click.add_click(fix.coords * to_input, fix.labels);
        auto next = predict_and_select(model, f, click, h, w);
        previous = next.mask;
        click.mask_logits = next.logits;
    }
    r.corrected = mask_iou(previous, truth);
    model.train(was_training);
    return r;
}

}  // namespace vita::nn::pretrain
