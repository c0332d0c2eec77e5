// The ViTA model (vita/nn/vita_model/): parameter counts of the presets, gradients, the A4 isolation,
// inference through the library's post-processing, the loss terms, configurations, SAM2
// initialisation and model files.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <string>

#include <torch/torch.h>

#include <vita/nn/checkpoint/state_dict.hpp>
#include <vita/nn/sam2/sam2_image_model.hpp>
#include <vita/nn/vita_model/checkpoint.hpp>
#include <vita/nn/vita_model/config.hpp>
#include <vita/nn/vita_model/inference.hpp>
#include <vita/nn/vita_model/loss.hpp>
#include <vita/nn/vita_model/parameters.hpp>
#include <vita/nn/vita_model/vita_model.hpp>
#include <vita/pipeline/postprocess.hpp>
#include <vita/loss/pdt.hpp>

#include "micro_vita.hpp"
#include "support/errors.hpp"
#include "test_checkpoint_support.hpp"

namespace vn = vita::nn::vita_model;
namespace s2 = vita::nn::sam2;
using Catch::Matchers::Contains;

using vita::test::micro;
using vita::test::micro_d;
using vita::test::micro_trunk;
using vita::test::micro_transformer;
using vita::test::copy_weights;
using vita::test::random_targets;

TEST_CASE("ViTA-B+ at 512: every preset's inference parameter count is the architecture's, a5-vita rounds to 73.20M",
          "[nn][vita]")
{
    // SAM2-B+ pieces (docs: sam2-notes §6): trunk, neck, conv_s0+conv_s1, two-way transformer,
    // output upscaling, one hypernetwork MLP 256→256→256→32; tokens and embeddings are 256 each.
    // The aux depth head: 3 lateral 1x1 (256→64, bias), 2 fusion 3x3 (64→64, bias), a 1x1 to one
    // channel without bias (the SSI loss is shift-invariant): 3·16'448 + 2·36'928 + 64.
    const std::int64_t trunk = 68'675'712, neck = 431'104, high_res = 24'672 + 256, cmt = 3'291'264,
                       upscaling = 73'952, mlp = 139'808, token = 256, dense = 256, aux = 123'264;
    struct row
    {
        const char* name;
        std::int64_t tokens;  // K_s + K_g
        bool aux;
    };
    for (const auto& r : {row{"a1-genie", 1, false}, row{"a2-su", 3, false}, row{"a3-gd", 3, true},
                          row{"a4-su-gd", 5, true}, row{"a5-vita", 5, true}}) {
        INFO(r.name);
        const auto config = vn::preset(r.name);
        REQUIRE(config.model.image_size() == 512);
        vn::VitaModel model(config.model);
        const auto counts = vn::parameter_counts(*model);
        const auto at = [&](const char* c) {
            for (const auto& x : counts)
                if (x.component == c)
                    return x.count;
            FAIL("no component " << c);
            return std::int64_t{0};
        };
        CHECK(at("trunk") == trunk);
        CHECK(at("neck") == neck);
        CHECK(at("high_res") == high_res);
        CHECK(at("cmt") == cmt);
        CHECK(at("dense") == dense);
        CHECK(at("prompt_tokens") == 4 * token);
        CHECK(at("heads") == upscaling + r.tokens * (token + mlp));
        CHECK(at("aux_head") == (r.aux ? aux : 0));
        const auto total = trunk + neck + high_res + cmt + dense + 4 * token + upscaling + r.tokens * (token + mlp);
        CHECK(vn::inference_parameters(*model) == total);
        std::int64_t all = 0;
        for (const auto& p : model->parameters())
            all += p.numel();
        CHECK(all == total + (r.aux ? aux : 0));
        if (std::string(r.name) == "a5-vita") {
            CHECK(total == 73'198'560);
            CHECK(std::round(total / 1e4) / 100 == Approx(73.20));  // Table IV: ViTA 73.20M
        }
        if (std::string(r.name) == "a2-su")
            CHECK(std::round(total / 1e4) / 100 == Approx(72.92));  // GeNIE's 72.92M: three mask tokens, no IoU head
    }
}

