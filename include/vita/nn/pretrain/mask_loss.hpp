#pragma once
/// @file
/// SAM2's training loss of one prompted prediction (`sam2/training/loss_fns.py:
/// MultiStepMultiMasksAndIous._update_losses`), assembled from the library's losses and its
/// winner-takes-all strategy.

#include <cstdint>
#include <vector>

#include <torch/torch.h>

#include <vita/backend/torch.hpp>
#include <vita/core/check.hpp>
#include <vita/loss/bce.hpp>
#include <vita/loss/focal.hpp>
#include <vita/loss/tversky.hpp>
#include <vita/nn/sam2/sam2_image_model.hpp>
#include <vita/nn/sam2/utils.hpp>
#include <vita/nn/vita_model/inference.hpp>
#include <vita/strategy/wta.hpp>

namespace vita::nn::pretrain {

/// The regression loss of the IoU head.
enum class iou_regression
{
    l1,   ///< SAM2's (`iou_use_l1_loss: true` in its training configs)
    mse,  ///< SAM's ("the IoU prediction head is trained with mean-square-error loss")
    /// vita's: the binary KL divergence \f$u\log\frac{u}{\sigma(z)} + (1-u)\log\frac{1-u}{1-\sigma(z)}\f$
    /// on the head's logit z (`Sam2Prediction::iou_logits`), i.e. BCE with the soft target u less
    /// its minimum H(u). Its gradient σ(z) − u does not vanish where the sigmoid saturates; L1's and
    /// MSE's carry a factor σ'(z). From random weights that matters: while every predicted mask is
    /// still empty (u = 0 for every prompt, the first ~100 steps of the micro model) the head is
    /// driven to σ(z) ≈ 1e-8, where L1 can no longer move it, and it never learns which of the three
    /// masks a click meant (measured: docs/nn/sam2.md). Minimised, like MSE, at the mean of u.
    kl,
};

/// The terms of one prediction's loss, each 0-d (means over the N prompted masks).
struct MaskLossTerms
{
    torch::Tensor total;   ///< w_mask·focal + w_dice·dice + w_iou·iou + w_class·object
    torch::Tensor focal;   ///< sigmoid focal of the trained mask
    torch::Tensor dice;    ///< Dice of the trained mask
    torch::Tensor iou;     ///< IoU-head regression
    torch::Tensor object;  ///< object-score BCE
    torch::Tensor best;    ///< (N,) int64: the mask each prompt trained (0 for a single-mask output)
};

/// SAM2's mask loss for a prediction of M masks (M = 3 with multimask output, else 1):
/// \f[ \ell_{nm} = w_{mask}\,\mathrm{focal}(M_{nm}, Y_n) + w_{dice}\,\mathrm{Dice}(M_{nm}, Y_n),\quad
///     m^*_n = \arg\min_m \ell_{nm},\f]
/// \f[ \mathcal L = \frac1N\sum_n \Big[o_n\big(\ell_{nm^*_n} + w_{iou}\,\overline{r(\hat u_{nm}, u_{nm})}\big)
///     + w_{class}\,\mathrm{BCE}(s_n, o_n)\Big], \f]
/// with the logits upsampled bilinearly to the target's size, focal(α 0.25, γ 2) and Dice with
/// +1 smoothing as means per mask (SAM2's `sigmoid_focal_loss`, `dice_loss`), u the true IoU of
/// the thresholded mask (M > 0) with Y, \f$\hat u = \sigma(z)\f$ the IoU head's prediction, r the
/// regression (`iou_regression`: KL(u ‖ û) by default, |û − u| for SAM2, (û − u)² for SAM), the bar the mean
/// over the M masks (`supervise_all_iou`, SAM2's setting) or the value at m* alone, s the
/// object-score logit and o_n = 1 when Y_n is not empty (no mask or IoU loss for an absent object).
/// The minimum over the masks is the library's WTA over per-hypothesis losses (`strategy::wta`):
/// the gradient reaches only the best mask, as SAM's multimask training prescribes. The IoU
/// regression is vita's KL by default, not SAM2's L1, because this loss trains from random
/// weights, where L1 on a sigmoid stops learning (see `iou_regression::kl`); its minimiser is the
/// mean of u, as SAM's MSE, where L1's is the median. `iou_regression::l1` is SAM2's, `mse` SAM's.
/// The object head is trained as SAM2 trains it (BCE, SAM2's focal with α = −1, γ = 0); with masks
/// that are never empty (the synthetic world's segments) it learns only "an object is present".
///
/// `loss_size` > 0 computes all of it at that side instead of the target's (see the field).
///
/// Defaults: the weights of SAM2's training configs (`loss_mask: 20, loss_dice: 1, loss_iou: 1,
/// loss_class: 1`), `supervise_all_iou` true, KL. Parameters are read at every call.
/// Shapes: prediction (N, M, h, w) logits, (N, M) IoU, (N, 1) object score, (N, M) IoU logits
/// (needed by `iou_regression::kl` only); target (N, H, W) {0, 1}.
///
/// @code
/// vita::nn::pretrain::MaskLoss loss;
/// auto terms = loss(model->predict(features, prompts, /*multimask_output=*/true), target);
/// @endcode
struct MaskLoss
{
    double weight_mask = 20.0;   ///< ≥ 0
    double weight_dice = 1.0;    ///< ≥ 0
    double weight_iou = 1.0;     ///< ≥ 0
    double weight_class = 1.0;   ///< ≥ 0
    double focal_alpha = 0.25;   ///< in [0, 1], < 0 disables the class balance
    double focal_gamma = 2.0;    ///< ≥ 0
    iou_regression iou_loss = iou_regression::kl;
    bool supervise_all_iou = true;
    /// The side at which the loss is computed: 0 = the target's (SAM2: the logits are upsampled
    /// to the image); n > 0 = targets resampled to n × n (nearest) and logits to the same (not at
    /// all when n is the decoder's grid S/4). A smaller side trades boundary detail for time: the
    /// losses cost ~25 ns per pixel on one core, SAM's 11 predictions per mask at 128² ≈ 0.2 s per
    /// 8 masks; `vita sam2 pretrain --loss-size` documents what the main job uses.
    std::int64_t loss_size = 0;

