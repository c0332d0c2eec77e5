#pragma once
/// @file
/// The `train_state` of a training checkpoint, shared by every trainer (`vita train`'s and
/// `vita sam2 pretrain`'s): reading it, and AdamW's moments in it as
/// `{parameter name: {"step", "exp_avg", "exp_avg_sq"}}`, so that a resumed run continues bit for bit.

#include <string>
#include <vector>

#include <torch/torch.h>

#include <vita/core/error.hpp>
#include <vita/nn/checkpoint/value.hpp>
#include <vita/nn/training/adamw.hpp>

namespace vita::nn::training {

/// The `train_state` dict of the checkpoint contents `top` read from `path`. Throws
/// `vita::io_error` for a file without one (a plain model file cannot be resumed).
inline const checkpoint::dict& train_state_of(const checkpoint::value& top, const std::string& path)
{
    const checkpoint::value* state = top.is(checkpoint::value::kind::dict) ? top.as_dict().find("train_state") : nullptr;
    if (!state || !state->is(checkpoint::value::kind::dict))
        throw io_error("file '" + path + "' is not a training checkpoint: it has no 'train_state' (a model file "
                       "cannot be resumed)");
    return state->as_dict();
}

/// The entry `key` of a `train_state` read from `path`; throws `vita::io_error` naming both when absent.
inline const checkpoint::value& train_state_field(const checkpoint::dict& state, const char* key, const std::string& path)
{
    const auto* v = state.find(key);
    if (!v)
        throw io_error("checkpoint '" + path + "': 'train_state' has no '" + key + "'");
    return *v;
}

/// The moments of every parameter that has been stepped, as a checkpoint dict (CPU tensors).
///
/// @code
/// state.set("optimizer", vita::nn::training::optimizer_state_contents(optimizer));
/// @endcode
inline checkpoint::dict optimizer_state_contents(const AdamW& optimizer)
{
    checkpoint::dict moments;
    for (const auto& [name, s] : optimizer.state()) {
        if (!s.exp_avg.defined())
            continue;
        checkpoint::dict m;
        m.set("step", s.step);
        m.set("exp_avg", s.exp_avg.detach().to(torch::kCPU).contiguous());
        m.set("exp_avg_sq", s.exp_avg_sq.detach().to(torch::kCPU).contiguous());
        moments.set(name, std::move(m));
    }
    return moments;
}

/// Restores the moments written by `optimizer_state_contents` into `optimizer` (a parameter
/// absent from `moments` had not been stepped: its state is cleared). Throws `vita::io_error`
/// naming `path` and the parameter for a missing entry or a moment of another shape.
inline void restore_optimizer_state(AdamW& optimizer, const checkpoint::dict& moments, const std::string& path)
{
    torch::NoGradGuard no_grad;
    std::vector<torch::Tensor> params;  // in the order of the optimiser's state
    for (const auto& g : optimizer.groups())
        params.insert(params.end(), g.params.begin(), g.params.end());
    std::size_t k = 0;
    for (auto& [name, ps] : optimizer.state()) {
        const auto& param = params[k++];
        const auto* m = moments.find(name);
        if (!m) {
            ps = {};
            continue;
        }
        const auto& d = m->as_dict();
        const auto tensor = [&](const char* key) {
            const auto* t = d.find(key);
            if (!t || !t->is(checkpoint::value::kind::tensor))
                throw io_error("checkpoint '" + path + "': optimiser state of '" + name + "' has no tensor '" + key + "'");
            const auto& v = t->as_tensor();
            if (!v.sizes().equals(param.sizes()))
                throw io_error("checkpoint '" + path + "': optimiser state '" + key + "' of '" + name +
                               "' does not have the parameter's shape");
            return v.to(param.options(), /*non_blocking=*/false, /*copy=*/true);
        };
        const auto* step = d.find("step");
        if (!step)
            throw io_error("checkpoint '" + path + "': optimiser state of '" + name + "' has no 'step'");
        ps.step = step->as_int();
        ps.exp_avg = tensor("exp_avg");
        ps.exp_avg_sq = tensor("exp_avg_sq");
    }
}

}  // namespace vita::nn::training
