// SAM2 pre- and post-processing against the official transforms (golden tensors), and the files
// of `vita sam2 encode` / `predict` against the library (run by apps/vita/test/sam2_cli.sh).
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <torch/torch.h>

#include <vita/core/error.hpp>
#include <vita/nn/sam2/transforms.hpp>
#ifdef VITA_WITH_OPENCV
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <vita/io/npy.hpp>
#include <vita/nn/checkpoint/load.hpp>
#include <vita/nn/checkpoint/sam2_video_only.hpp>
#include <vita/nn/checkpoint/state_dict.hpp>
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

#ifdef VITA_WITH_OPENCV
namespace {

/// `name`.npy of folder `dir` as a float32 tensor.
torch::Tensor read_npy_tensor(const std::string& dir, const std::string& name)
{
    auto a = vita::io::read_npy<float>(dir + "/" + name + ".npy");
    return torch::tensor(a.values).view(std::vector<std::int64_t>(a.shape.begin(), a.shape.end()));
}

/// The masks of `pred` as `vita sam2 predict` should write them: logits upsampled to (h, w), > 0.
void check_predict_output(const std::string& dir, const vita::nn::sam2::Sam2Prediction& pred, std::int64_t masks)
{
    INFO("vita sam2 predict output in " << dir);
    const auto logits = read_npy_tensor(dir, "low_res_logits");
    REQUIRE(logits.sizes() == pred.low_res_masks.sizes());
    CHECK(max_abs_diff(logits, pred.low_res_masks) <= sam2_tolerance);
    const auto up = vita::nn::sam2::postprocess_masks(pred.low_res_masks, {128, 128})[0];
    REQUIRE(up.size(0) == masks);
    std::ifstream scores_file(dir + "/scores.json");
    const auto scores = nlohmann::json::parse(scores_file);
    REQUIRE(scores["masks"].size() == static_cast<std::size_t>(masks));
    CHECK(scores["object_score_logit"].get<double>() ==
          Approx(pred.object_score_logits[0][0].item<double>()).margin(sam2_tolerance));
    for (std::int64_t m = 0; m < masks; ++m) {
        INFO("mask " << m);
        CHECK(scores["masks"][m]["iou_prediction"].get<double>() ==
              Approx(pred.iou_predictions[0][m].item<double>()).margin(sam2_tolerance));
        const auto png = cv::imread(dir + "/mask_" + std::to_string(m) + ".png", cv::IMREAD_UNCHANGED);
        REQUIRE(png.type() == CV_8UC1);
        REQUIRE((png.rows == 128 && png.cols == 128));
        const auto written = torch::from_blob(png.data, {128, 128}, torch::kUInt8).to(torch::kInt32);
        const auto object = up[m].gt(0);
        CHECK(written.eq(255).logical_or(written.eq(0)).all().item<bool>());
        // the same pixels, save where the logit is within float noise of the threshold
        const auto differ = written.eq(255).ne(object).logical_and(up[m].abs().gt(1e-4));
        CHECK(differ.sum().item<std::int64_t>() == 0);
    }
}

}  // namespace

// Run by apps/vita/test/sam2_cli.sh after `vita sam2 encode` and `predict` (hidden: that script
// names it, with VITA_SAM2_CLI_DIR). The model is built from options written here, not from the
// YAML the command read; its weights come from the checkpoint sam2_fixture.py saved with torch; the
// image is normalised by hand (RGB, ImageNet mean and std; it is already 128 x 128, so SAM2's resize
// is the identity); the prompts are those the script gave.
TEST_CASE("vita sam2 encode and predict write what the library computes from the same checkpoint",
          "[.][sam2_cli]")
{
    namespace sam2 = vita::nn::sam2;
    namespace ck = vita::nn::checkpoint;
    const char* root = std::getenv("VITA_SAM2_CLI_DIR");
    REQUIRE(root != nullptr);
    const std::string dir = root;

    // sam2_tiny.yaml: the golden model, with SAM2Base's fixed decoder widths (8 heads, MLP 2048, IoU head 256)
    auto options = vita::test::golden_options();
    options.transformer(sam2::TwoWayTransformerOptions().embedding_dim(32).num_heads(8).mlp_dim(2048));
    options.mask_decoder(sam2::MaskDecoderOptions(32).iou_head_hidden_dim(256));
    sam2::Sam2ImageModel model(options);
    ck::load_state_dict(*model, ck::load_checkpoint(dir + "/sam2_tiny.pt"), {/*strict=*/true, ck::sam2_video_only{}},
                        "sam2_tiny.pt");
    model->eval();
    c10::InferenceMode inference;

    const auto bgr = cv::imread(dir + "/image.png", cv::IMREAD_COLOR);
    REQUIRE((bgr.rows == 128 && bgr.cols == 128));
    const auto rgb = torch::from_blob(bgr.data, {128, 128, 3}, torch::kUInt8).permute({2, 0, 1}).flip({0});
    const auto mean = torch::tensor({0.485f, 0.456f, 0.406f}).view({3, 1, 1});
    const auto stdev = torch::tensor({0.229f, 0.224f, 0.225f}).view({3, 1, 1});
    const auto x = ((rgb.to(torch::kFloat32) / 255.f - mean) / stdev).unsqueeze(0);
    const auto f = model->encode_image(x);

    {
        INFO("vita sam2 encode output in " << dir << "/encode");
        REQUIRE(f.backbone_fpn.size() == 3);
        const auto check = [&](const std::string& name, const torch::Tensor& expected) {
            INFO(name << ".npy");
            const auto got = read_npy_tensor(dir + "/encode", name);
            REQUIRE(got.sizes() == expected.sizes());
            CHECK(max_abs_diff(got, expected) <= sam2_tolerance);
        };
        for (std::size_t i = 0; i < f.backbone_fpn.size(); ++i) {
            check("backbone_fpn_" + std::to_string(i), f.backbone_fpn[i]);
            check("vision_pos_enc_" + std::to_string(i), f.vision_pos_enc[i]);
        }
        for (std::size_t i = 0; i < f.high_res_feats.size(); ++i)
            check("high_res_feats_" + std::to_string(i), f.high_res_feats[i]);
        check("image_embed", f.image_embed);
    }

    // --point 40,70 (multimask) and --point 40,70 --point 100,20,0 --single-mask; the image is
    // the network's size, so the clicks are already in input pixels
    sam2::Prompts one;
    one.point_coords = torch::tensor({40.f, 70.f}).view({1, 1, 2});
    one.point_labels = torch::tensor({std::int64_t{1}}).view({1, 1});
    check_predict_output(dir + "/predict", model->predict(f, one, /*multimask_output=*/true), 3);
    sam2::Prompts two;
    two.point_coords = torch::tensor({40.f, 70.f, 100.f, 20.f}).view({1, 2, 2});
    two.point_labels = torch::tensor({std::int64_t{1}, std::int64_t{0}}).view({1, 2});
    check_predict_output(dir + "/predict_single", model->predict(f, two, /*multimask_output=*/false), 1);
}
#endif
