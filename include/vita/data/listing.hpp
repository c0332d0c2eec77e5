#pragma once
/// @file
/// Listing the files of a dataset tree: the images of a folder in name order and their partner
/// files by stem, with errors that name the file whose partner is missing.
///
/// @code
/// auto images = vita::data::list_images(root / "images");
/// auto label = vita::data::partner(root / "labels", "000001", {".png"}, images[0]);   // throws if absent
/// @endcode

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include <vita/core/error.hpp>
#include <vita/data/dataset.hpp>

namespace vita::data {

/// The image extensions the readers list.
inline bool is_image_file(const std::filesystem::path& p)
{
    std::string ext = p.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" || ext == ".tiff";
}

/// The regular files of `dir` for which `keep` holds, sorted by name. Throws `argument_error`
/// when `dir` is not a folder (naming `what`).
template <class Keep>
std::vector<std::filesystem::path> list_files(const std::filesystem::path& dir, const char* what, Keep keep)
{
    if (!std::filesystem::is_directory(dir))
        throw argument_error(std::string("the ") + what + " folder '" + dir.string() + "' does not exist");
    std::vector<std::filesystem::path> out;
    for (const auto& e : std::filesystem::directory_iterator(dir))
        if (e.is_regular_file() && keep(e.path()))
            out.push_back(e.path());
    std::sort(out.begin(), out.end());
    return out;
}

/// The image files of `dir` (`is_image_file`), sorted by name.
inline std::vector<std::filesystem::path> list_images(const std::filesystem::path& dir)
{
    return list_files(dir, "images", is_image_file);
}

/// `dir/<stem><ext>` for the first extension that exists, or none.
inline std::optional<std::filesystem::path> find_partner(const std::filesystem::path& dir, const std::string& stem,
                                                         std::initializer_list<const char*> extensions)
{
    for (const char* ext : extensions) {
        const auto p = dir / (stem + ext);
        if (std::filesystem::is_regular_file(p))
            return p;
    }
    return std::nullopt;
}

/// `find_partner`, or an `argument_error` saying that `of` has no `what` partner in `dir`.
inline std::filesystem::path partner(const std::filesystem::path& dir, const std::string& stem,
                                     std::initializer_list<const char*> extensions, const std::filesystem::path& of,
                                     const char* what = "label")
{
    if (auto p = find_partner(dir, stem, extensions))
        return *p;
    std::string tried;
    for (const char* ext : extensions)
        tried += (tried.empty() ? "" : " or ") + (dir / (stem + ext)).string();
    throw argument_error("'" + of.string() + "' has no " + what + " partner: expected " + tried);
}

/// Throws `argument_error` naming the first file of `partners` (label or depth files) whose stem
/// is not among `stems` (an orphan: a label without its image usually means a broken copy).
inline void check_no_orphans(const std::vector<std::filesystem::path>& partners, const std::vector<std::string>& stems,
                             const char* what)
{
    for (const auto& p : partners)
        if (std::find(stems.begin(), stems.end(), p.stem().string()) == stems.end())
            throw argument_error(std::string("the ") + what + " '" + p.string() + "' has no image of the same name");
}

/// The samples of a nested tree: every image under `images` (recursively, in path order) for
/// which `label_name(image file name)` gives a label file name (empty: not a sample image) is
/// paired with `labels / <the image's sub-folder> / <label name>`. Ids are `id_prefix` + the
/// image's path below `images` without extension. Throws `argument_error` when `images` is not a
/// folder or a label is missing (naming the image and the expected label).
template <class LabelName>
std::vector<sample_files> pair_tree(const std::filesystem::path& images, const std::filesystem::path& labels,
                                    const std::string& id_prefix, LabelName label_name)
{
    if (!std::filesystem::is_directory(images))
        throw argument_error("the images folder '" + images.string() + "' does not exist");
    std::vector<std::filesystem::path> found;
    for (const auto& e : std::filesystem::recursive_directory_iterator(images))
        if (e.is_regular_file() && is_image_file(e.path()))
            found.push_back(e.path());
    std::sort(found.begin(), found.end());
    std::vector<sample_files> out;
    for (const auto& image : found) {
        const std::string name = label_name(image.filename().string());
        if (name.empty())
            continue;
        const auto rel = std::filesystem::relative(image, images);
        const auto label = labels / rel.parent_path() / name;
        if (!std::filesystem::is_regular_file(label))
            throw argument_error("'" + image.string() + "' has no label partner: expected " + label.string());
        out.push_back({id_prefix + (rel.parent_path() / image.stem()).generic_string(), image, label, {}});
    }
    return out;
}

/// `name` without `suffix` when it ends with it, else empty.
inline std::string strip_suffix(const std::string& name, const std::string& suffix)
{
    if (name.size() <= suffix.size() || name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
        return {};
    return name.substr(0, name.size() - suffix.size());
}

}  // namespace vita::data
