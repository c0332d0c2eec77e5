#pragma once
/// @file
/// vita's own model files: a module's state dict saved and loaded in the `torch.save` format.
///
/// `save_model` writes `{"model": state_dict_of(module)}` (see save.hpp), the layout of the
/// official SAM2 checkpoints, so that `load_model` reads vita's files and Meta's alike and Python
/// reads vita's with `torch.load(path)["model"]`. The file stores tensors only: the module is
/// rebuilt from its options before loading, as with `Module::load_state_dict` in PyTorch.
///
/// @code
/// vita::nn::checkpoint::save_model(*model, "model.pt");
/// vita::nn::checkpoint::load_model(*other, "model.pt");   // strict: the same architecture
/// @endcode

#include <string>

#include <torch/nn/module.h>

#include <vita/nn/checkpoint/load.hpp>
#include <vita/nn/checkpoint/save.hpp>
#include <vita/nn/checkpoint/state_dict.hpp>

namespace vita::nn::checkpoint {

/// Writes `module`'s parameters and buffers to `path` as `{"model": state_dict}`.
inline void save_model(const torch::nn::Module& module, const std::string& path)
{
    save_checkpoint(path, state_dict_of(module));
}

/// Loads the model checkpoint at `path` into `module` (see `load_state_dict`); errors name the file.
inline load_result load_model(torch::nn::Module& module, const std::string& path, const load_options& options = {})
{
    return load_state_dict(module, load_checkpoint(path), options, "checkpoint '" + path + "'");
}

}  // namespace vita::nn::checkpoint
