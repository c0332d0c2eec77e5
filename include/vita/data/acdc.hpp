#pragma once
/// @file
/// The reader of ACDC (Sakaridis et al., "ACDC: The Adverse Conditions Dataset with
/// Correspondences", ICCV 2021), one condition at a time, with Cityscapes labelIds read by
/// `cityscapes_road_encoding` (road positive, void ignored):
/// ```
/// <root>/rgb_anon/<condition>/<split>/<sequence>/<name>_rgb_anon.png
/// <root>/gt/<condition>/<split>/<sequence>/<name>_gt_labelIds.png
/// ```
/// Conditions: fog, night, rain, snow; splits: train, val (test has no public labels).
///
/// @code
/// auto night = vita::data::open_acdc("acdc", "night", "val");
/// @endcode

#include <filesystem>
#include <memory>
#include <string>

#include <vita/data/cityscapes.hpp>
#include <vita/data/file_dataset.hpp>
#include <vita/data/listing.hpp>

namespace vita::data {

/// The ACDC conditions.
inline const std::vector<std::string>& acdc_conditions()
{
    static const std::vector<std::string> c{"fog", "night", "rain", "snow"};
    return c;
}

/// Condition `condition`, split `split` of ACDC at `root`. name() is "acdc-<condition>-<split>",
/// ids "<condition>/<split>/<sequence>/<name>". No teacher depth.
inline std::unique_ptr<file_dataset> open_acdc(const std::filesystem::path& root, const std::string& condition,
                                               const std::string& split)
{
    const auto& known = acdc_conditions();
    if (std::find(known.begin(), known.end(), condition) == known.end())
        throw argument_error("ACDC has no condition '" + condition + "' (fog, night, rain, snow)");
    auto files = pair_tree(root / "rgb_anon" / condition / split, root / "gt" / condition / split, condition + "/" + split + "/",
                           [](const std::string& name) {
                               const std::string base = strip_suffix(name, "_rgb_anon.png");
                               return base.empty() ? std::string() : base + "_gt_labelIds.png";
                           });
    for (auto& f : files)
        f.id = f.id.substr(0, f.id.size() - std::string("_rgb_anon").size());
    return std::make_unique<file_dataset>("acdc-" + condition + "-" + split, std::move(files), cityscapes_road_encoding(),
                                          std::nullopt);
}

}  // namespace vita::data
