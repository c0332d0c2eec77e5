#pragma once
/// @file
/// The name of an OpenCV element depth in messages ("32-bit float" for `CV_32F`), worded once for
/// every module that checks the depth of a `cv::Mat`: the image reader and writer
/// (`<vita/cv/image_io.hpp>`) and the corruptions' image contract (`vita/corrupt/`), which needs
/// it without the image I/O.
///
/// @code
/// throw vita::argument_error("argument 'image' holds " + std::string(vita::cv::depth_name(m.depth())) +
///                            " values; expected 8-bit unsigned (CV_8U)");
/// @endcode

#include <opencv2/core.hpp>

namespace vita::cv {

/// "8-bit unsigned", "16-bit unsigned", ... "64-bit float" for the depth of a `cv::Mat`
/// (`CV_8U` ... `CV_64F`); "unknown" for any other value.
inline const char* depth_name(int depth)
{
    switch (depth) {
    case CV_8U: return "8-bit unsigned";
    case CV_8S: return "8-bit signed";
    case CV_16U: return "16-bit unsigned";
    case CV_16S: return "16-bit signed";
    case CV_32S: return "32-bit integer";
    case CV_32F: return "32-bit float";
    case CV_64F: return "64-bit float";
    default: return "unknown";
    }
}

}  // namespace vita::cv
