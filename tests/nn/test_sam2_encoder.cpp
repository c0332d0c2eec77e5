// The SAM2 image encoder against the official implementation (golden tensors), and its input checks.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <torch/torch.h>

#include <vita/core/error.hpp>
#include <vita/nn/sam2/config.hpp>
#include <vita/nn/sam2/hiera.hpp>
#include <vita/nn/sam2/position_encoding.hpp>
#include <vita/nn/sam2/sam2_image_model.hpp>

#include "sam2_golden.hpp"

using vita::test::golden;
using vita::test::max_abs_diff;
using vita::test::sam2_tolerance;

TEST_CASE("Hiera trunk levels match the official implementation", "[nn][sam2]")
{
    auto model = vita::test::golden_model();
    SECTION("with autograd on (every Linear through torch::linear)")
    {
        const auto levels = model->image_encoder->trunk(golden()["input.x"]).levels;
        for (std::size_t i = 0; i < 4; ++i) {
            CAPTURE(i);
            CHECK(max_abs_diff(levels[i].detach(), golden()["trunk.level" + std::to_string(i)]) <= sam2_tolerance);
        }
    }
    torch::NoGradGuard no_grad;  // below: the inference path (oneDNN linears where available)
    SECTION("square input")
    {
        const auto levels = model->image_encoder->trunk(golden()["input.x"]).levels;
        REQUIRE(levels.size() == 4);
        for (std::size_t i = 0; i < 4; ++i) {
            CAPTURE(i);
            CHECK(max_abs_diff(levels[i], golden()["trunk.level" + std::to_string(i)]) <= sam2_tolerance);
        }
    }
    SECTION("non-square input, batch 2")
    {
        const auto levels = model->image_encoder->trunk(golden()["input.x_rect"]).levels;
        for (std::size_t i = 0; i < 4; ++i) {
            CAPTURE(i);
            CHECK(max_abs_diff(levels[i], golden()["trunk_rect.level" + std::to_string(i)]) <= sam2_tolerance);
        }
    }
}

TEST_CASE("FPN neck levels and sine position encodings match the official implementation", "[nn][sam2]")
{
    auto model = vita::test::golden_model();
    torch::NoGradGuard no_grad;
    const auto out = model->image_encoder->neck(model->image_encoder->trunk(golden()["input.x"]).levels);
    for (std::size_t i = 0; i < 4; ++i) {
        CAPTURE(i);
        CHECK(max_abs_diff(out.features[i], golden()["neck.features" + std::to_string(i)]) <= sam2_tolerance);
        CHECK(max_abs_diff(out.pos[i], golden()["neck.pos" + std::to_string(i)]) <= sam2_tolerance);
    }
}

TEST_CASE("encode_image gives the official high-res features and image embedding", "[nn][sam2]")
{
    auto model = vita::test::golden_model();
    torch::NoGradGuard no_grad;
    const auto f = model->encode_image(golden()["input.x"]);
    REQUIRE(f.backbone_fpn.size() == 3);  // scalp = 1
    REQUIRE(f.vision_pos_enc.size() == 3);
    for (std::size_t i = 0; i < 3; ++i) {
        CAPTURE(i);
        CHECK(max_abs_diff(f.backbone_fpn[i], golden()["neck.features" + std::to_string(i)]) <= sam2_tolerance);
        CHECK(max_abs_diff(f.vision_pos_enc[i], golden()["neck.pos" + std::to_string(i)]) <= sam2_tolerance);
    }
    CHECK(max_abs_diff(f.high_res_feats[0], golden()["image.high_res0"]) <= sam2_tolerance);
    CHECK(max_abs_diff(f.high_res_feats[1], golden()["image.high_res1"]) <= sam2_tolerance);
    CHECK(max_abs_diff(f.image_embed, golden()["image.image_embed"]) <= sam2_tolerance);
}

