#pragma once
/// @file
/// The training settings of ViTA (paper Sec. IV-B, "Implementation Details", and SAM2's training
/// protocol where the paper is silent), and their strict reading from and writing to flat
/// key/value pairs (the `train.*` keys of a configuration file).

#include <cstdint>
#include <cstdio>
#include <exception>
#include <map>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <vita/core/error.hpp>

namespace vita::train {

/// The arithmetic of the training step (the device decides what is possible).
enum class precision
{
    automatic,  ///< bfloat16 autocast on CUDA, float32 elsewhere
    float32,    ///< float32 everywhere
    bfloat16,   ///< bfloat16 autocast (CUDA only)
};

/// Training settings. Defaults: the paper's (10 epochs, AdamW, cosine annealing, component-wise
/// learning rates 1e-5 image encoder, 5e-6 Cross-Modal Transformer and semantic branch, 5e-4
/// geometric branch) and, where the paper gives none, SAM2's training configuration (weight decay
/// 0.1 except on biases and norms; gradient clipping at norm 0.1; β = (0.9,
/// 0.999)). The batch size is not in the paper; 4 fits a 24 GB GPU at 512² with B+.
struct train_options
{
    std::int64_t epochs = 10;          ///< ≥ 1
    std::int64_t max_steps = 0;        ///< optimiser steps to stop after (0: all epochs); the schedule still spans the epochs
    std::int64_t batch_size = 4;       ///< global batch (images per optimiser step, over all accumulation steps and ranks)
    std::int64_t accumulate = 1;       ///< micro-batches per optimiser step; batch_size must be a multiple
    double lr_encoder = 1e-5;          ///< image encoder (trunk, neck, no_mem_embed)
    double lr_decoder = 5e-6;          ///< CMT, prompt and semantic tokens, semantic MLPs, upscaling, dense embeddings
    double lr_geometric = 5e-4;        ///< geometric tokens and MLPs, auxiliary depth head
    double weight_decay = 0.1;         ///< decoupled (AdamW), on weight matrices and kernels only
    double beta1 = 0.9;
    double beta2 = 0.999;
    double adam_eps = 1e-8;
    double grad_clip = 0.1;            ///< max global gradient L2 norm; 0 = no clipping
    std::int64_t warmup_steps = 0;     ///< linear warm-up (optimiser steps)
    double final_lr_ratio = 0.0;       ///< cosine end value as a fraction of the base rate
    std::uint64_t seed = 0;            ///< initialisation, data order and augmentation
    std::int64_t log_every = 10;       ///< optimiser steps per progress line
    std::int64_t checkpoint_every = 0; ///< optimiser steps between mid-epoch checkpoints (0: end of epoch only)
    precision arithmetic = precision::automatic;
    /// aMCL's annealing (models with `strategy: amcl`): the temperature of epoch e is
    /// T(e) = max(floor, T₀ · decay^e) with T₀ the model's `amcl_temperature`
    /// (<vita/strategy/schedule/exponential.hpp>); decay ∈ (0, 1], 1 (the default) keeps T₀.
    double amcl_temperature_decay = 1.0;
    double amcl_temperature_floor = 1e-3;  ///< ≥ 0

