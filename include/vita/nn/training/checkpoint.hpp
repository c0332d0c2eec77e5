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

#include <torch/torch.h>

#include <vita/core/error.hpp>
#include <vita/nn/checkpoint/load.hpp>
#include <vita/nn/checkpoint/save.hpp>
#include <vita/nn/checkpoint/value.hpp>
#include <vita/nn/training/train_state.hpp>
#include <vita/nn/training/trainer.hpp>
#include <vita/nn/vita_model/checkpoint.hpp>
#include <vita/train/options.hpp>

namespace vita::nn::training {

/// Writes the trainer's model, configuration, options, position and optimiser state to `path`.
inline void save_training_checkpoint(const std::string& path, const Trainer& trainer)
{
    auto top = vita_model::vita_model_contents(trainer.config(), *const_cast<Trainer&>(trainer).model());
    checkpoint::dict options;
    for (const auto& [k, v] : ::vita::train::to_key_values(trainer.options()))
        options.set(k, v);
    const auto& p = trainer.progress();
    checkpoint::dict state;
    state.set("format", "vita-train/1");
    state.set("train_config", std::move(options));
    state.set("epoch", p.epoch);
    state.set("batch_in_epoch", p.batch_in_epoch);
    state.set("step", p.step);
    state.set("best_iou", p.best_iou);
    state.set("best_epoch", p.best_epoch);
    state.set("optimizer", optimizer_state_contents(trainer.optimizer()));
    top.set("train_state", std::move(state));
    checkpoint::write_checkpoint_atomically(path, std::move(top));
}

/// The training options stored in the checkpoint `path`; throws `vita::io_error` for a file without
/// a training state (a plain model file).
inline ::vita::train::train_options read_training_options(const std::string& path)
{
    const auto top = checkpoint::read_checkpoint(path);
    const auto& cfg = train_state_field(train_state_of(top, path), "train_config", path);
    if (!cfg.is(checkpoint::value::kind::dict))
        throw io_error("file '" + path + "': 'train_state' has no 'train_config' dict");
    std::vector<std::pair<std::string, std::string>> kv;
    for (const auto& [k, v] : cfg.as_dict())
        kv.emplace_back(k.as_string(), v.as_string());
    return ::vita::train::train_options_from_key_values(kv, "checkpoint '" + path + "'");
}

/// Restores weights, optimiser moments and position from the checkpoint `path` into `trainer`,
/// whose model must be of the checkpoint's configuration. Throws `vita::io_error` for a file that
/// is not a training checkpoint or misses a parameter's state.
inline void load_training_checkpoint(const std::string& path, Trainer& trainer)
{
    const auto top = checkpoint::read_checkpoint(path);
    const auto& s = train_state_of(top, path);
    const auto field = [&](const char* key) -> const checkpoint::value& { return train_state_field(s, key, path); };
    vita_model::load_vita_weights(*trainer.model(), path);
    restore_optimizer_state(trainer.optimizer(), field("optimizer").as_dict(), path);
    auto& p = trainer.progress();
    p.epoch = field("epoch").as_int();
    p.batch_in_epoch = field("batch_in_epoch").as_int();
    p.step = field("step").as_int();
    p.best_iou = field("best_iou").as_double();
    p.best_epoch = field("best_epoch").as_int();
}

}  // namespace vita::nn::training
