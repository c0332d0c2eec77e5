#pragma once
/// @file
/// Training checkpoints: a ViTA model file (<vita/nn/vita_model/checkpoint.hpp>, so `vita infer`
/// and `vita eval` read it as it is) plus a `train_state` entry with the training options, the
/// run's position, and the optimiser's moments; written atomically.
///
/// `train_state` = `{"format": "vita-train/1", "train_config": {key: value}, "epoch", "batch_in_epoch",
/// "step", "best_iou", "best_epoch", "optimizer": {parameter name: {"step", "exp_avg", "exp_avg_sq"}}}`.
/// The data order and augmentation are functions of (seed, epoch, index), so the position and the
/// seed in `train_config` restore them; the model has no other random state in training.

#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <fcntl.h>
#include <unistd.h>

#include <torch/torch.h>

#include <vita/core/error.hpp>
#include <vita/nn/checkpoint/load.hpp>
#include <vita/nn/checkpoint/save.hpp>
#include <vita/nn/checkpoint/value.hpp>
#include <vita/nn/training/trainer.hpp>
#include <vita/nn/vita_model/checkpoint.hpp>
#include <vita/train/options.hpp>

namespace vita::nn::training {

namespace detail {
/// Flushes `path` (a file or a folder) to the disk; throws `vita::io_error` on failure.
inline void fsync_path(const std::string& path)
{
    const int fd = ::open(path.c_str(), O_RDONLY);
    if (fd < 0)
        throw io_error("cannot open '" + path + "' to flush it to disk");
    const int rc = ::fsync(fd);
    ::close(fd);
    if (rc != 0)
        throw io_error("cannot flush '" + path + "' to disk");
}
}  // namespace detail

/// Writes `contents` to `path` so that `path` is always either the old file or the complete new
/// one: a temporary file next to it, fsync, rename, fsync of the folder.
inline void write_checkpoint_atomically(const std::string& path, const checkpoint::value& contents)
{
    const std::filesystem::path target(path);
    const auto tmp = target.string() + ".tmp";
    checkpoint::write_checkpoint(tmp, contents);
    detail::fsync_path(tmp);
    std::error_code ec;
    std::filesystem::rename(tmp, target, ec);
    if (ec)
        throw io_error("cannot rename '" + tmp + "' to '" + path + "': " + ec.message());
    const auto folder = target.has_parent_path() ? target.parent_path().string() : std::string(".");
    detail::fsync_path(folder);
}

/// Writes the trainer's model, configuration, options, position and optimiser state to `path`.
inline void save_training_checkpoint(const std::string& path, const Trainer& trainer)
{
    auto top = vita_model::vita_model_contents(trainer.config(), *const_cast<Trainer&>(trainer).model());
    checkpoint::dict options;
    for (const auto& [k, v] : ::vita::train::to_key_values(trainer.options()))
        options.set(k, v);
    checkpoint::dict moments;
    for (const auto& [name, s] : trainer.optimizer().state()) {
        if (!s.exp_avg.defined())
            continue;
        checkpoint::dict m;
        m.set("step", s.step);
        m.set("exp_avg", s.exp_avg.detach().to(torch::kCPU).contiguous());
        m.set("exp_avg_sq", s.exp_avg_sq.detach().to(torch::kCPU).contiguous());
        moments.set(name, std::move(m));
    }
    const auto& p = trainer.progress();
    checkpoint::dict state;
    state.set("format", "vita-train/1");
    state.set("train_config", std::move(options));
    state.set("epoch", p.epoch);
    state.set("batch_in_epoch", p.batch_in_epoch);
    state.set("step", p.step);
    state.set("best_iou", p.best_iou);
    state.set("best_epoch", p.best_epoch);
    state.set("optimizer", std::move(moments));
    top.set("train_state", std::move(state));
    write_checkpoint_atomically(path, std::move(top));
}

/// The training options stored in the checkpoint `path`; throws `vita::io_error` for a file without
/// a training state (a plain model file).
inline ::vita::train::train_options read_training_options(const std::string& path)
{
    const auto top = checkpoint::read_checkpoint(path);
    const checkpoint::value* state = top.is(checkpoint::value::kind::dict) ? top.as_dict().find("train_state") : nullptr;
    if (!state || !state->is(checkpoint::value::kind::dict))
        throw io_error("file '" + path + "' is not a training checkpoint: it has no 'train_state' (a model file "
                       "cannot be resumed)");
    const auto* cfg = state->as_dict().find("train_config");
    if (!cfg || !cfg->is(checkpoint::value::kind::dict))
        throw io_error("file '" + path + "': 'train_state' has no 'train_config'");
    std::vector<std::pair<std::string, std::string>> kv;
    for (const auto& [k, v] : cfg->as_dict())
        kv.emplace_back(k.as_string(), v.as_string());
    return ::vita::train::train_options_from_key_values(kv, "checkpoint '" + path + "'");
}

/// Restores weights, optimiser moments and position from the checkpoint `path` into `trainer`,
/// whose model must be of the checkpoint's configuration. Throws `vita::io_error` for a file that
/// is not a training checkpoint or misses a parameter's state.
inline void load_training_checkpoint(const std::string& path, Trainer& trainer)
{
    const auto top = checkpoint::read_checkpoint(path);
    const checkpoint::value* state = top.is(checkpoint::value::kind::dict) ? top.as_dict().find("train_state") : nullptr;
    if (!state || !state->is(checkpoint::value::kind::dict))
        throw io_error("file '" + path + "' is not a training checkpoint: it has no 'train_state'");
    const auto& s = state->as_dict();
    const auto field = [&](const char* key) -> const checkpoint::value& {
        const auto* v = s.find(key);
        if (!v)
            throw io_error("checkpoint '" + path + "': 'train_state' has no '" + key + "'");
        return *v;
    };
    vita_model::load_vita_weights(*trainer.model(), path);
    const auto& moments = field("optimizer").as_dict();
    torch::NoGradGuard no_grad;
    std::vector<torch::Tensor> params;  // in the order of the optimiser's state
    for (const auto& g : trainer.optimizer().groups())
        params.insert(params.end(), g.params.begin(), g.params.end());
    std::size_t k = 0;
    for (auto& [name, ps] : trainer.optimizer().state()) {
        const auto& param = params[k++];
        const auto* m = moments.find(name);
        if (!m) {
            ps = {};
            continue;  // a parameter that had not been stepped yet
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
    auto& p = trainer.progress();
    p.epoch = field("epoch").as_int();
    p.batch_in_epoch = field("batch_in_epoch").as_int();
    p.step = field("step").as_int();
    p.best_iou = field("best_iou").as_double();
    p.best_epoch = field("best_epoch").as_int();
}

}  // namespace vita::nn::training