TEST_CASE("gradients reach every trainable parameter of each cpu preset and none of a frozen encoder", "[nn][vita]")
{
    torch::manual_seed(3);
    for (const auto& name : {"a1-genie-cpu", "a2-su-cpu", "a3-gd-cpu", "a4-su-gd-cpu", "a5-vita-cpu", "frozen"}) {
        INFO(name);
        const bool frozen = std::string(name) == "frozen";
        auto config = vn::preset(frozen ? "a5-vita-cpu" : name);
        config.model.image_size(128).freeze_encoder(frozen);
        vn::VitaModel model(config.model);
        model->train();
        const auto out = model->forward(torch::randn({1, 3, 128, 128}));
        CHECK(out.semantic_logits.sizes() == torch::IntArrayRef{1, config.model.semantic_tokens(), 32, 32});
        CHECK(out.geometric_logits.defined() == (config.model.geometric_tokens() == 2));
        CHECK(out.aux_depth.defined() == config.model.aux_depth());
        auto terms = config.loss(out, random_targets(1, 128));
        REQUIRE(std::isfinite(terms.total.item<double>()));
        terms.total.backward();
        std::int64_t trainable = 0;
        for (const auto& p : model->named_parameters()) {
            const bool encoder = p.key().rfind("image_encoder.", 0) == 0;
            if (frozen && encoder) {
                CHECK_FALSE(p.value().requires_grad());
                CHECK_FALSE(p.value().grad().defined());
                continue;
            }
            INFO(p.key());
            ++trainable;
            REQUIRE(p.value().grad().defined());
            CHECK(p.value().grad().abs().sum().item<double>() > 0);
        }
        CHECK(trainable > 0);
        model->eval();
        CHECK_FALSE(model->forward(torch::randn({1, 3, 128, 128})).aux_depth.defined());
    }
}

TEST_CASE("A4 blocks the cross-modal flow: a geometric token changes the semantic logits in a5, never in a4",
          "[nn][vita]")
{
    torch::NoGradGuard no_grad;
    torch::manual_seed(5);
    vn::VitaModel joint(micro());
    vn::VitaModel separate(micro().cross_modal(vn::cross_modal::separate));
    vn::VitaModel masked(micro().cross_modal(vn::cross_modal::masked));
    copy_weights(*joint, *separate);
    copy_weights(*joint, *masked);
    for (auto* m : {&joint, &separate, &masked})
        (*m)->eval();
    const auto x = torch::randn({2, 3, 64, 64});
    const auto before_joint = joint->forward(x), before_separate = separate->forward(x),
               before_masked = masked->forward(x);
    for (auto* m : {&joint, &separate, &masked})
        (*m)->geometric_tokens->weight.add_(torch::randn_like((*m)->geometric_tokens->weight));
    const auto after_joint = joint->forward(x), after_separate = separate->forward(x), after_masked = masked->forward(x);

    CHECK(torch::equal(before_separate.semantic_logits, after_separate.semantic_logits));
    CHECK_FALSE(torch::equal(before_separate.geometric_logits, after_separate.geometric_logits));
    CHECK_FALSE(torch::allclose(before_joint.semantic_logits, after_joint.semantic_logits));
    // The masked reading blocks only the direct attention: the prompts and the image tokens still carry it.
    CHECK_FALSE(torch::allclose(before_masked.semantic_logits, after_masked.semantic_logits));

    // The mask: semantic rows may not see geometric columns and vice versa; prompts see and are seen by all.
    const auto mask = masked->token_mask();  // 4 prompts, 3 semantic, 2 geometric
    CHECK(mask.slice(0, 4, 7).slice(1, 7).any().item<bool>() == false);
    CHECK(mask.slice(0, 7).slice(1, 4, 7).any().item<bool>() == false);
    CHECK(mask.slice(0, 0, 4).all().item<bool>());
    CHECK(mask.slice(1, 0, 4).all().item<bool>());
    // An all-true mask is the unmasked transformer.
    const auto e = torch::randn({1, micro_d, 4, 4}), pe = torch::randn({1, micro_d, 4, 4}), q = torch::randn({1, 9, micro_d});
    const auto plain = joint->transformer(e, pe, q);
    const auto all = joint->transformer(e, pe, q, torch::ones({9, 9}, torch::kBool));
    CHECK(torch::allclose(plain.queries, all.queries, 1e-6, 1e-6));
    CHECK_THROWS_WITH(joint->transformer(e, pe, q, torch::ones({8, 8}, torch::kBool)), Contains("token_mask"));
}

