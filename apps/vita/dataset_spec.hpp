#pragma once
// The `--dataset KIND:ROOT[,key=value…]` argument of `vita eval`: which reader of vita/data opens
// which folder, with which options, as evaluation domains. Each domain also knows the folder its
// images are listed under (`image_root`): the corruptions of a domain are seeded by the image's
// path relative to it, which is the relative path `vita corrupt --in <image_root>` seeds and
// writes by, so an on-disk corrupted copy and the on-the-fly corruptions are the same images.
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <vita/core/error.hpp>
#include <vita/data/acdc.hpp>
#include <vita/data/cityscapes.hpp>
#include <vita/data/folder.hpp>
#include <vita/data/goose.hpp>
#include <vita/data/orfd.hpp>
#include <vita/data/synth_split.hpp>

namespace vita::app {

/// The remap shipped with vita: next to an installed program (share/vita/remaps), else in the
/// source tree it was built from.
inline std::filesystem::path default_goose_remap()
{
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        const fs::path installed = exe.parent_path().parent_path() / "share" / "vita" / "remaps" / "goose_traversable.json";
        if (fs::is_regular_file(installed))
            return installed;
    }
    return fs::path(VITA_APP_SOURCE_DIR) / "data" / "remaps" / "goose_traversable.json";
}

/// A label encoding by name: binary_0_1, binary_0_255 or a class-map JSON file.
inline data::label_encoding encoding_by_name(const std::string& spec)
{
    if (spec == "binary_0_1")
        return data::label_encoding::binary_0_1();
    if (spec == "binary_0_255")
        return data::label_encoding::binary_0_255();
    return data::label_encoding::class_map_file(spec);
}

/// One `--dataset` argument.
struct dataset_spec
{
    std::string text;                 ///< as given
    std::string kind;                 ///< goose, orfd, cityscapes, acdc, folder or synth
    std::filesystem::path root;
    std::vector<std::string> splits;  ///< split=…; empty: the kind's evaluation split
    std::string name;                 ///< name=…: the domain name (one split only)
    std::string remap;                ///< goose: remap=FILE (default: the shipped goose_traversable.json)
    std::string condition;            ///< acdc: condition=C (default: the four pooled into one domain)
    std::string labels = "binary_0_255";  ///< folder: labels=binary_0_1|binary_0_255|CLASS_MAP.json
    std::string corrupt;              ///< corrupt=yes (on the fly) or corrupt=DIR (a `vita corrupt` output)

    nlohmann::json to_json() const
    {
        nlohmann::json j{{"kind", kind}, {"root", std::filesystem::absolute(root).lexically_normal().string()}};
        if (!splits.empty()) j["splits"] = splits;
        if (!name.empty()) j["name"] = name;
        if (kind == "goose") j["remap"] = remap.empty() ? default_goose_remap().string() : remap;
        if (!condition.empty()) j["condition"] = condition;
        if (kind == "folder") j["labels"] = labels;
        if (!corrupt.empty()) j["corrupt"] = corrupt;
        return j;
    }
};

/// Parses `KIND:ROOT[,key=value…]` (keys: split, name, remap, condition, labels, corrupt; split
/// may repeat). Throws `CLI::ValidationError` naming `--dataset` and what was expected.
inline dataset_spec parse_dataset_spec(const std::string& text)
{
    const auto fail = [&](const std::string& why) {
        return CLI::ValidationError("--dataset", "'" + text + "': " + why);
    };
    dataset_spec s;
    s.text = text;
    const auto colon = text.find(':');
    if (colon == std::string::npos)
        throw fail("expected KIND:ROOT[,key=value…] with KIND one of goose, orfd, cityscapes, acdc, folder, synth");
    s.kind = text.substr(0, colon);
    if (s.kind != "goose" && s.kind != "orfd" && s.kind != "cityscapes" && s.kind != "acdc" && s.kind != "folder" &&
        s.kind != "synth")
        throw fail("the kind '" + s.kind + "' is not one of goose, orfd, cityscapes, acdc, folder, synth");
    std::istringstream rest(text.substr(colon + 1));
    std::string item;
    std::getline(rest, item, ',');
    s.root = item;
    if (s.root.empty())
        throw fail("the root folder is missing");
    while (std::getline(rest, item, ',')) {
        const auto eq = item.find('=');
        const auto key = item.substr(0, eq), value = eq == std::string::npos ? std::string() : item.substr(eq + 1);
        if (eq == std::string::npos || value.empty())
            throw fail("'" + item + "' is not key=value");
        if (key == "split") s.splits.push_back(value);
        else if (key == "name") s.name = value;
        else if (key == "remap" && s.kind == "goose") s.remap = value;
        else if (key == "condition" && s.kind == "acdc") s.condition = value;
        else if (key == "labels" && s.kind == "folder") s.labels = value;
        else if (key == "corrupt") s.corrupt = value;
        else
            throw fail("the key '" + key + "' is not one of split, name, corrupt" +
                       (s.kind == "goose" ? ", remap" : s.kind == "acdc" ? ", condition" : s.kind == "folder" ? ", labels" : ""));
    }
    if (!s.name.empty() && s.splits.size() > 1)
        throw fail("name= names one domain but " + std::to_string(s.splits.size()) + " splits are given");
    if (!std::filesystem::is_directory(s.root))
        throw argument_error("argument '--dataset' '" + text + "': '" + s.root.string() + "' is not a folder");
    return s;
}

