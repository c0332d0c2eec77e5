#pragma once
// Configurations of the `vita` program: built-in presets and YAML files, layered.
//
// `--config` may be given several times; each layer is a preset name (a1-genie … a5-vita, the
// -cpu twins) or a YAML file of the keys of <vita/nn/vita_model/config.hpp>, of `train.*`
// (<vita/train/options.hpp>) and of `augment.*` (the data augmentation). YAML maps and lists are
// read as dotted keys (perspectives: [{focal_alpha: 0.2, ...}] → perspectives.0.focal_alpha), a
// list of plain values as one comma-separated value (stages: [1, 1, 2, 1] → "1,1,2,1").
// A later layer's key replaces an earlier layer's; a preset layer is the key `preset`. The name
// is the last layer's `name` key, else the first layer's preset name or file stem.
#include <algorithm>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#ifdef VITA_APP_WITH_YAML
#include <yaml-cpp/yaml.h>
#endif

#include <vita/core/error.hpp>
#include <vita/nn/vita_model/config.hpp>

namespace vita::app {

using key_values = std::vector<std::pair<std::string, std::string>>;

#ifdef VITA_APP_WITH_YAML
/// The most YAML nodes a config file may hold once its aliases are expanded: a configuration has
/// about a hundred, and aliases of aliases (`b: [*a, *a]`, `c: [*b, *b]`, ...) double the count at
/// each level, so a 600-byte file could otherwise name 2^24 values.
inline constexpr std::size_t max_config_nodes = 100000;

/// The YAML document as flat key/value pairs (maps joined with '.', list items by index). Throws
/// `argument_error` naming the file for a key that is not a plain scalar (YAML's `? [a, b]`) and
/// for more than `max_config_nodes` nodes (`nodes` counts them).
inline void flatten_yaml(const YAML::Node& node, const std::string& prefix, const std::string& path, key_values& out,
                         std::size_t& nodes)
{
    if (++nodes > max_config_nodes)
        throw argument_error("config '" + path + "' holds more than " + std::to_string(max_config_nodes) +
                             " values once its YAML aliases are expanded; a configuration has about a hundred");
    if (node.IsMap()) {
        for (const auto& item : node) {
            if (!item.first.IsScalar())
                throw argument_error("config '" + path + "': a key" + (prefix.empty() ? "" : " under '" + prefix + "'") +
                                     " is a YAML " + (item.first.IsSequence() ? "list" : "map or null") +
                                     ", not a name");
            const auto key = item.first.as<std::string>();
            flatten_yaml(item.second, prefix.empty() ? key : prefix + "." + key, path, out, nodes);
        }
    } else if (node.IsSequence()) {
        const bool scalars = std::all_of(node.begin(), node.end(), [](const YAML::Node& n) { return n.IsScalar(); });
        if (scalars && node.size() > 0) {  // [1, 1, 2, 1] → "1,1,2,1"
            std::string joined;
            for (const auto& n : node)
                joined += (joined.empty() ? "" : ",") + n.as<std::string>();
            out.emplace_back(prefix, joined);
            return;
        }
        for (std::size_t i = 0; i < node.size(); ++i)
            flatten_yaml(node[i], prefix + "." + std::to_string(i), path, out, nodes);
    } else if (node.IsScalar()) {
        out.emplace_back(prefix, node.as<std::string>());
    } else {
        throw argument_error("config '" + path + "': key '" + prefix + "' has no value");
    }
}
#endif

/// One layer as key/value pairs: {preset: name} for a preset, the flattened file otherwise.
inline key_values config_layer(const std::string& name_or_path)
{
    if (nn::vita_model::find_preset(name_or_path))
        return {{"preset", name_or_path}};
    if (!std::filesystem::exists(name_or_path))
        (void)nn::vita_model::preset(name_or_path);  // throws, listing the presets
#ifdef VITA_APP_WITH_YAML
    YAML::Node root;
    try {
        root = YAML::LoadFile(name_or_path);
    } catch (const YAML::Exception& e) {
        throw io_error("config '" + name_or_path + "' is not valid YAML: " + e.what());
    }
    if (!root.IsMap())
        throw argument_error("config '" + name_or_path + "' must be a YAML map of configuration keys");
    key_values kv;
    std::size_t nodes = 0;
    flatten_yaml(root, "", name_or_path, kv, nodes);
    return kv;
#else
    throw argument_error("config '" + name_or_path + "' is a file, but this vita was built without yaml-cpp; "
                         "name a preset instead");
#endif
}

/// Every layer's keys merged: a later layer's key replaces the earlier value in place. A key
/// repeated within one layer is left repeated, so that the readers report it.
inline key_values merge_layers(const std::vector<std::string>& layers)
{
    key_values merged;
    for (const auto& layer : layers) {
        const auto kv = config_layer(layer);
        std::vector<bool> replaced(merged.size(), false);
        for (const auto& [k, v] : kv) {
            bool done = false;
            for (std::size_t i = 0; i < replaced.size() && !done; ++i)
                if (!replaced[i] && merged[i].first == k) {
                    merged[i].second = v;
                    replaced[i] = done = true;
                }
            if (!done)
                merged.emplace_back(k, v);
        }
    }
    return merged;
}

/// The keys of `kv` that start with `prefix` (e.g. "train.") or, with `keep` false, all others.
inline key_values with_prefix(const key_values& kv, const std::string& prefix, bool keep = true)
{
    key_values out;
    for (const auto& item : kv)
        if ((item.first.rfind(prefix, 0) == 0) == keep)
            out.push_back(item);
    return out;
}

/// A description of the layers for messages: "config 'a5-vita-cpu' + 'micro.yaml'".
inline std::string describe_layers(const std::vector<std::string>& layers)
{
    std::string s = "config";
    for (std::size_t i = 0; i < layers.size(); ++i)
        s += (i ? " + '" : " '") + layers[i] + "'";
    return s;
}

/// The model configuration of the layers (the keys other than `train.*` and `augment.*`).
inline nn::vita_model::VitaConfig read_vita_config(const std::vector<std::string>& layers)
{
    check_arg(!layers.empty(), "--config", "is required (a preset or a YAML file)");
    const auto kv = merge_layers(layers);
    auto model_keys = with_prefix(with_prefix(kv, "train.", false), "augment.", false);
    auto c = nn::vita_model::config_from_key_values(model_keys, describe_layers(layers));
    bool named = false;
    for (const auto& [k, v] : model_keys)
        named = named || k == "name";
    if (!named)
        c.name = nn::vita_model::find_preset(layers.front()) ? layers.front()
                                                            : std::filesystem::path(layers.front()).stem().string();
    return c;
}

}  // namespace vita::app