TEST_CASE("A3 has no cross-modal interaction: the semantic token never changes the geometric logits",
          "[nn][vita]")
{
    torch::NoGradGuard no_grad;
    torch::manual_seed(6);
    // The a3-gd preset's token layout on the micro trunk (one semantic, two geometric tokens).
    const auto a3 = vn::preset("a3-gd-cpu").model;
    const auto options = micro(a3.semantic_tokens(), a3.geometric_tokens()).cross_modal(a3.cross_modal());
    vn::VitaModel model(options), control(micro(1, 2));  // control: the same tokens in one joint pass
    copy_weights(*model, *control);
    model->eval();
    control->eval();
    const auto x = torch::randn({1, 3, 64, 64});
    const auto before = model->forward(x), before_control = control->forward(x);
    for (auto* m : {&model, &control})
        (*m)->semantic_tokens->weight.add_(torch::randn_like((*m)->semantic_tokens->weight));
    const auto after = model->forward(x), after_control = control->forward(x);
    CHECK(torch::equal(before.geometric_logits, after.geometric_logits));
    CHECK_FALSE(torch::equal(before.semantic_logits, after.semantic_logits));
    CHECK_FALSE(torch::allclose(before_control.geometric_logits, after_control.geometric_logits));
}

namespace {

/// A user-defined fusion policy (examples/02 style): the geometric factor alone.
struct geometry_only
{
    template <class C, class P, class S, class E>
    auto operator()(const C&, const P&, const S& r_slope, const E& r_elev) const
    {
        return torch::Tensor(1 - torch::max(r_slope, r_elev));
    }
};

}  // namespace

TEST_CASE("inference: P, C and T at the input size come from the library's post-processing, any fusion policy",
          "[nn][vita]")
{
    torch::NoGradGuard no_grad;
    torch::manual_seed(7);
    vn::VitaModel model(micro());
    model->eval();
    const auto out = model->forward(torch::randn({2, 3, 64, 64}));
    const auto maps = vn::infer(out, 80, 96);
    CHECK(maps.traversability.sizes() == torch::IntArrayRef{2, 80, 96});
    const auto m = vn::upsample_logits(out.semantic_logits, 80, 96), g = vn::upsample_logits(out.geometric_logits, 80, 96);
    const auto ref = vita::pipeline::postprocess<>{}(m, g);
    CHECK(torch::equal(maps.probability, ref.probability));
    CHECK(torch::equal(maps.confidence, ref.confidence));
    CHECK(torch::equal(maps.traversability, ref.traversability));
    CHECK(torch::allclose(maps.traversability,
                          maps.confidence * maps.probability * (1 - (maps.r_slope + maps.r_elev) / 2), 1e-6, 1e-6));

    const auto runtime = vn::infer(out, 80, 96, vn::uncertainty_measure::variance, vn::fusion_policy::min_of_factors, 0.5);
    vita::pipeline::postprocess<vita::uncertainty::variance, vita::fusion::min_of_factors> post;
    post.confidence.alpha = 0.5;
    CHECK(torch::equal(runtime.traversability, vn::infer(out, 80, 96, post).traversability));

    const auto mine = vn::infer(out, 80, 96, vita::pipeline::postprocess<vita::uncertainty::variance, geometry_only>{});
    CHECK(torch::allclose(mine.traversability, 1 - torch::max(mine.r_slope, mine.r_elev)));

    // A1: one token and no geometry: C = 1 and T = P = σ(M).
    vn::VitaModel a1(micro(1, 0));
    a1->eval();
    const auto o1 = a1->forward(torch::randn({1, 3, 64, 64}));
    const auto m1 = vn::infer(o1, 64, 64, vn::uncertainty_measure::variance, vn::fusion_policy::semantic_only);
    CHECK(torch::equal(m1.probability, torch::sigmoid(vn::upsample_logits(o1.semantic_logits, 64, 64)).squeeze(1)));
    CHECK(torch::equal(m1.confidence, torch::ones_like(m1.confidence)));
    CHECK(torch::allclose(m1.traversability, m1.probability));
    CHECK_FALSE(m1.r_slope.defined());
    // The paper's product with the absent geometry: R = 0 exactly, so T = C·P.
    const auto m1c = vn::infer(o1, 64, 64);
    CHECK(torch::equal(m1c.traversability, m1c.confidence * m1c.probability));
}

