#pragma once
/// @file
/// Writing `torch.save`-compatible files: any checkpoint value, or a model's state dict.
///
/// vita's own model files use the format of the files it reads, so one loader serves official
/// and own checkpoints and Python reads vita's files with a plain `torch.load(path)` (also with
/// `weights_only=True`): a zip archive with `data.pkl` (pickle protocol 2), one `data/<n>` record
/// per tensor, `version` and `byteorder` ("little"). `save_checkpoint` writes
/// `{"model": state_dict}`, the layout of the official SAM2 checkpoints; `write_checkpoint_atomically`
/// replaces a file so that it is always the old or the complete new one (training checkpoints).
///
/// @code
/// vita::nn::checkpoint::save_checkpoint("vita_b+.pt", vita::nn::checkpoint::state_dict_of(*model));
/// // Python: torch.load("vita_b+.pt")["model"]["image_encoder.trunk.pos_embed"]
/// @endcode

#include <cstdint>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include <fcntl.h>
#include <unistd.h>

#include <torch/types.h>

#include <vita/core/error.hpp>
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
inline void write_checkpoint_atomically(const std::string& path, const value& contents)
{
    const std::filesystem::path target(path);
    const auto tmp = target.string() + ".tmp";
    write_checkpoint(tmp, contents);
    detail::fsync_path(tmp);
    std::error_code ec;
    std::filesystem::rename(tmp, target, ec);
    if (ec)
        throw io_error("cannot rename '" + tmp + "' to '" + path + "': " + ec.message());
    const auto folder = target.has_parent_path() ? target.parent_path().string() : std::string(".");
    detail::fsync_path(folder);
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
