#pragma once
/// @file
/// ViTA's inference output: P, the uncertainty, C, R_slope, R_elev and T at the input size, by the
/// library's post-processing (<vita/pipeline/postprocess.hpp>) on the torch backend, with the
/// uncertainty measure and the fusion policy as template parameters or a run-time choice.

#include <cstdint>
#include <limits>
#include <string>

#include <torch/torch.h>

#include <vita/backend/torch.hpp>
#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/fusion/conservative_product.hpp>
#include <vita/fusion/min_of_factors.hpp>
#include <vita/fusion/semantic_only.hpp>
#include <vita/fusion/weighted_geometric_mean.hpp>
#include <vita/nn/sam2/utils.hpp>
#include <vita/nn/vita_model/vita_model.hpp>
#include <vita/pipeline/postprocess.hpp>
#include <vita/uncertainty/entropy.hpp>
#include <vita/uncertainty/stddev.hpp>
#include <vita/uncertainty/variance.hpp>

namespace vita::nn::vita_model {

/// The maps of `infer`, each (B, H, W) at the requested output size, float.
struct VitaInference
{
    torch::Tensor probability;     ///< P = mean_k σ(M_k)
    torch::Tensor uncertainty;     ///< u = measure(P, p_var); p_var itself with the paper's `uncertainty::variance`
    torch::Tensor confidence;      ///< C = 1 − α u / (max u + ε)
    torch::Tensor r_slope;         ///< σ(G_slope); undefined without geometric tokens
    torch::Tensor r_elev;          ///< σ(G_elev); undefined without geometric tokens
    torch::Tensor traversability;  ///< T = fusion(C, P, R_slope, R_elev)
};

/// The library's uncertainty measures, for a run-time choice (configurations, the program).
enum class uncertainty_measure { variance, stddev, entropy };
/// The library's fusion policies, for a run-time choice.
enum class fusion_policy { conservative_product, min_of_factors, weighted_geometric_mean, semantic_only };

/// Bilinear resize of logits (B, K, h, w) to (B, K, H, W), SAM2's `postprocess_masks`
/// (align_corners = false).
inline torch::Tensor upsample_logits(const torch::Tensor& logits, std::int64_t height, std::int64_t width)
{
    sam2::check_tensor(logits, "logits", {"B", "K", "h", "w"});
    check_arg(height > 0 && width > 0, "size", "must be positive");
    if (logits.size(2) == height && logits.size(3) == width)
        return logits;
    return torch::nn::functional::interpolate(logits, torch::nn::functional::InterpolateFuncOptions()
                                                          .size(std::vector<std::int64_t>{height, width})
                                                          .mode(torch::kBilinear)
                                                          .align_corners(false));
}

/// Post-processes the model's logits (Sec. III-D "Uncertainty Estimation" and III-F "Traversability
/// Score Fusion") with `post`, a `vita::pipeline::postprocess<Measure, Fusion>` whose policies may
/// be the library's or user-defined ones (any struct with the policy's call operator):
/// M and G are upsampled bilinearly to (height, width) first, then
/// \f[ \mathbf{P},\ \mathbf{p}_{var},\ \mathbf{C},\ \mathbf{T} = \text{post}(\mathbf{M}, \mathbf{G}). \f]
/// The variants without a piece are the same formulas with that piece's neutral value, which is
/// what the ablations A1–A3 mean:
/// - K_s = 1 (A1, A3): the single map is passed as two identical hypotheses, so P = σ(M₁) and
///   p_var = 0 exactly, hence C = 1;
/// - K_g = 0 (A1, A2): the geometric logits are the lowest finite float, so R_slope = R_elev = 0
///   exactly (σ underflows to 0); the returned `r_slope`/`r_elev` are then undefined.
///
/// Shapes: out.semantic_logits (B, K_s, h, w), out.geometric_logits (B, 2, h, w) or undefined → maps (B, H, W).
///
/// @code
/// auto maps = vita::nn::vita_model::infer(model->forward(x), 512, 512);   // the paper's policies
/// auto mine = vita::nn::vita_model::infer(out, 512, 512, vita::pipeline::postprocess<vita::uncertainty::variance, my_fusion>{});
/// @endcode
template <class Measure = ::vita::uncertainty::variance, class Fusion = ::vita::fusion::conservative_product>
VitaInference infer(const VitaOutput& out, std::int64_t height, std::int64_t width,
                    const ::vita::pipeline::postprocess<Measure, Fusion>& post = {})
{
    sam2::check_tensor(out.semantic_logits, "semantic_logits", {"B", "K", "h", "w"});
    auto m = upsample_logits(out.semantic_logits.to(torch::kFloat32), height, width);
    if (m.size(1) == 1)
        m = torch::cat({m, m}, 1);
    const bool has_geometry = out.geometric_logits.defined();
    torch::Tensor g;
    if (has_geometry) {
        sam2::check_tensor(out.geometric_logits, "geometric_logits", {"B", "2", "h", "w"});
        g = upsample_logits(out.geometric_logits.to(torch::kFloat32), height, width);
    } else {
        g = torch::full({m.size(0), 2, height, width}, std::numeric_limits<float>::lowest(), m.options());
    }
    auto r = post(m, g);
    VitaInference maps;
    maps.probability = std::move(r.probability);
    maps.uncertainty = std::move(r.uncertainty);
    maps.confidence = std::move(r.confidence);
    maps.traversability = std::move(r.traversability);
    if (has_geometry) {
        const auto risk = torch::sigmoid(g);
        maps.r_slope = risk.select(1, 0);
        maps.r_elev = risk.select(1, 1);
    }
    return maps;
}

/// `infer` with the measure and the fusion policy chosen at run time among the library's, with
/// the confidence's α (paper: 0.7). The policies' own parameters keep their defaults.
inline VitaInference infer(const VitaOutput& out, std::int64_t height, std::int64_t width, uncertainty_measure measure,
                           fusion_policy fusion, double alpha = 0.7)
{
    const auto with_fusion = [&](auto measure_policy) {
        const auto run = [&](auto fusion_policy_value) {
            ::vita::pipeline::postprocess<decltype(measure_policy), decltype(fusion_policy_value)> post;
            post.confidence.alpha = alpha;
            return infer(out, height, width, post);
        };
        switch (fusion) {
        case fusion_policy::conservative_product: return run(::vita::fusion::conservative_product{});
        case fusion_policy::min_of_factors: return run(::vita::fusion::min_of_factors{});
        case fusion_policy::weighted_geometric_mean: return run(::vita::fusion::weighted_geometric_mean{});
        case fusion_policy::semantic_only: return run(::vita::fusion::semantic_only{});
        }
        throw argument_error("argument 'fusion' is not a known fusion policy");
    };
    switch (measure) {
    case uncertainty_measure::variance: return with_fusion(::vita::uncertainty::variance{});
    case uncertainty_measure::stddev: return with_fusion(::vita::uncertainty::stddev{});
    case uncertainty_measure::entropy: return with_fusion(::vita::uncertainty::entropy{});
    }
    throw argument_error("argument 'measure' is not a known uncertainty measure");
}

}  // namespace vita::nn::vita_model
