#pragma once
/// @file
/// The reader of Cityscapes (Cordts et al., CVPR 2016) for road segmentation, as the paper
/// evaluates it (Sec. IV-A: "official road segmentation masks"):
/// ```
/// <root>/leftImg8bit/<split>/<city>/<city>_<seq>_<frame>_leftImg8bit.png
/// <root>/gtFine/<split>/<city>/<city>_<seq>_<frame>_gtFine_labelIds.png
/// ```
/// `cityscapes_road_encoding` maps the labelIds of cityscapesScripts' `labels.py`: road (7) → 1,
/// the void category (ids 0–6: unlabeled, ego vehicle, rectification border, out of roi, static,
/// dynamic, ground) → 255 (ignore), every other id (8–33) → 0. ACDC (acdc.hpp) uses the same ids.
///
/// @code
/// auto val = vita::data::open_cityscapes("cityscapes", "val");   // 500 images
/// @endcode

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <vita/data/file_dataset.hpp>
#include <vita/data/listing.hpp>

namespace vita::data {

/// Cityscapes labelIds → road 1, void 255, other classes 0 (see the file comment).
inline label_encoding cityscapes_road_encoding()
{
    static const char* const names[34] = {"unlabeled", "ego vehicle", "rectification border", "out of roi", "static",
                                          "dynamic", "ground", "road", "sidewalk", "parking", "rail track", "building",
                                          "wall", "fence", "guard rail", "bridge", "tunnel", "pole", "polegroup",
                                          "traffic light", "traffic sign", "vegetation", "terrain", "sky", "person",
                                          "rider", "car", "truck", "bus", "caravan", "trailer", "train", "motorcycle",
                                          "bicycle"};
    std::vector<label_encoding::entry> entries;
    for (std::int64_t id = 0; id < 34; ++id)
        entries.push_back({id, names[id], id == 7 ? label_value::traversable : id < 7 ? label_value::ignore : label_value::not_traversable});
    return label_encoding::class_map(std::move(entries), std::nullopt, "the Cityscapes road encoding");
}

/// The split `split` ("train", "val", "test") of Cityscapes at `root`. name() is
/// "cityscapes-<split>", ids "<split>/<city>/<city>_<seq>_<frame>". No teacher depth.
inline std::unique_ptr<file_dataset> open_cityscapes(const std::filesystem::path& root, const std::string& split)
{
    auto files = pair_tree(root / "leftImg8bit" / split, root / "gtFine" / split, split + "/", [](const std::string& name) {
        const std::string base = strip_suffix(name, "_leftImg8bit.png");
        return base.empty() ? std::string() : base + "_gtFine_labelIds.png";
    });
    for (auto& f : files)  // ids without the "_leftImg8bit" tail
        f.id = f.id.substr(0, f.id.size() - std::string("_leftImg8bit").size());
    return std::make_unique<file_dataset>("cityscapes-" + split, std::move(files), cityscapes_road_encoding(), std::nullopt);
}

}  // namespace vita::data
