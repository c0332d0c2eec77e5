#pragma once
/// @file
/// Parameter counts of a ViTA model per component (the paper's Table IV reports the inference total).

#include <cstdint>
#include <string>
#include <vector>

#include <torch/torch.h>

#include <vita/core/error.hpp>
#include <vita/nn/vita_model/vita_model.hpp>

namespace vita::nn::vita_model {

/// One component's parameter count (buffers, such as SAM2's random-Fourier matrix, excluded).
struct ParameterCount
{
    std::string component;
    std::int64_t count = 0;
    bool inference = true;  ///< part of the inference model (the aux depth head is not)
};

/// The parameters of `model` by component, every parameter in exactly one:
/// trunk, neck, high_res (conv_s0/conv_s1 + no_mem_embed, SAM2's image path beyond the encoder),
/// cmt (the two-way transformer), dense (the no-mask embedding, or the learned dense maps),
/// prompt_tokens, heads (semantic and geometric tokens, their hypernetwork MLPs and the upscaling),
/// aux_head (training only). The inference total is the sum of the rows with `inference`.
inline std::vector<ParameterCount> parameter_counts(const VitaModelImpl& model)
{
    std::vector<ParameterCount> rows = {{"trunk"}, {"neck"},   {"high_res"}, {"cmt"},
                                        {"dense"}, {"prompt_tokens"}, {"heads"}, {"aux_head", 0, false}};
    const auto component = [](const std::string& key) -> std::size_t {
        const auto starts = [&](const char* p) { return key.rfind(p, 0) == 0; };
        if (starts("image_encoder.trunk."))
            return 0;
        if (starts("image_encoder.neck."))
            return 1;
        if (starts("conv_s0.") || starts("conv_s1.") || key == "no_mem_embed")
            return 2;
        if (starts("transformer."))
            return 3;
        if (starts("no_mask_embed.") || key == "dense_embed" || key == "dense_pe")
            return 4;
        if (starts("prompt_tokens."))
            return 5;
        if (starts("semantic_") || starts("geometric_") || starts("output_upscaling."))
            return 6;
        if (starts("depth_head."))
            return 7;
        throw argument_error("parameter '" + key + "' belongs to no ViTA component");
    };
    for (const auto& p : model.named_parameters())
        rows[component(p.key())].count += p.value().numel();
    return rows;
}

/// The inference parameter count (all components but the aux head).
inline std::int64_t inference_parameters(const VitaModelImpl& model)
{
    std::int64_t n = 0;
    for (const auto& r : parameter_counts(model))
        if (r.inference)
            n += r.count;
    return n;
}

}  // namespace vita::nn::vita_model
