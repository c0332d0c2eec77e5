#pragma once
/// @file
/// SAM's interactive training loop for one batch of encoded images: an initial point or box, then
/// corrective clicks from the error of the previous prediction, with that prediction's
/// low-resolution logits fed back as the mask prompt, and every prediction's loss summed
/// (Kirillov et al., "Segment Anything", App. A "Training algorithm"; SAM2's
/// `MultiStepMultiMasksAndIous`, which sums the losses of all steps).

#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include <torch/torch.h>

#include <vita/core/check.hpp>
#include <vita/nn/pretrain/mask_loss.hpp>
#include <vita/nn/pretrain/prompt_sampler.hpp>
#include <vita/nn/sam2/sam2_image_model.hpp>
#include <vita/nn/sam2/utils.hpp>
#include <vita/nn/vita_model/inference.hpp>

namespace vita::nn::pretrain {

/// The shape of the interactive loop.
///
/// Iterations: 1 (the initial prompt) + `corrections` (one new click each) + `mask_only` (no new
/// click; the previous mask alone refines). SAM's default is 8 + 2: "we sample 8 iteratively
/// sampled points ... we add two further iterations where no new external information is
/// supplied", one at a random position among them and one at the end; with `mask_only` = m ≥ 1
/// the last iteration and m − 1 random others are mask-only. The initial prompt is a box with
/// probability `box_probability` (SAM2's `prob_to_use_box_input_for_train` 0.5), drawn once per
/// batch as SAM2 does, else one point inside the mask. A prediction is multimask (three masks,
/// trained by their minimum) exactly when the prompt has one point and no box (SAM2's
/// `multimask_min/max_pt_num` 0–1); the mask passed on to the next iteration is the one with the
/// highest predicted IoU. With `feed_back_mask` (SAM: "we also supply the mask prediction from
/// the previous iteration as an additional prompt") its low-resolution logits are the next mask
/// prompt, detached, so the iterations share gradients only through the image features (a
/// choice: SAM does not say); without it (SAM2's `_iter_correct_pt_sampling` adds clicks only)
/// every iteration sees the clicks alone, so `mask_only` must then be 0 (an iteration without a new
/// click would repeat the previous prediction exactly: its cost, and its loss counted twice).
struct InteractiveOptions
{
    std::int64_t corrections = 8;   ///< ≥ 0
    std::int64_t mask_only = 2;     ///< ≥ 0
    double box_probability = 0.5;   ///< in [0, 1]
    bool feed_back_mask = true;     ///< SAM's loop (true) or SAM2's (false)
    box_prompt box{};               ///< the box's noise (scale `noise_bound` with the image: `box_prompt::for_image`)

    void check() const
    {
        check_at_least(corrections, std::int64_t{0}, "corrections");
        check_at_least(mask_only, std::int64_t{0}, "mask_only");
        check_arg(box_probability >= 0 && box_probability <= 1, "box_probability", "must be in [0, 1]");
        check_arg(feed_back_mask || mask_only == 0, "mask_only",
                  "is " + std::to_string(mask_only) +
                      " but must be 0 without feed_back_mask (a mask-only iteration would repeat the previous prediction)");
    }
};

/// The interactive loop's loss terms summed over its iterations, and how it went.
struct InteractiveReport
{
    MaskLossTerms sum;                 ///< each term summed over the iterations (0-d; `sum.best` unused)
    std::int64_t iterations = 0;       ///< predictions made
    bool box_start = false;            ///< the initial prompt was a box
    torch::Tensor first_iou, last_iou; ///< (N,) true IoU of the first and the last passed-on mask (no gradient)
};

/// One prompt set's state through the loop.
struct PromptState
{
    torch::Tensor boxes;         ///< (N, 4) or undefined
    torch::Tensor coords;        ///< (N, P, 2) clicks in input pixels, or undefined
    torch::Tensor labels;        ///< (N, P)
    torch::Tensor mask_logits;   ///< (N, 1, S/4, S/4) from the previous iteration (detached), or undefined

