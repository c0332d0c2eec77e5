// libFuzzer target: the image and label readers' wrappers around OpenCV — vita::cv::read_image
// (include/vita/cv/image_io.hpp), vita::data::read_rgb/read_raw_label/read_depth
// (include/vita/data/read.hpp) and vita::cv::read_depth/read_traversable
// (include/vita/cv/pseudo_label_files.hpp). The input is written both as a .png (OpenCV picks the
// decoder from the bytes, so JPEG, BMP, TIFF... seeds reach their decoders too) and as a .npy,
// the other format the depth and label wrappers take.
#include "fuzz_support.hpp"

#include <vita/cv/image_io.hpp>
#include <vita/cv/pseudo_label_files.hpp>
#include <vita/data/read.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    using vita::fuzz::expect_vita_errors_only;
    const auto png = vita::fuzz::write_input(data, size, "input.png");
    expect_vita_errors_only([&] { (void)vita::cv::read_image<std::uint8_t>(png); });
    expect_vita_errors_only([&] { (void)vita::cv::read_image<std::uint16_t>(png); });
    expect_vita_errors_only([&] { (void)vita::data::read_rgb(png); });
    expect_vita_errors_only([&] { (void)vita::data::read_raw_label(png); });
    expect_vita_errors_only([&] { (void)vita::data::read_depth(png, 0.001); });
    expect_vita_errors_only([&] { (void)vita::cv::read_depth(png, 0.001); });
    expect_vita_errors_only([&] { (void)vita::cv::read_traversable(png, std::vector<std::int64_t>{1, 3}); });
    const auto npy = vita::fuzz::write_input(data, size, "input.npy");
    expect_vita_errors_only([&] { (void)vita::data::read_depth(npy, 0.001); });
    expect_vita_errors_only([&] { (void)vita::cv::read_depth(npy, 0.001); });
    expect_vita_errors_only([&] { (void)vita::cv::read_traversable(npy, std::nullopt); });
    return 0;
}
