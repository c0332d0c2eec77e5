// SAM2 pre- and post-processing against the official transforms (golden tensors).
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <vector>

#include <torch/torch.h>

#include <vita/core/error.hpp>
#include <vita/nn/sam2/transforms.hpp>
#ifdef VITA_WITH_OPENCV
#include <vita/nn/sam2/transforms_opencv.hpp>
#endif

#include "sam2_golden.hpp"

using vita::test::golden;
using vita::test::max_abs_diff;
using vita::test::sam2_tolerance;

TEST_CASE("SAM2 preprocessing matches the official antialiased square resize and normalisation", "[nn][sam2]")
{
    const auto image = golden()["transform.image_u8"].to(torch::kUInt8);  // (45, 70, 3) RGB
    const auto x = vita::nn::sam2::preprocess_image(image, 64);
    CHECK(x.sizes() == torch::IntArrayRef({1, 3, 64, 64}));
    CHECK(max_abs_diff(x[0], golden()["transform.preprocessed"]) <= sam2_tolerance);
    // A resize without antialias (70 → 64 is a downscale) would not pass: the option matters.
    namespace F = torch::nn::functional;
    const auto plain = F::interpolate(image.permute({2, 0, 1}).to(torch::kFloat32).div(255).unsqueeze(0),
                                      F::InterpolateFuncOptions()
                                          .size(std::vector<std::int64_t>{64, 64})
                                          .mode(torch::kBilinear)
                                          .align_corners(false));
    const auto std_r = 0.229;
    CHECK(max_abs_diff((plain[0][0] - 0.485) / std_r, golden()["transform.preprocessed"][0]) > 1e-2);
    CHECK_THROWS_AS(vita::nn::sam2::preprocess_image(image.to(torch::kFloat32), 64), vita::shape_error);
    CHECK_THROWS_AS(vita::nn::sam2::preprocess_image(image.slice(2, 0, 2), 64), vita::shape_error);
}

TEST_CASE("SAM2 postprocessing resizes mask logits bilinearly to the original size", "[nn][sam2]")
{
    const auto up = vita::nn::sam2::postprocess_masks(golden()["transform.low_res"], {45, 70});
    CHECK(max_abs_diff(up, golden()["transform.postprocessed"]) <= sam2_tolerance);
}

TEST_CASE("SAM2 prompt coordinates are scaled from the original image to the network input", "[nn][sam2]")
{
    const auto c = vita::nn::sam2::transform_coords(torch::tensor({{{35.f, 45.f}}}), {90, 70}, 512);
    CHECK(c[0][0][0].item<float>() == Approx(256.f));
    CHECK(c[0][0][1].item<float>() == Approx(256.f));
    const auto b = vita::nn::sam2::transform_boxes(torch::tensor({{0.f, 0.f, 70.f, 90.f}}), {90, 70}, 512);
    CHECK(torch::allclose(b, torch::tensor({{0.f, 0.f, 512.f, 512.f}})));
}

#ifdef VITA_WITH_OPENCV
TEST_CASE("SAM2 preprocessing of a BGR cv::Mat equals that of the RGB tensor", "[nn][sam2]")
{
    const auto rgb = golden()["transform.image_u8"].to(torch::kUInt8).contiguous();
    cv::Mat bgr(45, 70, CV_8UC3);
    std::memcpy(bgr.data, rgb.data_ptr<std::uint8_t>(), static_cast<std::size_t>(rgb.numel()));
    cv::cvtColor(bgr, bgr, cv::COLOR_RGB2BGR);
    const auto x = vita::nn::sam2::preprocess_image(bgr, 64);
    CHECK(max_abs_diff(x[0], golden()["transform.preprocessed"]) <= sam2_tolerance);
    CHECK_THROWS_AS(vita::nn::sam2::preprocess_image(cv::Mat(4, 4, CV_8UC1), 64), vita::shape_error);
}
#endif