/// An evaluation domain: a dataset, its name in the report, and the folder its images lie under.
struct eval_domain
{
    std::string name;
    std::unique_ptr<data::dataset> dataset;
    std::filesystem::path image_root;  ///< corruption seed keys: image paths relative to it
    std::string split;
};

/// The domains of `s`: one per split (default: GOOSE, Cityscapes, ACDC "val"; ORFD "testing";
/// synth every split but train and val; a folder the folder itself, or ROOT/<split>). ACDC
/// without condition= pools its four conditions into one domain "acdc-<split>", whose images
/// lie under ROOT/rgb_anon.
inline std::vector<eval_domain> open_domains(const dataset_spec& s)
{
    namespace fs = std::filesystem;
    std::vector<std::string> splits = s.splits;
    if (splits.empty()) {
        if (s.kind == "goose" || s.kind == "cityscapes" || s.kind == "acdc")
            splits = {"val"};
        else if (s.kind == "orfd")
            splits = {"testing"};
        else if (s.kind == "folder")
            splits = {""};
        else
            for (const auto& x : data::synth_splits(s.root))
                if (x != "train" && x != "val")
                    splits.push_back(x);
    }
    std::vector<eval_domain> out;
    for (const auto& split : splits) {
        eval_domain d;
        d.split = split;
        if (s.kind == "goose") {
            d.dataset = data::open_goose(s.root, split, s.remap.empty() ? default_goose_remap() : fs::path(s.remap));
            d.image_root = s.root / "images" / split;
        } else if (s.kind == "cityscapes") {
            d.dataset = data::open_cityscapes(s.root, split);
            d.image_root = s.root / "leftImg8bit" / split;
        } else if (s.kind == "acdc") {
            if (!s.condition.empty()) {
                d.dataset = data::open_acdc(s.root, s.condition, split);
                d.image_root = s.root / "rgb_anon" / s.condition / split;
            } else {
                std::vector<data::sample_files> files;
                for (const auto& c : data::acdc_conditions()) {
                    const auto one = data::open_acdc(s.root, c, split);
                    for (std::size_t i = 0; i < one->size(); ++i)
                        files.push_back(one->files(i));
                }
                d.dataset = std::make_unique<data::file_dataset>("acdc-" + split, std::move(files),
                                                                 data::cityscapes_road_encoding(), std::nullopt);
                d.image_root = s.root / "rgb_anon";
            }
        } else if (s.kind == "orfd") {
            d.dataset = data::open_orfd(s.root, split);
            d.image_root = s.root / split;
        } else if (s.kind == "folder") {
            const fs::path dir = split.empty() ? s.root : s.root / split;
            data::folder_options o{encoding_by_name(s.labels)};
            o.depth_kind = geometry::depth_kind::inverse_depth;  // unused by the evaluation
            o.name = split.empty() ? "" : split;
            d.dataset = data::open_folder(dir, o);
            d.image_root = dir / "images";
        } else {
            d.dataset = data::open_synth_split(s.root, split, data::synth_label::eval);
            d.image_root = s.root / split / "images";
        }
        d.name = s.name.empty() ? d.dataset->name() : s.name;
        out.push_back(std::move(d));
    }
    return out;
}

}  // namespace vita::app