    std::int64_t clicks() const { return coords.defined() ? coords.size(1) : 0; }
    bool multimask() const { return !boxes.defined() && clicks() == 1; }
    sam2::Prompts prompts() const { return {coords, labels, boxes, mask_logits}; }
    void add_click(const torch::Tensor& xy, const torch::Tensor& label)
    {
        coords = coords.defined() ? torch::cat({coords, xy}, 1) : xy;
        labels = labels.defined() ? torch::cat({labels, label}, 1) : label;
    }
};

/// Prediction, passed-on logits (N, 1, h, w) and the passed-on mask at the target size (N, H, W).
struct PassedOn
{
    sam2::Sam2Prediction prediction;
    torch::Tensor logits;
    torch::Tensor mask;
};

/// Predicts for `state` and selects the mask to pass on (the highest predicted IoU of a multimask output).
inline PassedOn predict_and_select(sam2::Sam2ImageModelImpl& model, const sam2::Sam2ImageFeatures& features,
                                   const PromptState& state, std::int64_t height, std::int64_t width)
{
    auto pred = model.predict(features, state.prompts(), state.multimask());
    torch::NoGradGuard no_grad;
    auto logits = pred.low_res_masks.detach();
    if (logits.size(1) > 1)
        logits = logits.gather(1, pred.iou_predictions.detach().argmax(1).view({-1, 1, 1, 1}).expand(
                                      {logits.size(0), 1, logits.size(2), logits.size(3)}));
    auto mask = vita_model::upsample_logits(logits, height, width).squeeze(1).gt(0);
    return {std::move(pred), std::move(logits), std::move(mask)};
}

/// True IoU (N,) of boolean masks (N, H, W).
inline torch::Tensor mask_iou(const torch::Tensor& a, const torch::Tensor& b)
{
    const auto inter = a.logical_and(b).flatten(1).sum(1).to(torch::kFloat32);
    const auto uni = a.logical_or(b).flatten(1).sum(1).to(torch::kFloat32).clamp_min(1.0);
    return inter / uni;
}

/// The features of image `owner[n]` for every prompt n: the encoder runs once per image and the
/// decoder once per mask (the rows share the gradient through `index_select`).
inline sam2::Sam2ImageFeatures features_per_mask(const sam2::Sam2ImageFeatures& f, const torch::Tensor& owner)
{
    sam2::Sam2ImageFeatures out;
    out.image_embed = f.image_embed.index_select(0, owner);
    for (const auto& h : f.high_res_feats)
        out.high_res_feats.push_back(h.index_select(0, owner));
    return out;
}

/// Runs the interactive loop on `masks` (N, H, W) {0, 1}, mask n of image `owner[n]` of the
/// encoded batch `features`, and returns the loss terms summed over the iterations (call
/// `.sum.total.backward()`). Mask pixels map to input pixels by S / W and S / H. Throws
/// `vita::shape_error` for masks and owners that do not fit, `vita::argument_error` for an empty mask.
///
/// @code
/// auto gen = at::detail::createCPUGenerator(seed);
/// auto r = vita::nn::pretrain::interactive_loss(*model, model->encode_image(x), owner, masks, {}, {}, gen);
/// r.sum.total.backward();
/// @endcode
inline InteractiveReport interactive_loss(sam2::Sam2ImageModelImpl& model, const sam2::Sam2ImageFeatures& features,
                                          const torch::Tensor& owner, const torch::Tensor& masks,
                                          const InteractiveOptions& o, const MaskLoss& loss, torch::Generator gen)
{
    o.check();
    sam2::check_tensor(masks, "masks", {"N", "H", "W"});
    sam2::check_tensor(owner, "owner", {"N"});
    check_arg(owner.size(0) == masks.size(0), "owner", "must name one image per mask");
    const auto batch = features.image_embed.size(0);
    check_arg(owner.numel() == 0 || (owner.min().item<std::int64_t>() >= 0 && owner.max().item<std::int64_t>() < batch),
              "owner", "must index the encoded images (0 … " + std::to_string(batch - 1) + ")");
    const auto h = masks.size(1), w = masks.size(2);
    const auto s = static_cast<double>(model.options.image_size());
    const auto to_input = torch::tensor({static_cast<float>(s / w), static_cast<float>(s / h)});
    const auto truth = masks.to(torch::kBool);
    const auto target = masks.to(torch::kFloat32);
    const auto f = features_per_mask(features, owner.to(torch::kInt64));

    // Which of the iterations 1 … corrections + mask_only get no click: the last, and
    // mask_only − 1 drawn among the others.
    const auto total = 1 + o.corrections + o.mask_only;
    std::set<std::int64_t> mask_only;
    if (o.mask_only > 0) {
        mask_only.insert(total - 1);
        const auto order = torch::randperm(total - 2 > 0 ? total - 2 : 0, gen, torch::TensorOptions().dtype(torch::kInt64));
        for (std::int64_t k = 0; k + 1 < o.mask_only && k < order.numel(); ++k)
            mask_only.insert(1 + order[k].item<std::int64_t>());
    }

    InteractiveReport r;
    PromptState state;
    r.box_start = torch::rand({1}, gen).item<double>() < o.box_probability;
    if (r.box_start)
        state.boxes = o.box(truth, gen) * torch::cat({to_input, to_input});
    else
        state.add_click((sample_points_in(truth, gen) * to_input).unsqueeze(1),
                        torch::ones({truth.size(0), 1}, torch::kInt64));
    torch::Tensor previous;  // the passed-on mask of the last iteration, at the target size
    for (std::int64_t it = 0; it < total; ++it) {
        if (it > 0 && !mask_only.count(it)) {
            const auto fix = sample_corrections(previous, truth, gen);
            state.add_click(fix.coords * to_input, fix.labels);
        }
        auto step = predict_and_select(model, f, state, h, w);
        const auto terms = loss(step.prediction, target);
        if (it == 0) {
            r.sum = terms;
        } else {
            r.sum.total = r.sum.total + terms.total;
            r.sum.focal = r.sum.focal + terms.focal;
            r.sum.dice = r.sum.dice + terms.dice;
            r.sum.iou = r.sum.iou + terms.iou;
            r.sum.object = r.sum.object + terms.object;
        }
        r.last_iou = mask_iou(step.mask, truth);
        if (it == 0)
            r.first_iou = r.last_iou;
        previous = std::move(step.mask);
        if (o.feed_back_mask)
            state.mask_logits = std::move(step.logits);
        ++r.iterations;
    }
    return r;
}

}  // namespace vita::nn::pretrain
