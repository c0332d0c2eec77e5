#pragma once
/// @file
/// SAM2's promptable-segmentation pretraining of a single-image SAM2 (`vita sam2 pretrain`): the
/// interactive loop's summed loss, AdamW over the encoder and the decoder at their own learning
/// rates (SAM2's weight-decay rule), gradient clipping and the cosine schedule, with a resumable
/// training checkpoint. The machinery is `vita train`'s (<vita/nn/training/>); only the model and
/// its loss differ.

#include <cmath>
#include <cstdint>
#include <string>
#include <utility>

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/nn/checkpoint/load.hpp>
#include <vita/nn/checkpoint/save.hpp>
#include <vita/nn/checkpoint/state_dict.hpp>
#include <vita/nn/pretrain/interactive.hpp>
#include <vita/nn/pretrain/mask_loss.hpp>
#include <vita/nn/sam2/sam2_image_model.hpp>
#include <vita/nn/training/adamw.hpp>
#include <vita/nn/training/gradient_clipping.hpp>
#include <vita/nn/training/parameter_groups.hpp>
#include <vita/nn/training/train_state.hpp>
#include <vita/train/cosine_schedule.hpp>
#include <vita/train/options.hpp>

namespace vita::nn::pretrain {

/// The component of a SAM2 image-model parameter: 0 = the image encoder (`image_encoder.*`,
/// `no_mem_embed`, at `lr_encoder`), 1 = the prompt encoder and mask decoder (`sam_prompt_encoder.*`,
/// `sam_mask_decoder.*`, at `lr_decoder`). Throws `vita::argument_error` for any other key.
inline int sam2_component_of(const std::string& key)
{
    const auto starts = [&](const char* p) { return key.rfind(p, 0) == 0; };
    if (starts("image_encoder.") || key == "no_mem_embed")
        return 0;
    if (starts("sam_prompt_encoder.") || starts("sam_mask_decoder."))
        return 1;
    throw argument_error("parameter '" + key + "' belongs to no part of the SAM2 image model");
}

/// One optimiser step's images and masks: mask n belongs to image `owner[n]`.
struct PretrainBatch
{
    torch::Tensor images;  ///< (B, 3, S, S), normalised as `sam2::preprocess_image` does
    torch::Tensor masks;   ///< (N, H, W) {0, 1}, every mask non-empty
    torch::Tensor owner;   ///< (N,) int64 in 0 … B − 1
};

/// What one step did (terms summed over the interactive iterations, as the loss is).
struct PretrainReport
{
    double total = 0, focal = 0, dice = 0, iou = 0, object = 0;
    double first_iou = 0, last_iou = 0;  ///< mean true IoU of the first and the last prediction
    std::int64_t iterations = 0;         ///< predictions per mask
    bool box_start = false;
    double grad_norm = 0, lr_factor = 0;
};

/// Optimises a `Sam2ImageModel` with SAM's interactive objective (see `interactive_loss` and
/// `MaskLoss`). Per step: encode the B images once, run the loop on the N masks, one backward
/// pass, clip the global gradient norm to `options.grad_clip`, and one AdamW step at the base rates
/// (`lr_encoder`, `lr_decoder`; `weight_decay` on matrices and kernels) times
/// `cosine_schedule{total_steps, warmup_steps, final_lr_ratio}`. The prompts of step t come from a
/// generator seeded by (options.seed, t), so a resumed run draws the same prompts as an unbroken
/// one and the same seed gives the same weights, bit for bit, on one machine and thread count.
/// A non-finite loss or gradient norm throws `vita::numeric_error` before any weight changes.
/// Of `options`, `epochs`, `accumulate`, `lr_geometric` and the aMCL keys are unused.
///
/// @code
/// vita::nn::pretrain::Sam2Pretrainer t(model, options, /*total_steps=*/600);
/// auto r = t.step({images, masks, owner});   // r.total, r.last_iou
/// @endcode
class Sam2Pretrainer
{
public:
    Sam2Pretrainer(sam2::Sam2ImageModel model, ::vita::train::train_options options, std::int64_t total_steps,
                   InteractiveOptions interactive = {}, MaskLoss loss = {})
        : model_(std::move(model)),
          options_(options),
          interactive_(interactive),
          loss_(loss),
          optimizer_(training::grouped_parameters(*model_, {{"encoder", options.lr_encoder}, {"decoder", options.lr_decoder}},
                                                  options.weight_decay, sam2_component_of),
                     {options.beta1, options.beta2, options.adam_eps}),
          schedule_{total_steps, options.warmup_steps, options.final_lr_ratio}
    {
        options_.validate();
        interactive_.check();
        check_arg(total_steps >= 1, "total_steps", "is " + std::to_string(total_steps) + " but must be >= 1");
        schedule_.check();
    }

