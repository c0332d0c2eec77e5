#pragma once
/// @file
/// The optimiser's parameter groups of a ViTA model: the paper's component-wise learning rates
/// (Sec. IV-B) crossed with SAM2's weight-decay rule.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <torch/torch.h>

#include <vita/core/error.hpp>
#include <vita/nn/vita_model/vita_model.hpp>
#include <vita/train/options.hpp>

namespace vita::nn::training {

/// The three components that the paper trains at different learning rates.
enum class component
{
    encoder,    ///< SAM2's image path: `image_encoder.*`, `no_mem_embed` (paper: 1e-5)
    decoder,    ///< the CMT and the semantic branch: `transformer.*`, prompt and semantic tokens and
                ///< MLPs, `output_upscaling.*`, `conv_s0/1.*`, the dense embeddings (paper: 5e-6)
    geometric,  ///< the geometric branch: geometric tokens and MLPs, the aux depth head (paper: 5e-4)
};

/// The component of the ViTA parameter `key`; throws `vita::argument_error` for a key of no component.
inline component component_of(const std::string& key)
{
    const auto starts = [&](const char* p) { return key.rfind(p, 0) == 0; };
    if (starts("image_encoder.") || key == "no_mem_embed")
        return component::encoder;
    if (starts("geometric_") || starts("depth_head."))
        return component::geometric;
    if (starts("transformer.") || starts("prompt_tokens.") || starts("semantic_") || starts("output_upscaling.") ||
        starts("conv_s0.") || starts("conv_s1.") || starts("no_mask_embed.") || key == "dense_embed" || key == "dense_pe")
        return component::decoder;
    throw argument_error("parameter '" + key + "' belongs to no ViTA component");
}

/// One group of parameters sharing a base learning rate and a weight decay.
struct ParameterGroup
{
    std::string name;                  ///< e.g. "encoder" or "encoder/no_decay"
    double lr = 0;                     ///< base learning rate (the schedule multiplies it)
    double weight_decay = 0;
    std::vector<std::string> names;    ///< parameter names, in model order
    std::vector<torch::Tensor> params;
};

/// The trainable parameters of `model` in up to six groups: each component at its learning rate
/// (`o.lr_encoder`, `o.lr_decoder`, `o.lr_geometric`), split by SAM2's weight-decay rule —
/// `o.weight_decay` on tensors of two or more dimensions (weight matrices, convolution kernels,
/// token tables, embeddings), none on vectors (biases, LayerNorm and LayerNorm2d scales), as
/// SAM2's configs exempt `*bias*` and LayerNorm. Frozen parameters (`requires_grad` false, e.g.
/// the encoder with `freeze_encoder`) are left out; empty groups are dropped.
inline std::vector<ParameterGroup> parameter_groups(const vita_model::VitaModelImpl& model,
                                                    const ::vita::train::train_options& o)
{
    std::vector<ParameterGroup> groups;
    for (const auto& [name, lr] : {std::pair<const char*, double>{"encoder", o.lr_encoder},
                                   {"decoder", o.lr_decoder},
                                   {"geometric", o.lr_geometric}}) {
        groups.push_back({name, lr, o.weight_decay, {}, {}});
        groups.push_back({std::string(name) + "/no_decay", lr, 0.0, {}, {}});
    }
    for (const auto& p : model.named_parameters()) {
        if (!p.value().requires_grad())
            continue;
        const auto g = 2 * static_cast<std::size_t>(component_of(p.key())) + (p.value().dim() <= 1 ? 1 : 0);
        groups[g].names.push_back(p.key());
        groups[g].params.push_back(p.value());
    }
    std::vector<ParameterGroup> used;
    for (auto& g : groups)
        if (!g.params.empty())
            used.push_back(std::move(g));
    return used;
}

}  // namespace vita::nn::training
