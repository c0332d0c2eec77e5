// The SAM2 prompt encoder and mask decoder against the official implementation (golden
// tensors), the mask selection, and the input checks.
#include <catch2/catch.hpp>

#include <string>

#include <torch/torch.h>

#include <vita/core/error.hpp>
#include <vita/nn/sam2/mask_decoder.hpp>
#include <vita/nn/sam2/prompt_encoder.hpp>
#include <vita/nn/sam2/sam2_image_model.hpp>

#include "sam2_golden.hpp"

using vita::test::golden;
using vita::test::max_abs_diff;
using vita::test::sam2_tolerance;

namespace {

vita::nn::sam2::Prompts golden_prompts(const std::string& tag)
{
    const auto& g = golden();
    vita::nn::sam2::Prompts p;
    if (g.contains(tag + ".point_coords")) {
        p.point_coords = g[tag + ".point_coords"];
        p.point_labels = g[tag + ".point_labels"].to(torch::kInt64);
    }
    if (g.contains(tag + ".boxes"))
        p.boxes = g[tag + ".boxes"];
    if (g.contains(tag + ".mask_input"))
        p.masks = g[tag + ".mask_input"];
    return p;
}

}  // namespace

TEST_CASE("Dense prompt position encoding matches the official get_dense_pe", "[nn][sam2]")
{
    auto model = vita::test::golden_model();
    CHECK(max_abs_diff(model->sam_prompt_encoder->get_dense_pe(), golden()["prompt.dense_pe"]) <= sam2_tolerance);
}

TEST_CASE("SAM2 predictions match the official prompt encoder and mask decoder", "[nn][sam2]")
{
    // points: 2 clicks + padding, multimask; box: box as 2 points + click, single mask (stability
    // fallback); mask: mask prompt + click, single mask; batch: 2 prompt sets on one image (repeat_image).
    const auto tag = GENERATE(as<std::string>{}, "case_points", "case_box", "case_mask", "case_batch");
    const bool multimask = tag == "case_points" || tag == "case_batch";
    CAPTURE(tag);
    auto model = vita::test::golden_model();
    torch::NoGradGuard no_grad;
    const auto features = model->encode_image(golden()["input.x"]);
    const auto prompts = golden_prompts(tag);

    SECTION("prompt embeddings")
    {
        auto p = prompts;
        if (p.boxes.defined()) {  // the predictor's form: the box corners are points 2 and 3 before the clicks
            p.point_coords = torch::cat({p.boxes.reshape({-1, 2, 2}), p.point_coords}, 1);
            p.point_labels = torch::cat({torch::tensor({{2, 3}}, torch::kInt64), p.point_labels}, 1);
            p.boxes = torch::Tensor();
        }
        const auto emb = model->sam_prompt_encoder(p);
        CHECK(max_abs_diff(emb.sparse, golden()[tag + ".sparse"]) <= sam2_tolerance);
        CHECK(max_abs_diff(emb.dense, golden()[tag + ".dense"]) <= sam2_tolerance);
    }
    SECTION("masks, IoU and object score")
    {
        const auto pred = model->predict(features, prompts, multimask);
        CHECK(max_abs_diff(pred.low_res_masks, golden()[tag + ".masks"]) <= sam2_tolerance);
        CHECK(max_abs_diff(pred.iou_predictions, golden()[tag + ".iou"]) <= sam2_tolerance);
        CHECK(max_abs_diff(pred.object_score_logits, golden()[tag + ".obj"]) <= sam2_tolerance);
    }
}

TEST_CASE("Prompt encoder embeds boxes without a padding point, as the official one", "[nn][sam2]")
{
    auto model = vita::test::golden_model();
    torch::NoGradGuard no_grad;
    vita::nn::sam2::Prompts p;
    p.point_coords = torch::tensor({{{5.f, 6.f}}});
    p.point_labels = torch::tensor({{0}});
    p.boxes = torch::tensor({{1.f, 2.f, 50.f, 60.f}});
    const auto emb = model->sam_prompt_encoder(p);
    CHECK(max_abs_diff(emb.sparse, golden()["prompt_box.sparse"]) <= sam2_tolerance);
}