TEST_CASE("the loss: L_sem is the strategy over the per-hypothesis PDT losses, L = L_sem + λ_geo (L_geo + L_distill)",
          "[nn][vita]")
{
    torch::manual_seed(11);
    const auto logits = torch::randn({2, 3, 16, 16}, torch::requires_grad());
    auto t = random_targets(2, 16);
    const auto valid = torch::ones({2, 16, 16});
    // A1's perspective is SAM2's mask loss: 20 x focal(0.25, 2) + Dice with +1 smoothing.
    const auto x = logits.select(1, 0).detach();
    const auto y = t.label.clone();
    const auto ok = (y != 255).to(torch::kFloat32);
    const auto yy = y * ok;
    const auto p = torch::sigmoid(x) * ok;
    const auto dice = 1 - (2 * (p * yy).sum({1, 2}) + 1) / (p.sum({1, 2}) + yy.sum({1, 2}) + 1);
    const auto ce = torch::binary_cross_entropy_with_logits(x, yy, {}, {}, at::Reduction::None);
    const auto pt = torch::sigmoid(x) * yy + (1 - torch::sigmoid(x)) * (1 - yy);
    const auto focal_px = (0.25 * yy + 0.75 * (1 - yy)) * ce * (1 - pt).pow(2);
    const auto focal = (focal_px * ok).sum({1, 2}) / ok.sum({1, 2});
    vn::VitaLoss a1_loss;
    a1_loss.perspectives = {vn::sam2_mask_perspective()};
    a1_loss.tversky_eps = 0.5;
    const auto a1 = a1_loss.semantic_loss().per_image(x.unsqueeze(1), y, valid);
    CHECK(torch::allclose(a1.squeeze(1), 20 * focal + dice, 1e-5, 1e-6));

    // The composition, with the terms returned separately.
    vn::VitaModel model(micro());
    model->train();
    const auto out = model->forward(torch::randn({2, 3, 64, 64}));
    t = random_targets(2, 64);
    vn::VitaLoss loss;
    const auto terms = loss(out, t);
    CHECK(terms.geometric.item<double>() > 0);
    CHECK(terms.distill.item<double>() > 0);
    CHECK(std::isfinite(terms.distill.item<double>()));  // the NaN depth holes are ignored
    CHECK(terms.total.item<double>() ==
          Approx(terms.semantic.item<double>() + 2 * (terms.geometric.item<double>() + terms.distill.item<double>())));
    const auto per = loss.semantic_loss().per_image(vn::upsample_logits(out.semantic_logits, 64, 64), t.label,
                                                    torch::ones({2, 64, 64}));
    CHECK(terms.semantic.item<double>() == Approx(per.sum(1).mean().item<double>()));
    loss.strategy = vn::semantic_strategy::wta;
    CHECK(loss(out, t).semantic.item<double>() == Approx(std::get<0>(per.min(1)).mean().item<double>()));
    const auto risk = torch::sigmoid(vn::upsample_logits(out.geometric_logits, 64, 64));
    const auto geo = 0.5 * ((risk.select(1, 0) - t.slope).pow(2).mean() + (risk.select(1, 1) - t.elev).pow(2).mean());
    CHECK(terms.geometric.item<double>() == Approx(geo.item<double>()).epsilon(1e-4));

    // Label 255 is ignored: the same as any label with valid = 0 there.
    auto t2 = t;
    t2.label = t.label.clone();
    t2.label.slice(1, 0, 4).fill_(1.0);
    t2.valid = torch::ones({2, 64, 64});
    t2.valid.slice(1, 0, 4).fill_(0.0);
    CHECK(loss(out, t2).semantic.item<double>() == Approx(loss(out, t).semantic.item<double>()).epsilon(1e-6));
    t.slope = torch::Tensor{};
    CHECK_THROWS_WITH(loss(out, t), Contains("'slope'"));
}

