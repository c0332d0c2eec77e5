#pragma once
/// @file
/// The reader of ORFD (Min et al., "ORFD: A Dataset and Benchmark for Off-Road Freespace
/// Detection", ICRA 2022), in the layout its OFF-Net loader reads:
/// ```
/// <root>/<split>/<sequence>/image_data/<name>.png      RGB, 1280 x 720
/// <root>/<split>/<sequence>/gt_image/<name>_fillcolor.png
/// <root>/<split>/<sequence>/dense_depth/<name>.png     16-bit depth (optional)
/// ```
/// with split one of training, validation, testing (a split folder holding `image_data`
/// directly is read as one sequence). The ground truth is a colour mask: OFF-Net marks a pixel
/// traversable when its blue channel (OpenCV's first) exceeds 200, and so does `read_orfd_label`,
/// which turns it into 0/255 for `label_encoding::binary_0_255`. ORFD has no ignore value. Dense
/// depth is read as depth (z) × `depth_scale` (default 1/256, the factor OFF-Net's surface-normal
/// step divides by; the pseudo-labels normalise the scale away); 0 is missing.
///
/// @code
/// auto test = vita::data::open_orfd("ORFD", "testing");
/// @endcode

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include <vita/cv/image_io.hpp>
#include <vita/data/file_dataset.hpp>
#include <vita/data/listing.hpp>

namespace vita::data {

/// The blue-channel threshold of ORFD's colour masks: traversable where B > 200 (OFF-Net).
inline constexpr int orfd_traversable_blue = 200;

/// ORFD's colour mask in `file` as 0/255 (255 where blue > 200).
inline ::cv::Mat read_orfd_label(const std::filesystem::path& file)
{
    const ::cv::Mat bgr = cv::detail::imread_bounded(file.string(), ::cv::IMREAD_COLOR, "label");
    ::cv::Mat out(bgr.rows, bgr.cols, CV_8UC1);
    for (int r = 0; r < bgr.rows; ++r)
        for (int c = 0; c < bgr.cols; ++c)
            out.at<std::uint8_t>(r, c) = bgr.at<::cv::Vec3b>(r, c)[0] > orfd_traversable_blue ? 255 : 0;
    return out;
}

/// The split `split` of ORFD at `root`. name() is "orfd-<split>", ids "<split>/<sequence>/<name>".
/// Depth kind `depth` when any image has a dense depth map (`validate(d, true)` then names the
/// images without one), else no teacher depth.
inline std::unique_ptr<file_dataset> open_orfd(const std::filesystem::path& root, const std::string& split,
                                               double depth_scale = 1.0 / 256.0)
{
    const auto dir = root / split;
    if (!std::filesystem::is_directory(dir))
        throw argument_error("the ORFD split folder '" + dir.string() + "' does not exist");
    std::vector<std::filesystem::path> sequences;
    if (std::filesystem::is_directory(dir / "image_data"))
        sequences.push_back(dir);
    else
        for (const auto& e : std::filesystem::directory_iterator(dir))
            if (e.is_directory() && std::filesystem::is_directory(e.path() / "image_data"))
                sequences.push_back(e.path());
    std::sort(sequences.begin(), sequences.end());
    if (sequences.empty())
        throw argument_error("the ORFD split '" + dir.string() + "' has no <sequence>/image_data folder");
    std::vector<sample_files> files;
    bool any_depth = false;
    for (const auto& seq : sequences) {
        const std::string prefix = split + "/" + (seq == dir ? std::string() : seq.filename().string() + "/");
        for (const auto& image : list_images(seq / "image_data")) {
            const std::string stem = image.stem().string();
            sample_files f{prefix + stem, image, partner(seq / "gt_image", stem + "_fillcolor", {".png"}, image), {}};
            if (const auto d = find_partner(seq / "dense_depth", stem, {".png"}))
                f.depth = *d;
            any_depth |= !f.depth.empty();
            files.push_back(std::move(f));
        }
    }
    return std::make_unique<file_dataset>("orfd-" + split, std::move(files), label_encoding::binary_0_255(),
                                          any_depth ? std::optional<geometry::depth_kind>(geometry::depth_kind::depth) : std::nullopt,
                                          depth_scale, read_orfd_label);
}

}  // namespace vita::data
