#pragma once
/// @file
/// ViTA's training loss (paper Sec. III-C to III-E): L = L_sem + λ_geo (L_geo + L_distill), each
/// term assembled from the library's losses and multi-hypothesis strategies.

#include <cstdint>
#include <string>
#include <vector>

#include <torch/torch.h>

#include <vita/backend/torch.hpp>
#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/loss/pdt.hpp>
#include <vita/loss/smooth_l1.hpp>
#include <vita/loss/ssi_depth.hpp>
#include <vita/nn/sam2/utils.hpp>
#include <vita/nn/vita_model/inference.hpp>
#include <vita/nn/vita_model/vita_model.hpp>
#include <vita/strategy/amcl.hpp>
#include <vita/strategy/independent.hpp>
#include <vita/strategy/relaxed_wta.hpp>
#include <vita/strategy/wta.hpp>

namespace vita::nn::vita_model {

/// One semantic token's perspective: the library's PDT perspective (focal and Tversky
/// parameters and the weights of the two terms).
using ::vita::loss::perspective;

/// The paper's three PDT perspectives (Sec. IV-B, the library's defaults): con, neu, agg.
inline std::vector<perspective> pdt_perspectives() { return ::vita::loss::pdt{}.perspectives; }

/// SAM2's mask loss as one perspective (GeNIE / A1): sigmoid focal α 0.25, γ 2, weight 20, plus
/// Dice weight 1; use it with the Tversky ε of `loss::pdt::sam2_mask()` (0.5).
inline perspective sam2_mask_perspective() { return ::vita::loss::pdt::sam2_mask().perspectives.front(); }

/// How the K semantic per-hypothesis losses are combined (the library's strategies; PDT is
/// `independent` over the three diversified perspectives, Fig. 4 compares the others).
enum class semantic_strategy { independent, wta, relaxed_wta, amcl };

/// The supervision of one batch; all maps (B, H, W) at one resolution (the logits are upsampled to it).
struct VitaTargets
{
    torch::Tensor label;           ///< Y: 1 traversable, 0 not, 255 ignore
    torch::Tensor valid;           ///< optional {0, 1}: further pixels to ignore
    torch::Tensor slope;           ///< g^slope ∈ [0, 1] (geometric pseudo-labels); needed with K_g = 2
    torch::Tensor elev;            ///< g^elev ∈ [0, 1]; needed with K_g = 2
    torch::Tensor geometry_valid;  ///< optional {0, 1}: pixels with a pseudo-label (non-finite values are invalid too)
    torch::Tensor depth;           ///< teacher relative depth; needed with the aux head
    torch::Tensor depth_valid;     ///< optional {0, 1}: valid depth (non-finite values are invalid too)
};

/// The loss terms, each 0-d; `total` = semantic + λ_geo (geometric + distill).
struct VitaLossTerms
{
    torch::Tensor total;
    torch::Tensor semantic;   ///< L_sem
    torch::Tensor geometric;  ///< L_geo = λ_slope L_slope + λ_elev L_elev (0 without geometric tokens)
    torch::Tensor slope;      ///< L_slope, unweighted (0 without geometric tokens)
    torch::Tensor elev;       ///< L_elev, unweighted (0 without geometric tokens)
    torch::Tensor distill;    ///< L_distill (0 without the aux depth output)
    torch::Tensor semantic_per_token;  ///< (K_s,) L_k averaged over the batch, detached: what each token's perspective costs
};

/// ViTA's loss (paper Eq. for L, Sec. III-C–III-E; defaults Sec. IV-B):
/// \f[ \mathcal L = \mathcal L_{sem} + \lambda_{geo}(\mathcal L_{geo} + \mathcal L_{distill}),\quad
///     \mathcal L_{sem} = \text{strategy}\big(\mathcal L_{bk}\big),\quad
///     \mathcal L_{geo} = \textstyle\sum_c \lambda_c\,\frac1B\sum_b \mathrm{mean}_{valid}\,\mathrm{SmoothL1}(\mathbf R_c, g^c),\quad
///     \mathcal L_{distill} = \frac1B\sum_b \mathrm{SSI}(\hat d_b, d_b). \f]
/// λ_geo = 2, λ_slope = λ_elev = 1, SmoothL1 β = 1 (PyTorch's default; the paper gives none).
/// Logits, risks and the aux depth are upsampled bilinearly to the targets' size (as SAM2's
/// training upsamples its low-resolution masks); R_c = σ(G_c). Label 255 and `valid` are ignored
/// by L_sem; `geometry_valid` and non-finite pseudo-labels by L_geo; `depth_valid` and non-finite
/// depth by L_distill.
///
/// Parameters are read at every call. Throws `vita::argument_error` naming a missing target.
///
/// @code
/// vita::nn::vita_model::VitaLoss loss;   // PDT, λ_geo = 2
/// auto terms = loss(model->forward(x), {label, {}, slope, elev, {}, depth, {}});
/// terms.total.backward();
/// @endcode
struct VitaLoss
{
    std::vector<perspective> perspectives = pdt_perspectives();  ///< one per semantic token
    double tversky_eps = 1e-6;                                   ///< > 0 (0.5 for SAM2's Dice)
    semantic_strategy strategy = semantic_strategy::independent;
    double relaxed_epsilon = 0.05;   ///< relaxed WTA's ε ∈ [0, 1]
    double amcl_temperature = 1.0;   ///< aMCL's T > 0 (anneal it from outside)
    double lambda_geo = 2.0;         ///< ≥ 0
    double lambda_slope = 1.0;       ///< ≥ 0
    double lambda_elev = 1.0;        ///< ≥ 0
    double smooth_l1_beta = 1.0;     ///< ≥ 0
    ::vita::loss::ssi_depth distill_loss{};  ///< L_distill's SSI loss (its constant-prediction rule)