TEST_CASE("configurations: presets validate, key/value round trip, impossible values name the file and the key",
          "[nn][vita]")
{
    for (const auto& name : vn::preset_names()) {
        INFO(name);
        const auto c = vn::preset(name);
        CHECK_NOTHROW(c.validate());
        const auto back = vn::config_from_key_values(vn::to_key_values(c), "round trip");
        CHECK(vn::to_key_values(back) == vn::to_key_values(c));
    }
    CHECK(vn::preset("a1-genie-cpu").encoder == s2::model_size::tiny);
    CHECK(vn::preset("a4-su-gd").model.cross_modal() == vn::cross_modal::separate);
    CHECK(vn::preset("a3-gd").model.cross_modal() == vn::cross_modal::separate);
    CHECK(vn::preset("a3-gd-cpu").model.cross_modal() == vn::cross_modal::separate);
    CHECK(vn::preset("a5-vita-cpu").model.cross_modal() == vn::cross_modal::joint);
    CHECK(vn::preset("a5-vita").fusion == vn::fusion_policy::conservative_product);
    CHECK(vn::preset("a2-su").fusion == vn::fusion_policy::semantic_only);
    CHECK_THROWS_WITH(vn::preset("a6"), Contains("names no preset: 'a6'"));

    using kv = std::vector<std::pair<std::string, std::string>>;
    const auto c = vn::config_from_key_values(kv{{"preset", "a5-vita"}, {"image_size", "256"}, {"strategy", "amcl"},
                                                 {"perspectives.0.focal_alpha", "0.3"},
                                                 {"perspectives.1.focal_alpha", "0.5"},
                                                 {"perspectives.2.focal_alpha", "0.7"}},
                                              "config 'x.yaml'");
    CHECK(c.model.image_size() == 256);
    CHECK(c.loss.strategy == vn::semantic_strategy::amcl);
    CHECK(c.loss.perspectives.at(2).focal_alpha == 0.7);
    CHECK(c.loss.perspectives.at(2).alpha_fp == 1.0);
    CHECK_THROWS_WITH(vn::config_from_key_values(kv{{"lambda_gep", "2"}}, "config 'x.yaml'"),
                      Contains("config 'x.yaml': key 'lambda_gep'") && Contains("is not a configuration key"));
    CHECK_THROWS_WITH(vn::config_from_key_values(kv{{"semantic_tokens", "2"}}, "config 'x.yaml'"),
                      Contains("config 'x.yaml': key 'perspectives' has 3 perspectives but semantic_tokens is 2"));
    CHECK_THROWS_WITH(vn::config_from_key_values(kv{{"prompt_tokens", "0"}}, "config 'x.yaml'"),
                      Contains("config 'x.yaml'") && Contains("'prompt_tokens' is 0 but must be >= 1"));
    CHECK_THROWS_WITH(vn::config_from_key_values(kv{{"image_size", "500"}}, "config 'x.yaml'"),
                      Contains("config 'x.yaml'") && Contains("'image_size' is 500 but must be a positive multiple of 32"));
    CHECK_THROWS_WITH(vn::config_from_key_values(kv{{"image_size", "5x"}}, "f"), Contains("key 'image_size' = '5x' is not an integer"));
    // fuzz_model_config: a first window of 0 made the trunk's input multiple 0 (image_size % 0).
    CHECK_THROWS_WITH(vn::config_from_key_values(kv{{"trunk.window_spec", "0,4,14,7"}}, "f"),
                      Contains("'trunk.window_spec' must begin with a window of 1 to 1048576 patches, not 0"));
    CHECK_THROWS_WITH(vn::config_from_key_values(kv{{"fusion", "sum"}}, "f"),
                      Contains("key 'fusion' = 'sum' is not one of conservative_product, min_of_factors"));
    CHECK_THROWS_WITH(vn::config_from_key_values(kv{{"geometric_tokens", "0"}, {"cross_modal", "separate"}}, "f"),
                      Contains("'cross_modal' must be 'joint' without geometric tokens"));
    CHECK_THROWS_WITH(vn::config_from_key_values(kv{{"image_size", "256"}, {"image_size", "512"}}, "f"),
                      Contains("key 'image_size' = '512' is given twice"));
}

