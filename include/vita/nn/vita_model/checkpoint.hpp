#pragma once
/// @file
/// ViTA model files and initialisation from an official SAM2 checkpoint.
///
/// A ViTA model file is a `torch.save` zip (<vita/nn/checkpoint/save.hpp>) holding
/// `{"model": state_dict, "vita_config": {key: value, ...}, "format": "vita-model/1"}`: the
/// configuration as the flat key/value strings of `to_key_values`, so that loading rebuilds the
/// variant before checking the weights strictly; Python reads it with `torch.load(path)`.

#include <set>
#include <string>
#include <utility>
#include <vector>

#include <torch/torch.h>

#include <vita/core/error.hpp>
#include <vita/nn/checkpoint/load.hpp>
#include <vita/nn/checkpoint/save.hpp>
#include <vita/nn/checkpoint/state_dict.hpp>
#include <vita/nn/checkpoint/value.hpp>
#include <vita/nn/vita_model/config.hpp>
#include <vita/nn/vita_model/vita_model.hpp>

namespace vita::nn::vita_model {

/// What `init_from_sam2` did.
struct Sam2InitReport
{
    std::vector<std::string> used;    ///< SAM2 keys copied into the model (in file order)
    std::vector<std::string> unused;  ///< SAM2 keys not used (IoU/object-score heads, point prompts, video parts, ...)
    std::vector<std::string> random;  ///< model tensors left at their random initialisation (prompt tokens, aux head, ...)
};

/// The SAM2 key that initialises ViTA tensor `key`, or "" when none does. The mapping:
/// - `image_encoder.*`, `no_mem_embed`: the same keys; `conv_s0/1.*` ← `sam_mask_decoder.conv_s0/1.*`;
/// - `pe_layer.*`, `no_mask_embed.*` ← `sam_prompt_encoder.` + the same;
/// - `transformer.*`, `output_upscaling.*` ← `sam_mask_decoder.` + the same;
/// - semantic token / MLP k ← SAM2's multimask token / MLP 1 + (k mod 3) when K_s ≥ 2 (con, neu,
///   agg ← SAM2's three multimask outputs), the single-mask token / MLP 0 when K_s = 1;
/// - geometric token / MLP c ← the single-mask token / MLP 0 (both c; a choice: the paper is silent;
///   the single-mask output is SAM2's "whole object" prediction, the closest to a dense map);
/// - prompt tokens, the learned dense maps and the aux depth head: none (random).
/// Rows of the token tables are handled by `init_from_sam2` (they are slices of `mask_tokens.weight`).
inline std::string sam2_source_key(const std::string& key)
{
    const auto starts = [&](const char* p) { return key.rfind(p, 0) == 0; };
    if (starts("image_encoder.") || key == "no_mem_embed")
        return key;
    if (starts("conv_s0.") || starts("conv_s1.") || starts("transformer.") || starts("output_upscaling."))
        return "sam_mask_decoder." + key;
    if (starts("pe_layer.") || starts("no_mask_embed."))
        return "sam_prompt_encoder." + key;
    return "";
}

/// Initialises `model` from an official-format SAM2 state dict (see `sam2_source_key`). Throws
/// `vita::shape_error` naming the first mismatched tensor (a checkpoint of another size) and
/// `vita::io_error` when a needed key is missing; `source` names the state dict in messages.
inline Sam2InitReport init_from_sam2(VitaModelImpl& model, const checkpoint::state_dict& sam2,
                                     const std::string& source = "the SAM2 checkpoint")
{
    const auto need = [&](const std::string& key) -> const torch::Tensor& {
        const torch::Tensor* t = sam2.find(key);
        if (!t)
            throw missing_key_error(source + " has no tensor '" + key + "', which a SAM2 image model has");
        return *t;
    };
    std::set<std::string> used;
    checkpoint::state_dict mapped;
    const auto own = checkpoint::state_dict_of(model);
    for (const auto& item : own) {
        const auto from = sam2_source_key(item.key());
        if (from.empty())
            continue;
        mapped.insert(item.key(), need(from));
        used.insert(from);
    }
    const auto& mask_tokens = need("sam_mask_decoder.mask_tokens.weight");
    used.insert("sam_mask_decoder.mask_tokens.weight");
    const auto token_rows = [&](std::int64_t n, bool multimask) {
        std::vector<torch::Tensor> rows;
        for (std::int64_t k = 0; k < n; ++k)
            rows.push_back(mask_tokens[multimask ? 1 + k % 3 : 0]);
        return torch::stack(rows, 0);
    };
    const auto map_mlps = [&](const std::string& prefix, std::int64_t n, bool multimask) {
        for (std::int64_t k = 0; k < n; ++k)
            for (const char* layer : {"0", "1", "2"})
                for (const char* what : {"weight", "bias"}) {
                    const auto from = "sam_mask_decoder.output_hypernetworks_mlps." +
                                      std::to_string(multimask ? 1 + k % 3 : 0) + ".layers." + layer + "." + what;
                    mapped.insert(prefix + std::to_string(k) + ".layers." + layer + "." + what, need(from));
                    used.insert(from);
                }
    };
    const auto ks = model.options.semantic_tokens(), kg = model.options.geometric_tokens();
    mapped.insert("semantic_tokens.weight", token_rows(ks, ks >= 2));
    map_mlps("semantic_mlps.", ks, ks >= 2);
    if (kg > 0) {
        mapped.insert("geometric_tokens.weight", token_rows(kg, false));
        map_mlps("geometric_mlps.", kg, false);
    }
    const auto r = checkpoint::load_state_dict(model, mapped, {/*strict=*/false, {}}, source);
    Sam2InitReport report;
    for (const auto& item : sam2)
        (used.count(item.key()) ? report.used : report.unused).push_back(item.key());
    report.random = r.missing;
    return report;
}

/// The contents of a ViTA model file (see the file comment), to write as they are or with more
/// entries (a training checkpoint adds `train_state`).
inline checkpoint::dict vita_model_contents(const VitaConfig& config, const torch::nn::Module& model)
{
    checkpoint::dict weights;
    for (const auto& item : checkpoint::state_dict_of(model))
        weights.set(item.key(), item.value().detach().to(torch::kCPU).contiguous());
    checkpoint::dict cfg;
    for (const auto& [k, v] : to_key_values(config))
        cfg.set(k, v);
    checkpoint::dict top;
    top.set("format", "vita-model/1");
    top.set("vita_config", std::move(cfg));
    top.set("model", std::move(weights));
    return top;
}

/// Writes `model` and its configuration to `path` (see the file comment). Throws `vita::io_error`
/// when the file cannot be written.
inline void save_vita_model(const std::string& path, const VitaConfig& config, const torch::nn::Module& model)
{
    checkpoint::write_checkpoint(path, vita_model_contents(config, model));
}

/// The configuration embedded in the ViTA model file `path`. Throws `vita::io_error` when the file
/// is not one (e.g. an official SAM2 checkpoint) and `vita::argument_error` for a bad configuration.
inline VitaConfig read_vita_config(const std::string& path)
{
    const auto top = checkpoint::read_checkpoint(path);
    const checkpoint::value* cfg = top.is(checkpoint::value::kind::dict) ? top.as_dict().find("vita_config") : nullptr;
    if (!cfg || !cfg->is(checkpoint::value::kind::dict))
        throw missing_key_error("file '" + path + "' is not a ViTA model file: it has no 'vita_config' dict (write one with "
                       "`vita model init`)");
    std::vector<std::pair<std::string, std::string>> kv;
    for (const auto& [k, v] : cfg->as_dict()) {
        if (!k.is(checkpoint::value::kind::string) || !v.is(checkpoint::value::kind::string))
            throw io_error("file '" + path + "': 'vita_config' must map strings to strings");
        kv.emplace_back(k.as_string(), v.as_string());
    }
    return config_from_key_values(kv, "model file '" + path + "'");
}

/// Loads the weights of the ViTA model file `path` into `model`, strictly: a missing, unexpected
/// or mis-shaped tensor (a file of another variant) throws, naming the file and the keys.
inline void load_vita_weights(torch::nn::Module& model, const std::string& path)
{
    checkpoint::load_state_dict(model, checkpoint::load_checkpoint(path), {}, "model file '" + path + "'");
}

/// A ViTA model file's configuration and model, rebuilt from the configuration, weights loaded.
inline std::pair<VitaConfig, VitaModel> load_vita_model(const std::string& path)
{
    auto config = read_vita_config(path);
    VitaModel model(config.model);
    load_vita_weights(*model, path);
    return {std::move(config), std::move(model)};
}

}  // namespace vita::nn::vita_model
