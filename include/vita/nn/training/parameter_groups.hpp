#pragma once
/// @file
/// The optimiser's parameter groups: components at their own learning rates crossed with SAM2's
/// weight-decay rule (`grouped_parameters`), and the ViTA model's components with the paper's
/// component-wise learning rates (Sec. IV-B).

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <torch/torch.h>

#include <vita/core/check.hpp>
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

/// A component's name and base learning rate, for `grouped_parameters`.
struct ComponentRate
{
    std::string name;
    double lr = 0;
};

/// The trainable parameters of `model` in up to 2·C groups: component c = `component_index(key)`
/// (0 … C − 1, C = `rates.size()`) at `rates[c].lr`, split by SAM2's weight-decay rule —
/// `weight_decay` on tensors of two or more dimensions (weight matrices, convolution kernels,
/// token tables, embeddings), none on vectors (biases, LayerNorm and LayerNorm2d scales), as
/// SAM2's configs exempt `*bias*` and LayerNorm. Frozen parameters (`requires_grad` false) are
/// left out; empty groups are dropped. Throws `vita::argument_error` for an index out of range.
template <class ComponentIndex>
std::vector<ParameterGroup> grouped_parameters(const torch::nn::Module& model, const std::vector<ComponentRate>& rates,
                                               double weight_decay, ComponentIndex component_index)
{
    std::vector<ParameterGroup> groups;
    for (const auto& r : rates) {
        groups.push_back({r.name, r.lr, weight_decay, {}, {}});
        groups.push_back({r.name + "/no_decay", r.lr, 0.0, {}, {}});
    }
    for (const auto& p : model.named_parameters()) {
        if (!p.value().requires_grad())
            continue;
        const auto c = static_cast<std::size_t>(component_index(p.key()));
        check_arg(c < rates.size(), "component_index", "gave " + std::to_string(c) + " for parameter '" + p.key() +
                                                           "' but there are " + std::to_string(rates.size()) + " components");
        const auto g = 2 * c + (p.value().dim() <= 1 ? 1 : 0);
        groups[g].names.push_back(p.key());
        groups[g].params.push_back(p.value());
    }
    std::vector<ParameterGroup> used;
    for (auto& g : groups)
        if (!g.params.empty())
            used.push_back(std::move(g));
    return used;
}

/// The trainable parameters of a ViTA model in up to six groups: each component (`component_of`)
/// at its learning rate (`o.lr_encoder`, `o.lr_decoder`, `o.lr_geometric`), with `o.weight_decay`
/// by `grouped_parameters`' rule (frozen parameters, e.g. the encoder with `freeze_encoder`, are
/// left out).
inline std::vector<ParameterGroup> parameter_groups(const vita_model::VitaModelImpl& model,
                                                    const ::vita::train::train_options& o)
{
    return grouped_parameters(model, {{"encoder", o.lr_encoder}, {"decoder", o.lr_decoder}, {"geometric", o.lr_geometric}},
                              o.weight_decay, [](const std::string& key) { return component_of(key); });
}

}  // namespace vita::nn::training