    MaskLossTerms operator()(const sam2::Sam2Prediction& prediction, const torch::Tensor& target) const
    {
        for (const double w : {weight_mask, weight_dice, weight_iou, weight_class})
            check_at_least(w, 0.0, "weight");
        sam2::check_tensor(target, "target", {"N", "H", "W"});
        sam2::check_tensor(prediction.low_res_masks, "low_res_masks", {"N", "M", "h", "w"});
        const auto n = target.size(0), m = prediction.low_res_masks.size(1);
        check_same_shape(sam2::shape_of(prediction.iou_predictions), "iou_predictions", shape_t{n, m}, "(N, M)");
        check_arg(prediction.low_res_masks.size(0) == n, "low_res_masks", "must have one row per target mask");
        check_at_least(loss_size, std::int64_t{0}, "loss_size");
        namespace F = torch::nn::functional;
        const auto y = loss_size == 0 || (target.size(1) == loss_size && target.size(2) == loss_size)
                           ? target.to(torch::kFloat32)
                           : F::interpolate(target.to(torch::kFloat32).unsqueeze(1),
                                            F::InterpolateFuncOptions()
                                                .size(std::vector<std::int64_t>{loss_size, loss_size})
                                                .mode(torch::kNearest))
                                 .squeeze(1);
        const auto logits = vita_model::upsample_logits(prediction.low_res_masks.to(torch::kFloat32), y.size(1), y.size(2));
        const auto y_k = y.unsqueeze(1).expand_as(logits).contiguous();  // the same target for every mask (materialised: the losses are 10x slower on an expanded view)

        const auto focal = ::vita::loss::focal{focal_alpha, focal_gamma}.per_image(logits, y_k);     // (N, M)
        const auto dice = ::vita::loss::tversky{0.5, 0.5, 0.5}.per_image(logits, y_k);              // (N, M): SAM2's +1 Dice
        const auto combo = focal * weight_mask + dice * weight_dice;
        const auto chosen = ::vita::strategy::wta{}.breakdown(combo);  // gradient to the best mask only
        const auto present = y.flatten(1).amax(1).gt(0).to(torch::kFloat32);  // o_n

        const auto iou_err = [&] {
            torch::NoGradGuard no_grad;
            const auto pred = logits.gt(0), truth = y_k.gt(0.5);
            const auto inter = pred.logical_and(truth).flatten(2).sum(2).to(torch::kFloat32);
            const auto uni = pred.logical_or(truth).flatten(2).sum(2).to(torch::kFloat32).clamp_min(1.0);
            return inter / uni;  // u (N, M), no gradient
        }();
        const auto reg = [&] {
            if (iou_loss == iou_regression::kl) {
                check_arg(prediction.iou_logits.defined(), "iou_logits", "is required by iou_regression::kl (the IoU head's logits)");
                check_same_shape(sam2::shape_of(prediction.iou_logits), "iou_logits", shape_t{n, m}, "(N, M)");
                const auto entropy = -(torch::xlogy(iou_err, iou_err) + torch::xlogy(1 - iou_err, 1 - iou_err));
                return torch::binary_cross_entropy_with_logits(prediction.iou_logits.to(torch::kFloat32), iou_err, {}, {},
                                                               at::Reduction::None) -
                       entropy;
            }
            const auto diff = prediction.iou_predictions.to(torch::kFloat32) - iou_err;
            return iou_loss == iou_regression::l1 ? diff.abs() : diff.pow(2);
        }();
        const auto iou_per = supervise_all_iou ? reg.mean(1) : (reg * chosen.weights).sum(1);

        const auto score = prediction.object_score_logits.to(torch::kFloat32).reshape({n, 1, 1});
        const auto object = ::vita::loss::bce{}.per_image(score, present.reshape({n, 1, 1})).reshape({n});

        MaskLossTerms t;
        t.focal = ((chosen.weights * focal).sum(1) * present).mean();
        t.dice = ((chosen.weights * dice).sum(1) * present).mean();
        t.iou = (iou_per * present).mean();
        t.object = object.mean();
        t.total = (chosen.per_image * present).mean() + weight_iou * t.iou + weight_class * t.object;
        t.best = chosen.weights.argmax(1);
        return t;
    }
};

}  // namespace vita::nn::pretrain
