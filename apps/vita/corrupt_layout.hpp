#pragma once
// The layout `vita corrupt` writes and `vita eval --dataset …,corrupt=DIR` reads back:
// OUT/<corruption>/<severity>/<relative path>, the relative path the input's with a lossy format
// (JPEG, WebP) replaced by PNG so that writing adds no second compression.
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <string>

namespace vita::app {

/// The output's relative path for the input image at `relative` (see the file comment).
inline std::string corrupted_file_name(const std::string& relative)
{
    std::filesystem::path p(relative);
    std::string ext = p.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext == ".jpg" || ext == ".jpeg" || ext == ".webp")
        p.replace_extension(".png");
    return p.generic_string();
}

}  // namespace vita::app