    /// The per-hypothesis semantic loss L_bk (Eq. L_k): the library's PDT loss with these
    /// perspectives, one per semantic token.
    ::vita::loss::pdt semantic_loss() const
    {
        ::vita::loss::pdt pdt;
        pdt.perspectives = perspectives;
        pdt.tversky_eps = tversky_eps;
        return pdt;
    }

    /// L_sem from per-hypothesis losses (B, K) with the chosen strategy.
    torch::Tensor combine(const torch::Tensor& per_hypothesis) const
    {
        switch (strategy) {
        case semantic_strategy::independent: return ::vita::strategy::independent{}(per_hypothesis);
        case semantic_strategy::wta: return ::vita::strategy::wta{}(per_hypothesis);
        case semantic_strategy::relaxed_wta: {
            ::vita::strategy::relaxed_wta s;
            s.epsilon = relaxed_epsilon;
            return s(per_hypothesis);
        }
        case semantic_strategy::amcl: {
            ::vita::strategy::amcl s;
            s.temperature = amcl_temperature;
            return s(per_hypothesis);
        }
        }
        throw argument_error("argument 'strategy' is not a known semantic strategy");
    }

    VitaLossTerms operator()(const VitaOutput& out, const VitaTargets& t) const
    {
        check_at_least(lambda_geo, 0.0, "lambda_geo");
        check_at_least(lambda_slope, 0.0, "lambda_slope");
        check_at_least(lambda_elev, 0.0, "lambda_elev");
        sam2::check_tensor(t.label, "label", {"B", "H", "W"});
        const auto h = t.label.size(1), w = t.label.size(2);
        const auto label = t.label.to(torch::kFloat32);
        const auto valid = t.valid.defined() ? t.valid.to(torch::kFloat32) : torch::ones_like(label);
        const auto m = upsample_logits(out.semantic_logits, h, w);

        VitaLossTerms terms;
        const auto per_hypothesis = semantic_loss().per_image(m, label, valid);
        terms.semantic = combine(per_hypothesis);
        terms.semantic_per_token = per_hypothesis.detach().mean(0);
        terms.geometric = torch::zeros({}, m.options());
        terms.distill = torch::zeros({}, m.options());
        terms.slope = torch::zeros({}, m.options());
        terms.elev = torch::zeros({}, m.options());
        if (out.geometric_logits.defined()) {
            check_arg(t.slope.defined() && t.elev.defined(), "slope",
                      "and 'elev' pseudo-labels are needed by a model with geometric tokens");
            const auto risk = torch::sigmoid(upsample_logits(out.geometric_logits, h, w));
            const ::vita::loss::smooth_l1 l1{smooth_l1_beta};
            const auto term = [&](int c, const torch::Tensor& g, const char* name) {
                sam2::check_tensor(g, name, {"B", "H", "W"});
                auto [target, ok] = finite_target(g, t.geometry_valid);
                return l1.per_image(risk.select(1, c), target, ok).mean();
            };
            terms.slope = term(0, t.slope, "slope");
            terms.elev = term(1, t.elev, "elev");
            terms.geometric = lambda_slope * terms.slope + lambda_elev * terms.elev;
        }
        if (out.aux_depth.defined()) {
            check_arg(t.depth.defined(), "depth", "(teacher depth) is needed by a model with the aux depth head in training");
            sam2::check_tensor(t.depth, "depth", {"B", "H", "W"});
            auto [target, ok] = finite_target(t.depth, t.depth_valid);
            const auto pred =
                upsample_logits(out.aux_depth.unsqueeze(1), t.depth.size(1), t.depth.size(2)).squeeze(1);
            terms.distill = distill_loss.per_image(pred, target, ok).mean();
        }
        terms.total = terms.semantic + lambda_geo * (terms.geometric + terms.distill);
        return terms;
    }

private:
    /// The target with non-finite pixels set to 0, and the validity: `valid` (if given) and finite.
    static std::pair<torch::Tensor, torch::Tensor> finite_target(const torch::Tensor& y, const torch::Tensor& valid)
    {
        const auto yf = y.to(torch::kFloat32);
        auto ok = torch::isfinite(yf);
        if (valid.defined())
            ok = ok.logical_and(valid.to(torch::kBool));
        return {torch::where(ok, yf, torch::zeros_like(yf)), ok.to(torch::kFloat32)};
    }
};

}  // namespace vita::nn::vita_model