TEST_CASE("an official-format SAM2 checkpoint initialises ViTA: the encoder features equal Sam2ImageModel's exactly",
          "[nn][vita][checkpoint]")
{
    torch::NoGradGuard no_grad;
    torch::manual_seed(13);
    const auto sam2_options = s2::Sam2ImageModelOptions(micro_trunk(), vn::VitaModelOptions(micro_trunk(), 64).hidden_dim(micro_d).neck())
                                  .transformer(micro_transformer())
                                  .mask_decoder(s2::MaskDecoderOptions(micro_d).iou_head_hidden_dim(32))
                                  .image_size(64);
    s2::Sam2ImageModel sam2(sam2_options);
    sam2->no_mem_embed.normal_();
    sam2->eval();
    auto file = vita::nn::checkpoint::state_dict_of(*sam2);
    file.insert("memory_encoder.out_proj.weight", torch::zeros({4, 4}));  // a video-only key: reported unused

    vn::VitaModel model(micro());
    model->eval();
    const auto report = vn::init_from_sam2(*model, file, "checkpoint 'micro.pt'");
    const auto x = torch::randn({1, 3, 64, 64});
    const auto a = sam2->encode_image(x);
    const auto b = model->encode_image(x);
    CHECK(torch::equal(a.image_embed, b.image_embed));
    CHECK(torch::equal(a.high_res_feats[0], b.high_res_feats[0]));
    CHECK(torch::equal(a.high_res_feats[1], b.high_res_feats[1]));
    CHECK(torch::equal(model->semantic_tokens->weight, sam2->sam_mask_decoder->mask_tokens->weight.slice(0, 1, 4)));
    CHECK(torch::equal(model->geometric_tokens->weight[1], sam2->sam_mask_decoder->mask_tokens->weight[0]));
    CHECK(torch::equal(model->pe_layer->positional_encoding_gaussian_matrix,
                       sam2->sam_prompt_encoder->pe_layer->positional_encoding_gaussian_matrix));
    // With the same transformer, tokens and MLPs, the semantic logits are SAM2's multimask logits
    // would need SAM2's prompt tokens; here the upscaling path is checked through the MLP weights.
    const auto& mlp = model->semantic_mlps[2]->as<s2::Mlp>()->layers[0]->as<torch::nn::Linear>()->weight;
    CHECK(torch::equal(mlp, sam2->sam_mask_decoder->output_hypernetworks_mlps[3]->as<s2::Mlp>()->layers[0]
                                ->as<torch::nn::Linear>()->weight));
    const auto has = [](const std::vector<std::string>& v, const std::string& k) {
        return std::find(v.begin(), v.end(), k) != v.end();
    };
    CHECK(has(report.used, "image_encoder.trunk.pos_embed"));
    CHECK(has(report.used, "sam_mask_decoder.conv_s0.weight"));
    CHECK(has(report.unused, "sam_mask_decoder.iou_token.weight"));
    CHECK(has(report.unused, "sam_mask_decoder.iou_prediction_head.layers.0.weight"));
    CHECK(has(report.unused, "memory_encoder.out_proj.weight"));
    CHECK(has(report.random, "prompt_tokens.weight"));
    CHECK(has(report.random, "depth_head.head.weight"));
    CHECK_FALSE(has(report.random, "transformer.layers.0.self_attn.q_proj.weight"));

    // A checkpoint of another trunk width is named.
    vn::VitaModel wider(micro().trunk(micro_trunk().embed_dim(16)));
    CHECK_THROWS_AS(vn::init_from_sam2(*wider, file, "checkpoint 'micro.pt'"), vita::shape_error);
    file.erase("sam_mask_decoder.mask_tokens.weight");
    CHECK_THROWS_WITH(vn::init_from_sam2(*model, file, "checkpoint 'micro.pt'"),
                      Contains("checkpoint 'micro.pt' has no tensor 'sam_mask_decoder.mask_tokens.weight'"));
    CHECK(vita::test::throws_exactly<vita::missing_key_error>(
        [&] { vn::init_from_sam2(*model, file, "checkpoint 'micro.pt'"); }));
}

