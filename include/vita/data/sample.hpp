#pragma once
/// @file
/// One training or evaluation sample as the data layer delivers it: the image, its binary
/// traversability label with an ignore value, and the optional teacher depth and geometric
/// pseudo-labels. Needs OpenCV (`vita::opencv`).
///
/// @code
/// vita::data::sample s = dataset->load(0);
/// const bool traversable = s.label.at<std::uint8_t>(r, c) == vita::data::label_value::traversable;
/// @endcode

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

namespace vita::data {

/// The three values of `sample::label`.
namespace label_value {
inline constexpr std::uint8_t not_traversable = 0;
inline constexpr std::uint8_t traversable = 1;
inline constexpr std::uint8_t ignore = 255;  ///< excluded from losses and metrics
}  // namespace label_value

/// One sample. All maps have the image's rows and columns.
struct sample
{
    std::string id;        ///< unique in the dataset, e.g. "train/000012"
    ::cv::Mat image;       ///< CV_8UC3, RGB channel order
    ::cv::Mat label;       ///< CV_8UC1, values exactly {0 = not traversable, 1 = traversable, 255 = ignore}
    ::cv::Mat depth;       ///< CV_32FC1 teacher depth (the dataset's `depth_kind`), NaN = missing; empty when the dataset has none
    ::cv::Mat slope;       ///< CV_32FC1 slope risk in [0, 1], NaN = invalid; empty when no pseudo-labels are attached
    ::cv::Mat elevation;   ///< CV_32FC1 elevation risk in [0, 1], NaN = invalid; empty when no pseudo-labels are attached
};

}  // namespace vita::data
