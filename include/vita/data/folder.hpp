#pragma once
/// @file
/// The reader of a plain folder: `root/images/<stem>.<png|jpg|…>`, `root/labels/<stem>.png`
/// (raw labels, decoded by an explicit `label_encoding`) and optionally `root/depth/<stem>.npy`
/// or `.png` (16-bit, × `depth_scale`).
///
/// @code
/// vita::data::folder_options o{vita::data::label_encoding::binary_0_255()};
/// o.depth_kind = vita::geometry::depth_kind::depth;
/// auto d = vita::data::open_folder("my_data", o);
/// @endcode

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <vita/core/error.hpp>
#include <vita/data/file_dataset.hpp>
#include <vita/data/listing.hpp>

namespace vita::data {

/// How a plain folder is read. `label` has no default: the encoding is always explicit.
struct folder_options
{
    label_encoding label;                               ///< raw label → {0, 1, 255}
    std::optional<geometry::depth_kind> depth_kind{};   ///< required when root/depth exists
    std::string name{};                                 ///< the domain name; empty: the folder's name
    double depth_scale = 1.0;                           ///< 16-bit PNG depth: stored value × depth_scale; > 0
};

/// The dataset in the folder `root` (see the file comment). Every image needs its label; when
/// `root/depth` exists every image needs its depth map. Labels and depth maps without an image
/// are errors. Ids are the stems.
inline std::unique_ptr<dataset> open_folder(const std::filesystem::path& root, folder_options o)
{
    const auto images = list_images(root / "images");
    const auto labels_dir = root / "labels", depth_dir = root / "depth";
    const bool has_depth = std::filesystem::is_directory(depth_dir);
    if (has_depth && !o.depth_kind)
        throw argument_error("'" + depth_dir.string() +
                             "' exists but folder_options::depth_kind is not set (depth or inverse_depth)");
    std::vector<sample_files> files;
    std::vector<std::string> stems;
    for (const auto& image : images) {
        const std::string stem = image.stem().string();
        if (!stems.empty() && stems.back() == stem)
            throw argument_error("two images share the stem '" + stem + "' in '" + (root / "images").string() + "'");
        stems.push_back(stem);
        sample_files f{stem, image, partner(labels_dir, stem, {".png", ".tif", ".tiff", ".bmp"}, image), {}};
        if (has_depth)
            f.depth = partner(depth_dir, stem, {".npy", ".png"}, image, "depth");
        files.push_back(std::move(f));
    }
    check_no_orphans(list_files(labels_dir, "labels", is_image_file), stems, "label");
    if (has_depth)
        check_no_orphans(list_files(depth_dir, "depth", [](const auto& p) { return p.extension() == ".npy" || p.extension() == ".png"; }),
                         stems, "depth map");
    auto folder = std::filesystem::absolute(root).lexically_normal();
    if (folder.filename().empty())  // "data/" → "data"
        folder = folder.parent_path();
    const std::string name = o.name.empty() ? folder.filename().string() : o.name;
    return std::make_unique<file_dataset>(name, std::move(files), std::move(o.label), has_depth ? o.depth_kind : std::nullopt,
                                          o.depth_scale);
}

}  // namespace vita::data