TEST_CASE("a ViTA model file round-trips with its configuration; another variant's file is refused by name",
          "[nn][vita][checkpoint]")
{
    vita::test::checkpoint::scratch_dir dir;
    torch::manual_seed(17);
    auto config = vn::preset("a5-vita-cpu");
    config.model.image_size(64);
    config.loss.lambda_geo = 3.5;
    vn::VitaModel model(config.model);
    const auto path = dir.file("a5.pt");
    vn::save_vita_model(path, config, *model);

    auto [back_config, back] = vn::load_vita_model(path);
    CHECK(vn::to_key_values(back_config) == vn::to_key_values(config));
    CHECK(back_config.loss.lambda_geo == 3.5);
    const auto a = vita::nn::checkpoint::state_dict_of(*model), b = vita::nn::checkpoint::state_dict_of(*back);
    REQUIRE(a.keys() == b.keys());
    for (const auto& item : a)
        CHECK(torch::equal(item.value(), b[item.key()]));

    auto other = vn::preset("a2-su-cpu");
    other.model.image_size(64);
    vn::VitaModel a2(other.model);
    CHECK_THROWS_WITH(vn::load_vita_weights(*a2, path),
                      Contains("model file '" + path + "' does not fit the module") && Contains("tensors are unexpected: 'geometric_mlps.0.layers.0.weight'"));
    CHECK_THROWS_WITH(vn::read_vita_config(dir.file("missing.pt")), Contains("missing.pt"));
    vita::nn::checkpoint::save_checkpoint(dir.file("plain.pt"), a);
    CHECK_THROWS_WITH(vn::read_vita_config(dir.file("plain.pt")), Contains("is not a ViTA model file"));
    CHECK(vita::test::throws_exactly<vita::missing_key_error>([&] { vn::read_vita_config(dir.file("plain.pt")); }));

    if (vita::test::checkpoint::python_has_torch()) {
        const auto cmd = std::string(vita::test::checkpoint::python()) + " -c \"import torch; d = torch.load('" + path +
                         "'); assert d['format'] == 'vita-model/1'; assert d['vita_config']['name'] == 'a5-vita-cpu'; "
                         "assert tuple(d['model']['prompt_tokens.weight'].shape) == (4, 256)\"";
        CHECK(std::system(cmd.c_str()) == 0);
    }
}

TEST_CASE("GeNIE's learned dense embedding replaces the no-mask embedding and the PE by maps at the input's grid",
          "[nn][vita]")
{
    torch::manual_seed(19);
    vn::VitaModel model(micro().dense_embedding(vn::dense_embedding::learned));
    CHECK_FALSE(model->no_mask_embed);
    REQUIRE(model->dense_embed.sizes() == torch::IntArrayRef{1, micro_d, 4, 4});
    REQUIRE(model->dense_pe.sizes() == torch::IntArrayRef{1, micro_d, 4, 4});
    for (const auto& r : vn::parameter_counts(*model))
        if (r.component == "dense")
            CHECK(r.count == 2 * micro_d * 4 * 4);
    model->train();
    auto out = model->forward(torch::randn({1, 3, 64, 64}));
    (out.semantic_logits.sum() + out.geometric_logits.sum()).backward();
    CHECK(model->dense_embed.grad().abs().sum().item<double>() > 0);
    CHECK(model->dense_pe.grad().abs().sum().item<double>() > 0);
    // Changing the maps changes the output (they are used, not only registered).
    torch::NoGradGuard no_grad;
    model->eval();
    const auto x = torch::randn({1, 3, 64, 64});
    const auto before = model->forward(x).semantic_logits;
    model->dense_pe.add_(1.0);
    CHECK_FALSE(torch::allclose(before, model->forward(x).semantic_logits));
}