    /// One optimiser step on `batch`.
    PretrainReport step(const PretrainBatch& batch)
    {
        sam2::check_tensor(batch.images, "images", {"B", "3", "S", "S"});
        model_->train();
        optimizer_.zero_grad();
        // Step t's prompts: a Mersenne twister seeded by seed · φ·2⁶⁴ + t (distinct seeds per step and run).
        auto gen = at::detail::createCPUGenerator(options_.seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(step_));
        const auto r = interactive_loss(*model_, model_->encode_image(batch.images), batch.owner, batch.masks,
                                        interactive_, loss_, gen);
        const double total = r.sum.total.item<double>();
        if (!std::isfinite(total))
            throw numeric_error("pretraining step " + std::to_string(step_ + 1) + ": the loss is " + std::to_string(total) +
                                "; the weights were not updated (the last checkpoint is intact)");
        r.sum.total.backward();
        PretrainReport out;
        out.total = total;
        out.focal = r.sum.focal.item<double>();
        out.dice = r.sum.dice.item<double>();
        out.iou = r.sum.iou.item<double>();
        out.object = r.sum.object.item<double>();
        out.first_iou = r.first_iou.mean().item<double>();
        out.last_iou = r.last_iou.mean().item<double>();
        out.iterations = r.iterations;
        out.box_start = r.box_start;
        out.grad_norm = training::clip_grad_norm(optimizer_.groups(), options_.grad_clip);
        if (!std::isfinite(out.grad_norm))
            throw numeric_error("pretraining step " + std::to_string(step_ + 1) + ": the gradient norm is not finite; "
                                "the weights were not updated");
        out.lr_factor = schedule_(step_);
        optimizer_.step(out.lr_factor);
        ++step_;
        return out;
    }

    /// Writes the model (official keys, `{"model": ...}`) with a `train_state` (format
    /// "vita-sam2-pretrain/1": the options, the step, the optimiser's moments) to `path`, atomically.
    void save(const std::string& path) const
    {
        checkpoint::dict weights;
        for (const auto& item : checkpoint::state_dict_of(*model_))
            weights.set(item.key(), item.value().detach().to(torch::kCPU).contiguous());
        checkpoint::dict options;
        for (const auto& [k, v] : ::vita::train::to_key_values(options_))
            options.set(k, v);
        checkpoint::dict state;
        state.set("format", "vita-sam2-pretrain/1");
        state.set("train_config", std::move(options));
        state.set("step", step_);
        state.set("optimizer", training::optimizer_state_contents(optimizer_));
        checkpoint::dict top;
        top.set("model", std::move(weights));
        top.set("train_state", std::move(state));
        checkpoint::write_checkpoint_atomically(path, std::move(top));
    }

    /// Restores weights, optimiser moments and the step from a file written by `save`. Throws
    /// `vita::io_error` for a file that is not one, `vita::missing_key_error` for a missing tensor.
    void load(const std::string& path)
    {
        const auto top = checkpoint::read_checkpoint(path);
        const auto& s = training::train_state_of(top, path);
        const auto& format = training::train_state_field(s, "format", path);
        if (!format.is(checkpoint::value::kind::string) || format.as_string() != "vita-sam2-pretrain/1")
            throw io_error("checkpoint '" + path + "' is not a `vita sam2 pretrain` checkpoint (format " +
                           (format.is(checkpoint::value::kind::string) ? "'" + format.as_string() + "'" : "not a string") +
                           ", expected 'vita-sam2-pretrain/1')");
        checkpoint::load_state_dict(*model_, checkpoint::load_checkpoint(path), {}, "checkpoint '" + path + "'");
        training::restore_optimizer_state(optimizer_, training::train_state_field(s, "optimizer", path).as_dict(), path);
        step_ = training::train_state_field(s, "step", path).as_int();
    }

    sam2::Sam2ImageModel& model() { return model_; }
    const ::vita::train::train_options& options() const { return options_; }
    training::AdamW& optimizer() { return optimizer_; }
    std::int64_t steps_done() const { return step_; }
    const ::vita::train::cosine_schedule& schedule() const { return schedule_; }

private:
    sam2::Sam2ImageModel model_;
    ::vita::train::train_options options_;
    InteractiveOptions interactive_;
    MaskLoss loss_;
    training::AdamW optimizer_;
    ::vita::train::cosine_schedule schedule_;
    std::int64_t step_ = 0;
};

}  // namespace vita::nn::pretrain