TEST_CASE("Stability score is the IoU of the logits thresholded at +delta and -delta", "[nn][sam2]")
{
    vita::nn::sam2::MaskDecoder dec(vita::nn::sam2::MaskDecoderOptions(32),
                                    vita::nn::sam2::TwoWayTransformer(vita::nn::sam2::TwoWayTransformerOptions().embedding_dim(32)));
    // 4 pixels: 1.0 and 0.5 are in both sets, 0.0 only in the lower one, -1 in neither → 2/3.
    const auto logits = torch::tensor({1.0f, 0.5f, 0.0f, -1.0f}).view({1, 1, 2, 2});
    CHECK(dec->stability_scores(logits).item<double>() == Approx(2.0 / 3.0));
    CHECK(dec->stability_scores(torch::full({1, 1, 2, 2}, -1.0f)).item<double>() == 1.0);  // empty: 1
}

TEST_CASE("Single-mask output falls back to the best multimask output when unstable", "[nn][sam2]")
{
    auto model = vita::test::golden_model();
    torch::NoGradGuard no_grad;
    const auto f = model->encode_image(golden()["input.x"]);
    const auto prompts = golden_prompts("case_box");
    const auto multi = model->predict(f, prompts, true);
    const auto single = model->predict(f, prompts, false);
    // The golden single-mask logits have stability 0.44 < 0.98, so the mask with the highest IoU among 1..3 is taken.
    const auto best = multi.iou_predictions.argmax(1).item<std::int64_t>();
    CHECK(max_abs_diff(single.low_res_masks, multi.low_res_masks.slice(1, best, best + 1)) == 0.0);
    // The IoU logits travel with the selection: the official scores are their sigmoid, mask for mask.
    for (const auto* p : {&multi, &single})
        CHECK(max_abs_diff(torch::sigmoid(p->iou_logits), p->iou_predictions) < 1e-6);
    CHECK(max_abs_diff(single.iou_logits, multi.iou_logits.slice(1, best, best + 1)) == 0.0);
    model->train();  // the fallback only acts in eval mode: training returns mask token 0
    const auto train = model->predict(f, prompts, false);
    CHECK(max_abs_diff(train.low_res_masks, single.low_res_masks) > 0.0);
}

TEST_CASE("SAM2 decoder rejects bad prompts with errors naming the argument", "[nn][sam2]")
{
    auto model = vita::test::golden_model();
    torch::NoGradGuard no_grad;
    const auto f = model->encode_image(golden()["input.x"]);
    using Catch::Matchers::Contains;
    vita::nn::sam2::Prompts bad_coords{torch::zeros({1, 2, 3}), torch::zeros({1, 2}, torch::kInt64), {}, {}};
    CHECK_THROWS_AS(model->predict(f, bad_coords), vita::shape_error);
    CHECK_THROWS_WITH(model->predict(f, bad_coords), Contains("'point_coords'"));
    vita::nn::sam2::Prompts bad_labels{torch::zeros({1, 2, 2}), torch::zeros({1, 3}, torch::kInt64), {}, {}};
    CHECK_THROWS_AS(model->predict(f, bad_labels), vita::shape_error);
    CHECK_THROWS_WITH(model->predict(f, bad_labels), Contains("'point_labels'"));
    vita::nn::sam2::Prompts bad_mask{torch::zeros({1, 1, 2}), torch::ones({1, 1}, torch::kInt64), {},
                                     torch::zeros({1, 1, 16, 16})};
    CHECK_THROWS_AS(model->predict(f, bad_mask), vita::shape_error);
    CHECK_THROWS_WITH(model->predict(f, bad_mask), Contains("'masks'") && Contains("(1, 1, 32, 32)"));
    vita::nn::sam2::Prompts two_sets{torch::zeros({2, 1, 2}), torch::ones({2, 1}, torch::kInt64), {}, {}};
    auto f3 = f;
    f3.image_embed = f.image_embed.expand({3, -1, -1, -1});
    CHECK_THROWS_AS(model->predict(f3, two_sets), vita::shape_error);
    CHECK_THROWS_WITH(model->predict(f3, two_sets), Contains("'prompts'"));
}
