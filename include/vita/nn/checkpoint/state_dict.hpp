#pragma once
/// @file
/// Matching a state dict against a module's parameters and buffers, and copying it in.
///
/// The module's tensors are its `named_parameters()` and `named_buffers()` (LibTorch has no
/// non-persistent buffers), named with dots as in PyTorch. A file key that `options.skip`
/// accepts is neither loaded nor reported as unexpected; this is how SAM2's video-only tensors
/// are left out of an image model (`sam2_video_only`). Nothing is copied unless every check passes:
/// - a key of both whose shapes differ is always an error (`vita::shape_error`), since no reading
///   of the file could fill that tensor;
/// - with `strict` (the default), a module tensor the file lacks ("missing") or a file tensor the
///   module lacks ("unexpected") is an error too (`vita::io_error`); without it they are reported
///   in the result.
/// The messages name the source, the first offending keys and both shapes. Values are copied under
/// `torch::NoGradGuard`, converted to the module tensor's dtype and device (a float16 file fills
/// float32 parameters).
///
/// @code
/// auto result = vita::nn::checkpoint::load_state_dict(*model, vita::nn::checkpoint::load_checkpoint(path),
///                                                     {/*strict=*/true, vita::nn::checkpoint::sam2_video_only{}});
/// @endcode

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <torch/nn/module.h>
#include <torch/types.h>

#include <vita/core/error.hpp>
#include <vita/core/shape.hpp>
#include <vita/nn/checkpoint/value.hpp>

namespace vita::nn::checkpoint {

/// How `load_state_dict` matches a file against a module.
struct load_options
{
    /// Missing and unexpected keys are errors (true) or only reported (false).
    bool strict = true;
    /// File keys the module does not model and that are dropped without a report; none by default.
    std::function<bool(const std::string& key)> skip = {};
};

/// What `load_state_dict` did, key by key, in file order (`missing` in module order).
struct load_result
{
    std::vector<std::string> loaded;      ///< copied into the module
    std::vector<std::string> skipped;     ///< in the file, dropped by `options.skip`
    std::vector<std::string> missing;     ///< in the module, not in the file (left as they were)
    std::vector<std::string> unexpected;  ///< in the file, not in the module and not skipped
};

/// A module's parameters and buffers by name, in PyTorch's `state_dict()` order: each module's
/// own parameters, then its own buffers, then its children's, depth first.
inline state_dict state_dict_of(const torch::nn::Module& module)
{
    state_dict out;
    for (const auto& m : module.named_modules()) {
        const std::string prefix = m.key().empty() ? "" : m.key() + ".";
        for (const auto& p : m.value()->named_parameters(/*recurse=*/false))
            out.insert(prefix + p.key(), p.value());
        for (const auto& b : m.value()->named_buffers(/*recurse=*/false))
            out.insert(prefix + b.key(), b.value());
    }
    return out;
}

namespace detail {

inline std::string quoted_list(const std::vector<std::string>& keys, std::size_t shown = 5)
{
    std::string s;
    for (std::size_t i = 0; i < keys.size() && i < shown; ++i)
        s += (i ? ", '" : "'") + keys[i] + "'";
    if (keys.size() > shown)
        s += ", ... (" + std::to_string(keys.size() - shown) + " more)";
    return s;
}

}  // namespace detail

/// Copies `tensors` into `module` (see the file comment); `source` names the tensors in error
/// messages, e.g. "checkpoint 'sam2.1_hiera_tiny.pt'".
inline load_result load_state_dict(torch::nn::Module& module, const state_dict& tensors,
                                   const load_options& options = {},
                                   const std::string& source = "the state dict")
{
    auto targets = state_dict_of(module);
    load_result result;
    std::vector<std::string> mis_shaped;
    std::string first_shapes;
    for (const auto& item : tensors) {
        const auto& key = item.key();
        if (options.skip && options.skip(key)) {
            result.skipped.push_back(key);
            continue;
        }
        const torch::Tensor* target = targets.find(key);
        if (!target) {
            result.unexpected.push_back(key);
            continue;
        }
        if (target->sizes() != item.value().sizes()) {
            if (mis_shaped.empty())
                first_shapes = "'" + key + "' is " + vita::to_string(item.value().sizes().vec()) + " in the file but " +
                               vita::to_string(target->sizes().vec()) + " in the module";
            mis_shaped.push_back(key);
            continue;
        }
        result.loaded.push_back(key);
    }
    for (const auto& item : targets)
        if (!tensors.contains(item.key()))
            result.missing.push_back(item.key());

    const bool key_error = options.strict && (!result.missing.empty() || !result.unexpected.empty());
    if (!mis_shaped.empty() || key_error) {
        std::string message = source + " does not fit the module";
        if (!mis_shaped.empty())
            message += "; " + std::to_string(mis_shaped.size()) + " tensors differ in shape, first " + first_shapes;
        if (key_error && !result.missing.empty())
            message += "; " + std::to_string(result.missing.size()) +
                       " module tensors are missing: " + detail::quoted_list(result.missing);
        if (key_error && !result.unexpected.empty())
            message += "; " + std::to_string(result.unexpected.size()) +
                       " tensors are unexpected: " + detail::quoted_list(result.unexpected);
        if (!mis_shaped.empty())
            throw shape_error(message + " (a checkpoint of another model size?)");
        if (key_error && !result.missing.empty())
            throw missing_key_error(message);
        throw io_error(message);
    }

    torch::NoGradGuard no_grad;
    for (const auto& key : result.loaded)
        targets[key].copy_(tensors[key]);
    return result;
}

}  // namespace vita::nn::checkpoint