TEST_CASE("the inference kernels of the encoder compute what their plain LibTorch forms do", "[nn][sam2]")
{
    torch::manual_seed(3);
    SECTION("detail::linear: oneDNN's 1x1 convolution at and above 256 rows, torch::linear below")
    {
        if (!at::hasMKLDNN())
            WARN("this LibTorch has no oneDNN: both sides are torch::linear");
        for (const bool bias : {true, false}) {
            torch::nn::Linear layer(torch::nn::LinearOptions(40, 24).bias(bias));
            for (const std::int64_t rows : {7, 255, 256, 300}) {
                CAPTURE(bias, rows);
                const auto x = torch::randn({1, rows, 40});
                const auto expected = torch::linear(x, layer->weight, bias ? layer->bias : torch::Tensor());
                torch::NoGradGuard no_grad;
                const auto y = vita::nn::sam2::detail::linear(layer, x);
                REQUIRE(y.sizes() == expected.sizes());
                CHECK(max_abs_diff(y, expected) <= 1e-5);
                // a non-contiguous input (a transposed view) gives the same
                const auto xt = x[0].t().contiguous().t().unsqueeze(0);
                CHECK(max_abs_diff(vita::nn::sam2::detail::linear(layer, xt), expected) <= 1e-5);
            }
        }
    }
    SECTION("detail::attention: oneDNN's grouped convolutions from 64 queries and 64 keys, batched matmuls below")
    {
        const auto plain = [](const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v) {
            const auto p = torch::softmax(torch::matmul(q, k.transpose(-2, -1)) / std::sqrt(double(q.size(-1))), -1);
            return torch::matmul(p, v);
        };
        for (const auto& [lq, lk] : {std::pair<std::int64_t, std::int64_t>{64, 64}, {100, 70}, {80, 20}, {16, 64}}) {
            CAPTURE(lq, lk);
            const auto q = torch::randn({2, 3, lq, 8}), k = torch::randn({2, 3, lk, 8}), v = torch::randn({2, 3, lk, 8});
            const auto expected = plain(q, k, v);
            torch::NoGradGuard no_grad;
            const auto y = vita::nn::sam2::detail::attention(q, k, v);
            REQUIRE(y.sizes() == expected.sizes());
            CHECK(max_abs_diff(y, expected) <= 1e-5);
            // strided inputs (slices of a packed tensor, as Hiera's q, k and v are) give the same
            const auto m = std::min(lq, lk);
            const auto packed = torch::stack({q.narrow(2, 0, m), k.narrow(2, 0, m), v.narrow(2, 0, m)}, 2);
            const auto qs = packed.select(2, 0), ks = packed.select(2, 1), vs = packed.select(2, 2);
            CHECK(max_abs_diff(vita::nn::sam2::detail::attention(qs, ks, vs), plain(qs, ks, vs)) <= 1e-5);
        }
    }
    SECTION("detail::max_pool_hw: max_pool2d over (H, W) of the NCHW permutation, rows that do not fill a window dropped")
    {
        for (const auto& shape : {std::vector<std::int64_t>{2, 9, 7, 5}, std::vector<std::int64_t>{3, 2, 8, 8, 6}}) {
            const auto x = torch::randn(shape);
            const auto d = x.dim();
            const auto nchw = x.reshape({-1, x.size(d - 3), x.size(d - 2), x.size(d - 1)}).permute({0, 3, 1, 2});
            auto expected = torch::max_pool2d(nchw.contiguous(), {2, 3}, {2, 3}).permute({0, 2, 3, 1});
            auto sizes = x.sizes().vec();
            sizes[d - 3] /= 2;
            sizes[d - 2] /= 3;
            expected = expected.reshape(sizes);
            const auto y = vita::nn::sam2::detail::max_pool_hw(x, 2, 3);
            REQUIRE(y.sizes() == expected.sizes());
            CHECK(torch::equal(y, expected));
            CHECK(y.is_contiguous());
        }
    }
}

TEST_CASE("Sine position encoding has the analytic first channels", "[nn][sam2]")
{
    // Channel 0 = sin(2π y/(H+1e-6)) and channel 1 = cos of the same (frequency 1); x from channel F.
    vita::nn::sam2::PositionEmbeddingSine pe(8);
    const auto p = pe->encode(3, 5);
    REQUIRE(p.sizes() == torch::IntArrayRef({8, 3, 5}));
    const double two_pi = 2 * 3.14159265358979323846;
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 5; ++x) {
            CHECK(p[0][y][x].item<double>() == Approx(std::sin(two_pi * (y + 1) / (3 + 1e-6))).margin(1e-6));
            CHECK(p[1][y][x].item<double>() == Approx(std::cos(two_pi * (y + 1) / (3 + 1e-6))).margin(1e-6));
            CHECK(p[4][y][x].item<double>() == Approx(std::sin(two_pi * (x + 1) / (5 + 1e-6))).margin(1e-6));
        }
}

