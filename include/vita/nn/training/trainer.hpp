#pragma once
/// @file
/// One ViTA training run's optimisation: the loss of the configuration, AdamW over the paper's
/// component-wise parameter groups, the cosine schedule per optimiser step, gradient
/// accumulation and clipping, and a stop with the step and term named when a loss diverges.
/// Data, logging and checkpoints are the caller's (<vita/nn/training/checkpoint.hpp>, `vita train`).

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <torch/torch.h>

#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/nn/training/adamw.hpp>
#include <vita/nn/training/autocast.hpp>
#include <vita/nn/training/gradient_clipping.hpp>
#include <vita/nn/training/parameter_groups.hpp>
#include <vita/nn/vita_model/config.hpp>
#include <vita/nn/vita_model/loss.hpp>
#include <vita/nn/vita_model/vita_model.hpp>
#include <vita/strategy/schedule/exponential.hpp>
#include <vita/train/cosine_schedule.hpp>
#include <vita/train/options.hpp>

namespace vita::nn::training {

/// One micro-batch: the normalised images (B, 3, S, S) and their targets at (B, H, W).
struct VitaBatch
{
    torch::Tensor image;
    vita_model::VitaTargets targets;
};

/// Where a run stands; what a checkpoint restores besides weights and optimiser state.
struct TrainProgress
{
    std::int64_t epoch = 0;           ///< the current epoch, 0-based
    std::int64_t batch_in_epoch = 0;  ///< optimiser steps done in the current epoch
    std::int64_t step = 0;            ///< optimiser steps done in the run
    double best_iou = -1;             ///< best validation IoU so far (−1: none yet)
    std::int64_t best_epoch = -1;     ///< epochs completed when the best validation IoU was measured
};

/// The loss terms of one optimiser step (averaged over its micro-batches) and its optimiser values.
struct StepReport
{
    double total = 0, semantic = 0, geometric = 0, distill = 0;
    double slope = 0, elev = 0;              ///< L_slope, L_elev (unweighted parts of L_geo)
    std::vector<double> semantic_per_token;  ///< L_k per semantic token (con, neu, agg)
    double grad_norm = 0;                    ///< global gradient norm before clipping
    double lr_factor = 0;                    ///< the schedule's factor used by this step
};

/// Optimises a ViTA model.
///
/// `step(micro_batches)` runs `accumulate` forward/backward passes, each loss divided by their
/// number (so the gradient is that of the mean over the global batch when the micro-batches
/// have equal size), clips the global gradient norm to `grad_clip` (if > 0), and makes one AdamW
/// step at the base rates times `cosine_schedule{total_steps, warmup_steps, final_lr_ratio}(step)`,
/// with total_steps = `epochs` × `steps_per_epoch`. A non-finite model output, loss term or gradient norm throws
/// `vita::numeric_error` naming the step and the term before any weight changes. On CUDA with
/// `precision` auto or bfloat16 the forward pass runs under bfloat16 autocast and the loss in
/// float32 on its outputs (untested here: no GPU was available). Deterministic
/// on the CPU with one thread: the same batches give the same weights, bit for bit.
///
/// @code
/// vita::nn::training::Trainer t(model, config, options, loader_batches_per_epoch);
/// auto r = t.step({batch});   // r.total, r.semantic_per_token, r.lr_factor
/// @endcode
class Trainer
{
public:
    Trainer(vita_model::VitaModel model, vita_model::VitaConfig config, ::vita::train::train_options options,
            std::int64_t steps_per_epoch)
        : model_(std::move(model)),
          config_(std::move(config)),
          options_(options),
          optimizer_(parameter_groups(*model_, options_), {options_.beta1, options_.beta2, options_.adam_eps})
    {
        options_.validate();
        check_arg(steps_per_epoch >= 1, "steps_per_epoch",
                  "is " + std::to_string(steps_per_epoch) + " but must be >= 1 (a dataset smaller than one batch?)");
        steps_per_epoch_ = steps_per_epoch;
        const auto params = model_->parameters();
        const bool cuda = !params.empty() && params.front().is_cuda();
        if (options_.arithmetic == ::vita::train::precision::bfloat16)
            check_arg(cuda, "precision", "is bfloat16, which needs the model on a CUDA device (use auto or float32 on the CPU)");
        autocast_ = cuda && options_.arithmetic != ::vita::train::precision::float32;
        schedule_ = {options_.epochs * steps_per_epoch, options_.warmup_steps, options_.final_lr_ratio};
        schedule_.check();
    }

