#pragma once
/// @file
/// The reader of `vita synth` datasets (docs/synth.md): one split folder per domain, with
/// `images/<id>.png`, the teacher's relative inverse depth `depth/<id>.npy` (NaN = missing), and
/// two 0/255 labels: `traversable/<id>.png`, the annotator picked for the image (the training
/// label), and `eval/<id>.png`, the geometry-aware evaluation label. The split order comes from
/// `manifest.json`.
///
/// @code
/// for (const auto& split : vita::data::synth_splits("synth"))
///     auto d = vita::data::open_synth_split("synth", split, vita::data::synth_label::eval);
/// @endcode

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <vita/core/error.hpp>
#include <vita/data/file_dataset.hpp>
#include <vita/data/listing.hpp>

namespace vita::data {

/// Which label of a synth split a dataset reads.
enum class synth_label
{
    train,  ///< `traversable/`: the picked annotator's label (the training label)
    eval,   ///< `eval/`: traversable, gentle and not elevated (the evaluation label)
};

/// The split names of the `vita synth` dataset at `root`, in the order of its scenes
/// (train, val, test, test-<biome>…). Throws `argument_error` naming the manifest when it is
/// missing or not a synth manifest.
inline std::vector<std::string> synth_splits(const std::filesystem::path& root)
{
    const auto file = root / "manifest.json";
    std::ifstream in(file);
    if (!in)
        throw argument_error("cannot open the synth manifest '" + file.string() + "'");
    std::vector<std::string> out;
    try {
        nlohmann::json j;
        in >> j;
        for (const auto& scene : j.at("scenes")) {
            const auto split = scene.at("split").get<std::string>();
            if (std::find(out.begin(), out.end(), split) == out.end())
                out.push_back(split);
        }
    } catch (const nlohmann::json::exception& e) {
        throw argument_error("'" + file.string() + "' is not a vita synth manifest (needs \"scenes\" with \"split\"): " +
                             e.what());
    }
    return out;
}

/// The split `split` of the synth dataset at `root`, labels from `which`. name() is the split
/// name; ids are "<split>/<id>". Throws `argument_error` for a split the manifest does not list,
/// a missing folder, or an image without its label (naming the file).
inline std::unique_ptr<dataset> open_synth_split(const std::filesystem::path& root, const std::string& split,
                                                 synth_label which = synth_label::train)
{
    const auto splits = synth_splits(root);
    if (std::find(splits.begin(), splits.end(), split) == splits.end()) {
        std::string known;
        for (const auto& s : splits)
            known += (known.empty() ? "" : ", ") + s;
        throw argument_error("the synth dataset '" + root.string() + "' has no split '" + split + "' (it has " + known + ")");
    }
    const auto dir = root / split;
    const auto labels = dir / (which == synth_label::train ? "traversable" : "eval");
    const auto depth = dir / "depth";
    std::vector<sample_files> files;
    for (const auto& image : list_images(dir / "images")) {
        const std::string stem = image.stem().string();
        sample_files f{split + "/" + stem, image, partner(labels, stem, {".png"}, image), {}};
        if (const auto d = find_partner(depth, stem, {".npy"}))
            f.depth = *d;
        files.push_back(std::move(f));
    }
    return std::make_unique<file_dataset>(split, std::move(files), label_encoding::binary_0_255(),
                                          geometry::depth_kind::inverse_depth);
}

}  // namespace vita::data
