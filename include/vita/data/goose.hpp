#pragma once
/// @file
/// The reader of GOOSE 2D (Mortimer et al., "The GOOSE Dataset for Perception in Unstructured
/// Environments", ICRA 2024; layout of the official release and of FraunhoferIOSB/goose_dataset's
/// loader):
/// ```
/// <root>/goose_label_mapping.csv                              class_name,label_key,has_instance,hex
/// <root>/images/<split>/<scenario>/<prefix>_<camera>_<kind>.png    e.g. ..._windshield_vis.png
/// <root>/labels/<split>/<scenario>/<prefix>_labelids.png          class ids (label_key)
/// ```
/// The label of an image drops the image name's last two `_` fields and appends `_labelids`
/// (the official loader's rule; `_color` and `_instanceids` files are not read). The class ids
/// are taken from the dataset's own CSV and decided by a remap file by class name; the paper's
/// binary remap (Sec. IV-A: road, drivable vegetation and terrain positive, everything else
/// negative, undefined ignored) ships as `data/remaps/goose_traversable.json`.
///
/// @code
/// auto val = vita::data::open_goose("goose", "val", "share/vita/remaps/goose_traversable.json");
/// @endcode

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <vita/data/class_remap.hpp>
#include <vita/data/file_dataset.hpp>
#include <vita/data/listing.hpp>

namespace vita::data {

/// `<prefix>_labelids.png` for a GOOSE image name `<prefix>_<a>_<b>.png`, or empty.
inline std::string goose_label_name(const std::string& image_name)
{
    const auto dot = image_name.rfind('.');
    const std::string stem = image_name.substr(0, dot);
    const auto last = stem.rfind('_');
    if (last == std::string::npos || last == 0)
        return {};
    const auto second = stem.rfind('_', last - 1);
    if (second == std::string::npos || second == 0)
        return {};
    return stem.substr(0, second) + "_labelids.png";
}

/// The GOOSE class table of `root/goose_label_mapping.csv` (columns `label_key`, `class_name`).
inline std::vector<class_name_entry> goose_classes(const std::filesystem::path& root)
{
    return read_class_table_csv(root / "goose_label_mapping.csv", "label_key", "class_name");
}

/// The split `split` ("train", "val") of the GOOSE 2D dataset at `root`, labels encoded by the
/// remap file `remap`. name() is "goose-<split>", ids "<split>/<scenario>/<image stem>". No
/// teacher depth. Throws `argument_error` naming the file for a missing CSV or folder, a class the
/// remap does not decide, or an image without its label.
inline std::unique_ptr<file_dataset> open_goose(const std::filesystem::path& root, const std::string& split,
                                                const std::filesystem::path& remap,
                                                std::optional<std::uint8_t> unmapped = std::nullopt)
{
    auto encoding = remap_classes(goose_classes(root), remap, unmapped);
    auto files = pair_tree(root / "images" / split, root / "labels" / split, split + "/", goose_label_name);
    return std::make_unique<file_dataset>("goose-" + split, std::move(files), std::move(encoding), std::nullopt);
}

}  // namespace vita::data