    /// One optimiser step over `micro_batches` (1 to `accumulate` of them).
    StepReport step(const std::vector<VitaBatch>& micro_batches)
    {
        check_arg(!micro_batches.empty(), "micro_batches", "must hold at least one batch");
        model_->train();
        optimizer_.zero_grad();
        StepReport r;
        const double n = static_cast<double>(micro_batches.size());
        const auto loss = loss_of_epoch(progress_.epoch);
        for (const auto& b : micro_batches) {
            vita_model::VitaOutput out;
            {
                CudaBf16Autocast autocast(autocast_);
                out = model_->forward(b.image);
            }
            if (autocast_) {  // the loss in float32, on bfloat16 logits
                out.semantic_logits = out.semantic_logits.to(torch::kFloat32);
                if (out.geometric_logits.defined())
                    out.geometric_logits = out.geometric_logits.to(torch::kFloat32);
                if (out.aux_depth.defined())
                    out.aux_depth = out.aux_depth.to(torch::kFloat32);
            }
            check_finite_output(out.semantic_logits, "semantic logits");
            check_finite_output(out.geometric_logits, "geometric logits");
            check_finite_output(out.aux_depth, "auxiliary depth");
            const auto terms = loss(out, b.targets);
            check_finite_term(terms.total, "total");
            check_finite_term(terms.semantic, "L_sem");
            check_finite_term(terms.geometric, "L_geo");
            check_finite_term(terms.distill, "L_distill");
            (terms.total / n).backward();
            r.total += terms.total.item<double>() / n;
            r.semantic += terms.semantic.item<double>() / n;
            r.geometric += terms.geometric.item<double>() / n;
            r.distill += terms.distill.item<double>() / n;
            r.slope += terms.slope.item<double>() / n;
            r.elev += terms.elev.item<double>() / n;
            const auto per_token = terms.semantic_per_token.to(torch::kFloat64).contiguous();
            r.semantic_per_token.resize(static_cast<std::size_t>(per_token.numel()), 0.0);
            for (std::int64_t k = 0; k < per_token.numel(); ++k)
                r.semantic_per_token[static_cast<std::size_t>(k)] += per_token[k].item<double>() / n;
        }
        if (gradient_hook_)
            gradient_hook_();
        r.grad_norm = clip_grad_norm(optimizer_.groups(), options_.grad_clip);
        if (!std::isfinite(r.grad_norm))
            throw numeric_error("training step " + std::to_string(progress_.step + 1) +
                                ": the gradient norm is not finite (" + std::to_string(r.grad_norm) +
                                "); the weights were not updated");
        r.lr_factor = schedule_(progress_.step);
        optimizer_.step(r.lr_factor);
        ++progress_.step;
        ++progress_.batch_in_epoch;
        return r;
    }

    /// Calls `hook` in every step after the backward passes and before clipping: where data-parallel
    /// training averages the gradients over the ranks (<vita/nn/distributed/gradient_reducer.hpp>).
    void on_gradients(std::function<void()> hook) { gradient_hook_ = std::move(hook); }

    /// Marks the end of an epoch (the next `step` is the first of the next epoch).
    void end_epoch()
    {
        ++progress_.epoch;
        progress_.batch_in_epoch = 0;
    }

    /// True once every epoch is done or `max_steps` is reached.
    bool finished() const
    {
        return progress_.epoch >= options_.epochs || (options_.max_steps > 0 && progress_.step >= options_.max_steps);
    }

    /// The configuration's loss as used in `epoch`: with the aMCL strategy, its temperature
    /// annealed as `train_options::amcl_temperature_decay` says; otherwise the loss itself.
    vita_model::VitaLoss loss_of_epoch(std::int64_t epoch) const
    {
        auto loss = config_.loss;
        if (loss.strategy == vita_model::semantic_strategy::amcl)
            loss.amcl_temperature = ::vita::strategy::schedule::exponential{
                config_.loss.amcl_temperature, options_.amcl_temperature_decay,
                options_.amcl_temperature_floor}(static_cast<double>(epoch));
        return loss;
    }

    vita_model::VitaModel& model() { return model_; }
    const vita_model::VitaConfig& config() const { return config_; }
    const ::vita::train::train_options& options() const { return options_; }
    AdamW& optimizer() { return optimizer_; }
    const AdamW& optimizer() const { return optimizer_; }
    TrainProgress& progress() { return progress_; }
    const TrainProgress& progress() const { return progress_; }
    const ::vita::train::cosine_schedule& schedule() const { return schedule_; }
    std::int64_t steps_per_epoch() const { return steps_per_epoch_; }

private:
    void check_finite_term(const torch::Tensor& term, const char* name) const
    {
        const double v = term.item<double>();
        if (!std::isfinite(v))
            throw numeric_error("training step " + std::to_string(progress_.step + 1) + " (epoch " +
                                std::to_string(progress_.epoch + 1) + "): loss term " + name + " is " +
                                std::to_string(v) + "; the weights were not updated (the last checkpoint is intact)");
    }

    void check_finite_output(const torch::Tensor& t, const char* name) const
    {
        if (t.defined() && !torch::isfinite(t).all().item<bool>())
            throw numeric_error("training step " + std::to_string(progress_.step + 1) + " (epoch " +
                                std::to_string(progress_.epoch + 1) + "): the model's " + name +
                                " are not finite (NaN or Inf input, or diverged weights); the weights were not updated");
    }

    vita_model::VitaModel model_;
    vita_model::VitaConfig config_;
    ::vita::train::train_options options_;
    AdamW optimizer_;
    ::vita::train::cosine_schedule schedule_;
    std::int64_t steps_per_epoch_ = 1;
    std::function<void()> gradient_hook_;
    bool autocast_ = false;  ///< bfloat16 autocast of the forward pass (CUDA, precision auto or bfloat16)
    TrainProgress progress_;
};

}  // namespace vita::nn::training
