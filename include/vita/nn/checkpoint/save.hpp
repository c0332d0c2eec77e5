#pragma once
/// @file
/// Writing `torch.save`-compatible files: any checkpoint value, or a model's state dict.
///
/// vita's own model files use the format of the files it reads, so one loader serves official
/// and own checkpoints and Python reads vita's files with a plain `torch.load(path)` (also with
/// `weights_only=True`): a zip archive with `data.pkl` (pickle protocol 2), one `data/<n>` record
/// per tensor, `version` and `byteorder` ("little"). `save_checkpoint` writes
/// `{"model": state_dict}`, the layout of the official SAM2 checkpoints.
///
/// @code
/// vita::nn::checkpoint::save_checkpoint("vita_b+.pt", vita::nn::checkpoint::state_dict_of(*model));
/// // Python: torch.load("vita_b+.pt")["model"]["image_encoder.trunk.pos_embed"]
/// @endcode

#include <cstdint>
#include <string>
#include <vector>

#include <torch/types.h>

#include <vita/nn/checkpoint/archive.hpp>
#include <vita/nn/checkpoint/pickler.hpp>
#include <vita/nn/checkpoint/value.hpp>

namespace vita::nn::checkpoint {

/// Writes `object` to `path` as `torch.save(object, path)` would. Throws `vita::io_error` when the
/// file cannot be written and `vita::argument_error` for a tensor type checkpoints cannot hold.
inline void write_checkpoint(const std::string& path, const value& object)
{
    std::vector<torch::Tensor> storages;
    const std::string data = pickle(object, [&](const torch::Tensor& t) {
        storages.push_back(t);
        return std::to_string(storages.size() - 1);
    });
    archive_writer zip{path};
    zip.write_record("data.pkl", data.data(), data.size());
    zip.write_record("byteorder", "little", 6);
    for (std::size_t i = 0; i < storages.size(); ++i)
        zip.write_record("data/" + std::to_string(i), storages[i].data_ptr(), storages[i].nbytes());
    zip.finish();
}

/// Writes `{"model": tensors}` to `path`, the layout of the official SAM2 checkpoints.
inline void save_checkpoint(const std::string& path, const state_dict& tensors)
{
    dict model;
    for (const auto& item : tensors)
        model.set(item.key(), item.value());
    dict top;
    top.set("model", std::move(model));
    write_checkpoint(path, std::move(top));
}

}  // namespace vita::nn::checkpoint
