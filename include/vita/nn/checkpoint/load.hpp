#pragma once
/// @file
/// Reading `torch.save` files: the whole saved object, or the state dict of a model checkpoint.
///
/// `read_checkpoint` unpickles `data.pkl` and loads each storage from its `data/<key>` record,
/// without a copy: every tensor views the record's buffer with the offset, sizes and strides that
/// were saved, and tensors that shared a storage when saved share it again. Tensors are always
/// placed on the CPU, whatever device they were saved from (like `map_location="cpu"`).
///
/// `load_checkpoint` returns the state dict of a model checkpoint: the `"model"` entry of a
/// top-level dict (the official SAM2 files, and vita's own, are `{"model": state_dict}`), or the
/// top-level dict itself when it maps names to tensors (`torch.save(model.state_dict())`).
///
/// @code
/// auto weights = vita::nn::checkpoint::load_checkpoint("sam2.1_hiera_base_plus.pt");
/// torch::Tensor w = weights["image_encoder.trunk.patch_embed.proj.weight"];  // (112, 3, 7, 7)
/// @endcode

#include <cstdint>
#include <limits>
#include <string>

#include <torch/types.h>

#include <vita/core/error.hpp>
#include <vita/nn/checkpoint/archive.hpp>
#include <vita/nn/checkpoint/unpickler.hpp>
#include <vita/nn/checkpoint/value.hpp>

namespace vita::nn::checkpoint {

/// The object that `torch.save` wrote to `path`. Throws `vita::io_error` naming the file for an
/// unreadable, truncated, corrupt or non-`torch.save` file, or a storage record of the wrong size.
inline value read_checkpoint(const std::string& path)
{
    archive_reader zip{path};
    if (zip.has_record("byteorder")) {
        const auto order = zip.read_record("byteorder");
        const std::string text(static_cast<const char*>(order.data_ptr()), static_cast<std::size_t>(order.numel()));
        if (text != "little")
            throw io_error("checkpoint '" + path + "' was written with byte order '" + text +
                           "'; vita reads little-endian files only");
    }
    const storage_loader load_storage = [&](const std::string& key, torch::Dtype dtype, std::int64_t numel) {
        const std::string name = "data/" + key;
        const auto bytes = zip.read_record(name);
        // A declared element count whose size in bytes does not fit in 64 bits (2^62 floats) is
        // refused before it is multiplied.
        const auto element = static_cast<std::int64_t>(c10::elementSize(dtype));
        if (numel < 0 || numel > std::numeric_limits<std::int64_t>::max() / element)
            throw corrupt_file_error("checkpoint '" + path + "' is corrupt: record '" + name + "' holds " +
                                     std::to_string(bytes.numel()) + " bytes but its storage declares " +
                                     std::to_string(numel) + " " + c10::toString(dtype) + " elements of " +
                                     std::to_string(element) + " bytes");
        const auto expected = numel * element;
        if (bytes.numel() != expected)
            throw corrupt_file_error("checkpoint '" + path + "' is corrupt: record '" + name + "' holds " +
                           std::to_string(bytes.numel()) + " bytes but its storage of " + std::to_string(numel) +
                           " " + c10::toString(dtype) + " elements needs " + std::to_string(expected));
        // The storage views the record's buffer; the deleter keeps the buffer alive.
        return torch::from_blob(
            bytes.data_ptr(), {numel}, [bytes](void*) {}, torch::TensorOptions().dtype(dtype));
    };
    const auto pickle = zip.read_record("data.pkl");
    return unpickle(pickle.data_ptr(), static_cast<std::size_t>(pickle.numel()), load_storage,
                    "'" + path + "' (data.pkl)");
}

/// The state dict of the model checkpoint at `path` (see the file comment). Throws
/// `vita::io_error` naming the file, and the first entry that is not a tensor, when the file holds
/// something else.
inline state_dict load_checkpoint(const std::string& path)
{
    const value top = read_checkpoint(path);
    if (!top.is(value::kind::dict))
        throw io_error("checkpoint '" + path + "' holds an object of type " + top.type_name() +
                       ", not a dict of tensors or {\"model\": state_dict}");
    const value* model = top.as_dict().find("model");
    const dict& tensors = model && model->is(value::kind::dict) ? model->as_dict() : top.as_dict();
    const std::string where = model ? "its \"model\" dict" : "its top-level dict";
    state_dict out;
    out.reserve(tensors.size());
    for (const auto& [key, v] : tensors) {
        if (!key.is(value::kind::string))
            throw io_error("checkpoint '" + path + "' is not a model checkpoint: " + where + " has a key of type " +
                           key.type_name() + ", where a state dict maps names to tensors");
        if (!v.is(value::kind::tensor))
            throw io_error("checkpoint '" + path + "' is not a model checkpoint: entry '" + key.as_string() + "' of " +
                           where + " is of type " + v.type_name() + ", where a state dict maps names to tensors");
        out.insert(key.as_string(), v.as_tensor());
    }
    return out;
}

}  // namespace vita::nn::checkpoint