    /// Throws `vita::argument_error` naming `source` and the key of the first impossible value.
    void validate(const std::string& source = "the training options") const
    {
        const auto fail = [&](const std::string& key, const std::string& what) {
            throw argument_error(source + ": key 'train." + key + "' " + what);
        };
        if (epochs < 1)
            fail("epochs", "must be >= 1");
        if (max_steps < 0)
            fail("max_steps", "must be >= 0");
        if (batch_size < 1)
            fail("batch_size", "must be >= 1");
        if (accumulate < 1 || batch_size % accumulate != 0)
            fail("accumulate", "must be >= 1 and divide batch_size (" + std::to_string(batch_size) + ")");
        for (const auto& [key, v] : {std::pair<const char*, double>{"lr.encoder", lr_encoder},
                                     {"lr.decoder", lr_decoder},
                                     {"lr.geometric", lr_geometric},
                                     {"weight_decay", weight_decay},
                                     {"grad_clip", grad_clip}})
            if (!(v >= 0))
                fail(key, "is " + std::to_string(v) + " but must be >= 0");
        if (!(beta1 >= 0 && beta1 < 1) || !(beta2 >= 0 && beta2 < 1))
            fail("beta1", "and 'train.beta2' must be in [0, 1)");
        if (!(adam_eps > 0))
            fail("adam_eps", "must be > 0");
        if (warmup_steps < 0)
            fail("warmup_steps", "must be >= 0");
        if (!(final_lr_ratio >= 0 && final_lr_ratio <= 1))
            fail("final_lr_ratio", "must be in [0, 1]");
        if (log_every < 1)
            fail("log_every", "must be >= 1");
        if (checkpoint_every < 0)
            fail("checkpoint_every", "must be >= 0");
        if (!(amcl_temperature_decay > 0 && amcl_temperature_decay <= 1))
            fail("amcl_temperature_decay", "must be in (0, 1]");
        if (!(amcl_temperature_floor >= 0))
            fail("amcl_temperature_floor", "must be >= 0");
    }
};

namespace detail {
inline const std::pair<precision, const char*> precision_names[] = {
    {precision::automatic, "auto"}, {precision::float32, "float32"}, {precision::bfloat16, "bfloat16"}};

inline std::string format_number(double v)
{
    for (int digits : {15, 17}) {
        char buf[40];
        std::snprintf(buf, sizeof buf, "%.*g", digits, v);
        if (digits == 17 || std::stod(buf) == v)
            return buf;
    }
    return {};
}
}  // namespace detail

/// The options as `train.*` key/value pairs, every key that `train_options_from_key_values` reads.
inline std::vector<std::pair<std::string, std::string>> to_key_values(const train_options& o)
{
    using detail::format_number;
    std::string arithmetic;
    for (const auto& [p, n] : detail::precision_names)
        if (p == o.arithmetic)
            arithmetic = n;
    return {{"train.epochs", std::to_string(o.epochs)},
            {"train.max_steps", std::to_string(o.max_steps)},
            {"train.batch_size", std::to_string(o.batch_size)},
            {"train.accumulate", std::to_string(o.accumulate)},
            {"train.lr.encoder", format_number(o.lr_encoder)},
            {"train.lr.decoder", format_number(o.lr_decoder)},
            {"train.lr.geometric", format_number(o.lr_geometric)},
            {"train.weight_decay", format_number(o.weight_decay)},
            {"train.beta1", format_number(o.beta1)},
            {"train.beta2", format_number(o.beta2)},
            {"train.adam_eps", format_number(o.adam_eps)},
            {"train.grad_clip", format_number(o.grad_clip)},
            {"train.warmup_steps", std::to_string(o.warmup_steps)},
            {"train.final_lr_ratio", format_number(o.final_lr_ratio)},
            {"train.seed", std::to_string(o.seed)},
            {"train.log_every", std::to_string(o.log_every)},
            {"train.checkpoint_every", std::to_string(o.checkpoint_every)},
            {"train.amcl_temperature_decay", format_number(o.amcl_temperature_decay)},
            {"train.amcl_temperature_floor", format_number(o.amcl_temperature_floor)},
            {"train.precision", arithmetic}};
}

/// Reads the `train.*` keys of `kv` (other keys are left to their readers) onto `base`; `source`
/// names them in errors. Strict: an unknown `train.` key, a malformed value or a repeated key
/// throws `vita::argument_error` naming `source` and the key. The result is validated.
inline train_options train_options_from_key_values(const std::vector<std::pair<std::string, std::string>>& kv,
                                                   const std::string& source, train_options base = {})
{
    std::map<std::string, int> seen;
    const auto fail = [&](const std::string& key, const std::string& value, const std::string& what) {
        throw argument_error(source + ": key '" + key + "' = '" + value + "' " + what);
    };
    const auto parse = [&](const std::string& key, const std::string& v, auto& out) {
        using T = std::decay_t<decltype(out)>;
        std::size_t used = 0;
        try {
            if constexpr (std::is_same_v<T, double>)
                out = std::stod(v, &used);
            else if constexpr (std::is_same_v<T, std::uint64_t>)
                out = (!v.empty() && v[0] == '-') ? (used = 0, T{}) : static_cast<T>(std::stoull(v, &used));
            else
                out = static_cast<T>(std::stoll(v, &used));
        } catch (const std::exception&) {
            used = 0;
        }
        if (used == 0 || used != v.size())
            fail(key, v, std::is_same_v<T, double> ? "is not a number" : "is not a non-negative integer");
    };
    for (const auto& [key, v] : kv) {
        if (key.rfind("train.", 0) != 0)
            continue;
        if (++seen[key] > 1)
            fail(key, v, "is given twice");
        const auto k = key.substr(6);
        if (k == "epochs") parse(key, v, base.epochs);
        else if (k == "max_steps") parse(key, v, base.max_steps);
        else if (k == "batch_size") parse(key, v, base.batch_size);
        else if (k == "accumulate") parse(key, v, base.accumulate);
        else if (k == "lr.encoder") parse(key, v, base.lr_encoder);
        else if (k == "lr.decoder") parse(key, v, base.lr_decoder);
        else if (k == "lr.geometric") parse(key, v, base.lr_geometric);
        else if (k == "weight_decay") parse(key, v, base.weight_decay);
        else if (k == "beta1") parse(key, v, base.beta1);
        else if (k == "beta2") parse(key, v, base.beta2);
        else if (k == "adam_eps") parse(key, v, base.adam_eps);
        else if (k == "grad_clip") parse(key, v, base.grad_clip);
        else if (k == "warmup_steps") parse(key, v, base.warmup_steps);
        else if (k == "final_lr_ratio") parse(key, v, base.final_lr_ratio);
        else if (k == "seed") parse(key, v, base.seed);
        else if (k == "log_every") parse(key, v, base.log_every);
        else if (k == "checkpoint_every") parse(key, v, base.checkpoint_every);
        else if (k == "amcl_temperature_decay") parse(key, v, base.amcl_temperature_decay);
        else if (k == "amcl_temperature_floor") parse(key, v, base.amcl_temperature_floor);
        else if (k == "precision") {
            bool found = false;
            for (const auto& [p, n] : detail::precision_names)
                if (v == n) {
                    base.arithmetic = p;
                    found = true;
                }
            if (!found)
                fail(key, v, "is not one of auto, float32, bfloat16");
        } else {
            fail(key, v, "is not a training key (see `vita train --help`)");
        }
    }
    base.validate(source);
    return base;
}

}  // namespace vita::train