TEST_CASE("SAM2 encoder runs at 512x512 and gives the documented shapes", "[nn][sam2]")
{
    // Random weights; only shapes are checked (input sizes other than 1024 must work).
    vita::nn::sam2::Sam2ImageModel model(vita::nn::sam2::tiny(vita::nn::sam2::model_version::sam2_1, 512));
    model->eval();
    torch::NoGradGuard no_grad;
    const auto f = model->encode_image(torch::randn({1, 3, 512, 512}));
    CHECK(f.image_embed.sizes() == torch::IntArrayRef({1, 256, 32, 32}));
    CHECK(f.high_res_feats[0].sizes() == torch::IntArrayRef({1, 32, 128, 128}));
    CHECK(f.high_res_feats[1].sizes() == torch::IntArrayRef({1, 64, 64, 64}));
    const auto pred = model->predict(f, {torch::tensor({{{256.f, 256.f}}}), torch::tensor({{1}}), {}, {}});
    CHECK(pred.low_res_masks.sizes() == torch::IntArrayRef({1, 3, 128, 128}));
    CHECK(pred.iou_predictions.sizes() == torch::IntArrayRef({1, 3}));
}

TEST_CASE("SAM2 encoder rejects bad input with errors naming the argument", "[nn][sam2]")
{
    auto model = vita::test::golden_model();
    torch::NoGradGuard no_grad;
    using Catch::Matchers::Contains;
    CHECK_THROWS_AS(model->image_encoder->trunk(torch::randn({1, 3, 100, 128})), vita::shape_error);
    CHECK_THROWS_WITH(model->image_encoder->trunk(torch::randn({1, 3, 100, 128})), Contains("'x'") && Contains("multiples of 32"));
    CHECK_THROWS_AS(model->image_encoder->trunk(torch::randn({1, 4, 128, 128})), vita::shape_error);
    CHECK_THROWS_WITH(model->image_encoder->trunk(torch::randn({1, 4, 128, 128})), Contains("'x'") && Contains("channel extent must be 3"));
    CHECK_THROWS_AS(model->image_encoder->trunk(torch::randn({3, 128, 128})), vita::shape_error);
    CHECK_THROWS_AS(model->encode_image(torch::randn({1, 3, 64, 64})), vita::shape_error);
    CHECK_THROWS_WITH(model->encode_image(torch::randn({1, 3, 64, 64})), Contains("'x'") && Contains("image_size"));
    CHECK_THROWS_AS(model->image_encoder->neck(std::vector<torch::Tensor>{torch::randn({1, 8, 32, 32})}), vita::shape_error);
    CHECK_THROWS_WITH(model->image_encoder->neck(std::vector<torch::Tensor>{torch::randn({1, 8, 32, 32})}), Contains("'xs'"));
}

TEST_CASE("SAM2 parts that do not fit together are rejected at construction", "[nn][sam2]")
{
    using namespace vita::nn::sam2;
    const auto trunk = hiera_options(model_size::tiny);
    CHECK_THROWS_AS(ImageEncoder(Hiera(trunk), FpnNeck(FpnNeckOptions(256, {896, 448, 224, 112}))), vita::argument_error);
    CHECK_THROWS_AS(MaskDecoder(MaskDecoderOptions(256), TwoWayTransformer(TwoWayTransformerOptions().embedding_dim(128))),
                    vita::argument_error);
    CHECK_THROWS_AS(Sam2ImageModel(tiny().image_size(500)), vita::argument_error);
    // A query-pooling block needs an even window (the reference cannot un-partition an odd one).
    CHECK_THROWS_AS(Hiera(HieraOptions().stages({1, 1}).window_spec({3, 3}).global_att_blocks({}).q_pool(1)),
                    vita::argument_error);
}
