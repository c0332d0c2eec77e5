// SAM2's promptable-segmentation pretraining (include/vita/nn/pretrain/): the prompt sampler, the
// mask loss and its multimask minimum, the interactive loop, the pretrainer's resume, and the
// video-only tensors that make a checkpoint load into the official SAM2Base.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <vita/core/error.hpp>
#include <vita/nn/checkpoint/sam2_video_parts.hpp>
#include <vita/nn/checkpoint/state_dict.hpp>
#include <vita/nn/pretrain/evaluate.hpp>
#include <vita/nn/pretrain/interactive.hpp>
#include <vita/nn/pretrain/mask_loss.hpp>
#include <vita/nn/pretrain/pretrainer.hpp>
#include <vita/nn/pretrain/prompt_sampler.hpp>
#include <vita/nn/sam2/config.hpp>

#include "micro_vita.hpp"
#include "sam2_key_list.hpp"

namespace {

namespace vp = vita::nn::pretrain;
namespace s2p = vita::nn::sam2;
using Catch::Matchers::Contains;

/// N random blob masks (H, W): discs at random centres, radii 2 … 9, some cut by the border.
torch::Tensor blob_masks(std::int64_t n, std::int64_t h, std::int64_t w, std::uint64_t seed)
{
    auto gen = at::detail::createCPUGenerator(seed);
    const auto ys = torch::arange(h).view({1, h, 1}).to(torch::kFloat32);
    const auto xs = torch::arange(w).view({1, 1, w}).to(torch::kFloat32);
    const auto c = torch::rand({n, 2}, gen) * torch::tensor({static_cast<float>(w), static_cast<float>(h)});
    const auto r = torch::rand({n}, gen) * 7 + 2;
    const auto dx = xs - c.select(1, 0).view({n, 1, 1}), dy = ys - c.select(1, 1).view({n, 1, 1});
    return (dx * dx + dy * dy).le((r * r).view({n, 1, 1}));
}

/// The micro SAM2 at 64 x 64 (the micro trunk of the ViTA tests, D = 32).
vita::nn::sam2::Sam2ImageModel micro_sam2()
{
    return vita::nn::sam2::Sam2ImageModel(
        s2p::sam2_options_for_trunk(vita::test::micro_trunk(), vita::test::micro_d, 64).transformer(vita::test::micro_transformer()));
}

}  // namespace

TEST_CASE("prompt sampler: points lie inside their masks and cover them uniformly", "[nn][pretrain]")
{
    const auto masks = blob_masks(64, 24, 40, 3);
    REQUIRE(masks.flatten(1).any(1).all().item<bool>());
    auto gen = at::detail::createCPUGenerator(11);
    for (int round = 0; round < 5; ++round) {
        const auto xy = vp::sample_points_in(masks, gen);
        REQUIRE(xy.sizes() == torch::IntArrayRef({64, 2}));
        for (std::int64_t n = 0; n < 64; ++n) {
            const auto x = xy[n][0].item<std::int64_t>(), y = xy[n][1].item<std::int64_t>();
            REQUIRE(x >= 0);
            REQUIRE(x < 40);
            REQUIRE(y >= 0);
            REQUIRE(y < 24);
            CHECK(masks[n][y][x].item<bool>());
        }
    }
    // Uniform: over many draws from one 2-pixel mask, each pixel gets about half.
    auto two = torch::zeros({1, 4, 4}, torch::kBool);
    two[0][1][1] = true;
    two[0][2][3] = true;
    std::int64_t first = 0;
    for (int i = 0; i < 400; ++i)
        first += vp::sample_points_in(two, gen)[0][0].item<std::int64_t>() == 1;
    CHECK(first > 150);
    CHECK(first < 250);
    CHECK_THROWS_WITH(vp::sample_points_in(torch::zeros({2, 4, 4}), gen), Contains("empty mask"));
    CHECK_THROWS_AS(vp::sample_points_in(torch::zeros({4, 4}), gen), vita::shape_error);
}

TEST_CASE("prompt sampler: boxes bound their masks, with noise within SAM2's bounds and inside the image", "[nn][pretrain]")
{
    auto m = torch::zeros({1, 20, 30}, torch::kBool);
    m[0].slice(0, 4, 11).slice(1, 6, 25) = true;  // rows 4..10, columns 6..24
    const auto tight = vp::mask_boxes(m);
    CHECK(tight[0][0].item<float>() == 6);
    CHECK(tight[0][1].item<float>() == 4);
    CHECK(tight[0][2].item<float>() == 24);
    CHECK(tight[0][3].item<float>() == 10);

    const auto masks = blob_masks(50, 32, 32, 5);
    const auto boxes = vp::mask_boxes(masks);
    for (std::int64_t n = 0; n < 50; ++n) {
        const auto b = boxes[n];
        const auto inside = masks[n].slice(0, b[1].item<std::int64_t>(), b[3].item<std::int64_t>() + 1)
                                .slice(1, b[0].item<std::int64_t>(), b[2].item<std::int64_t>() + 1);
        CHECK(inside.sum().item<std::int64_t>() == masks[n].sum().item<std::int64_t>());  // the box holds the whole mask
        CHECK(masks[n].select(1, b[0].item<std::int64_t>()).any().item<bool>());         // and is tight on the left
    }
    auto gen = at::detail::createCPUGenerator(2);
    vp::box_prompt noisy{0.1, 1.5};
    for (int round = 0; round < 10; ++round) {
        const auto nb = noisy(masks, gen);
        const auto side = torch::stack({boxes.select(1, 2) - boxes.select(1, 0), boxes.select(1, 3) - boxes.select(1, 1)}, 1);
        const auto bound = (side * 0.1).clamp_max(1.5).repeat({1, 2});
        CHECK(((nb - boxes).abs() - bound).max().item<float>() <= 1e-5f);
        CHECK(nb.min().item<float>() >= 0);
        CHECK(nb.max().item<float>() <= 31);
    }
    CHECK(vp::box_prompt::for_image(128).noise_bound == Approx(2.5));
    CHECK_THROWS_WITH(vp::mask_boxes(torch::zeros({1, 3, 3})), Contains("empty mask"));
}

TEST_CASE("prompt sampler: corrective clicks fall in the error region, positive exactly on misses", "[nn][pretrain]")
{
    const auto truth = blob_masks(40, 24, 24, 7);
    const auto pred = blob_masks(40, 24, 24, 8);
    auto gen = at::detail::createCPUGenerator(4);
    for (int round = 0; round < 5; ++round) {
        const auto c = vp::sample_corrections(pred, truth, gen);
        REQUIRE(c.coords.sizes() == torch::IntArrayRef({40, 1, 2}));
        REQUIRE(c.labels.sizes() == torch::IntArrayRef({40, 1}));
        for (std::int64_t n = 0; n < 40; ++n) {
            const auto x = c.coords[n][0][0].item<std::int64_t>(), y = c.coords[n][0][1].item<std::int64_t>();
            REQUIRE(x >= 0);
            REQUIRE(x < 24);
            REQUIRE(y >= 0);
            REQUIRE(y < 24);
            const bool t = truth[n][y][x].item<bool>(), p = pred[n][y][x].item<bool>();
            CHECK(t != p);                                      // in FN ∪ FP
            CHECK(c.labels[n][0].item<std::int64_t>() == t);    // positive on a false negative
        }
    }
    // An exact prediction: a pixel anywhere, labelled by the truth.
    const auto same = vp::sample_corrections(truth, truth, gen);
    for (std::int64_t n = 0; n < 40; ++n) {
        const auto x = same.coords[n][0][0].item<std::int64_t>(), y = same.coords[n][0][1].item<std::int64_t>();
        CHECK(same.labels[n][0].item<std::int64_t>() == truth[n][y][x].item<bool>());
    }
    CHECK_THROWS_AS(vp::sample_corrections(pred.slice(1, 0, 10), truth, gen), vita::shape_error);
}

TEST_CASE("SAM2 mask loss: the formulas of SAM2's loss_fns, with the minimum over the multimask output", "[nn][pretrain]")
{
    torch::manual_seed(3);
    const std::int64_t n = 3, h = 16, w = 16;
    auto logits = (torch::randn({n, 3, h / 4, w / 4}) * 3).requires_grad_(true);
    auto iou = torch::rand({n, 3}).requires_grad_(true);
    auto obj = torch::randn({n, 1}).requires_grad_(true);
    const auto target = blob_masks(n, h, w, 9).to(torch::kFloat32);
    vp::MaskLoss loss;
    loss.iou_loss = vp::iou_regression::l1;  // SAM2's
    const auto t = loss({logits, iou, obj, {}}, target);

    // SAM2's formulas written out with plain torch operations.
    const auto up = vita::nn::vita_model::upsample_logits(logits.detach(), h, w);
    const auto y = target.unsqueeze(1).expand_as(up);
    const auto p = torch::sigmoid(up);
    const auto ce = torch::binary_cross_entropy_with_logits(up, y, {}, {}, at::Reduction::None);
    const auto p_t = p * y + (1 - p) * (1 - y);
    const auto alpha_t = 0.25 * y + 0.75 * (1 - y);
    const auto focal = (alpha_t * ce * (1 - p_t).pow(2)).flatten(2).mean(2);                       // (N, 3)
    const auto dice = 1 - (2 * (p * y).flatten(2).sum(2) + 1) / (p.flatten(2).sum(2) + y.flatten(2).sum(2) + 1);
    const auto combo = 20 * focal + dice;
    const auto best = combo.argmin(1);
    const auto pred = up.gt(0), truth = y.gt(0.5);
    const auto u = pred.logical_and(truth).flatten(2).sum(2).to(torch::kFloat32) /
                   pred.logical_or(truth).flatten(2).sum(2).to(torch::kFloat32).clamp_min(1);
    const auto l1 = (iou.detach() - u).abs().mean(1);
    const auto bce = torch::binary_cross_entropy_with_logits(obj.detach().view({n}), torch::ones({n}));
    const auto expected = combo.gather(1, best.view({n, 1})).mean() + l1.mean() + bce;
    CHECK(t.total.item<double>() == Approx(expected.item<double>()).epsilon(1e-5));
    CHECK(t.focal.item<double>() == Approx(focal.gather(1, best.view({n, 1})).mean().item<double>()).epsilon(1e-5));
    CHECK(torch::equal(t.best, best));

    // The gradient reaches the best mask of each prompt and no other.
    t.total.backward();
    const auto g = logits.grad().abs().flatten(2).sum(2);  // (N, 3)
    for (std::int64_t i = 0; i < n; ++i)
        for (std::int64_t k = 0; k < 3; ++k) {
            CAPTURE(i, k);
            if (k == best[i].item<std::int64_t>())
                CHECK(g[i][k].item<double>() > 0);
            else
                CHECK(g[i][k].item<double>() == 0);
        }
    // Every IoU prediction is supervised (supervise_all_iou), the object score too.
    CHECK(iou.grad().abs().min().item<double>() > 0);
    CHECK(obj.grad().abs().min().item<double>() > 0);

    vp::MaskLoss sam = loss;
    sam.iou_loss = vp::iou_regression::mse;
    sam.supervise_all_iou = false;
    const auto t2 = sam({logits.detach(), iou.detach(), obj.detach(), {}}, target);
    const auto mse_best = (iou.detach() - u).pow(2).gather(1, best.view({n, 1})).mean();
    CHECK(t2.iou.item<double>() == Approx(mse_best.item<double>()).epsilon(1e-5));

    // kl: u log(u / σ(z)) + (1 − u) log((1 − u) / (1 − σ(z))) on the IoU logits, written out.
    vp::MaskLoss kl = loss;
    kl.iou_loss = vp::iou_regression::kl;
    CHECK_THROWS_WITH(kl({logits.detach(), iou.detach(), obj.detach(), {}}, target), Contains("iou_logits"));
    auto z = (torch::randn({n, 3}) * 2).requires_grad_(true);
    const auto q = torch::sigmoid(z.detach());
    const auto expected_kl = (torch::xlogy(u, u) - u * q.log() + torch::xlogy(1 - u, 1 - u) - (1 - u) * (1 - q).log()).mean(1).mean();
    CHECK(kl({logits.detach(), iou.detach(), obj.detach(), z}, target).iou.item<double>() ==
          Approx(expected_kl.item<double>()).epsilon(1e-5));
    CHECK(kl({logits.detach(), iou.detach(), obj.detach(), torch::logit(u.clamp(1e-6, 1 - 1e-6))}, target).iou.item<double>() ==
          Approx(0.0).margin(1e-4));  // exact predictions cost nothing
    // Saturated far from the truth (σ(−120) = 0 in float): kl's gradient is σ(z) − u, L1's through the sigmoid vanishes.
    REQUIRE(u.max().item<double>() > 0);
    auto saturated = torch::full({n, 3}, -120.0).requires_grad_(true);
    kl({logits.detach(), torch::sigmoid(saturated), obj.detach(), saturated}, target).iou.backward();
    CHECK(torch::allclose(saturated.grad(), -u / (n * 3), 1e-5, 1e-7));
    auto saturated_l1 = torch::full({n, 3}, -120.0).requires_grad_(true);
    loss({logits.detach(), torch::sigmoid(saturated_l1), obj.detach(), {}}, target).iou.backward();
    CHECK(saturated_l1.grad().abs().max().item<double>() < 1e-30);
    CHECK_THROWS_AS(loss({logits.detach(), iou.detach().slice(1, 0, 2), obj.detach(), {}}, target), vita::shape_error);
}

TEST_CASE("interactive loop: 1 + corrections + mask-only predictions, losses summed, the encoder trained once",
          "[nn][pretrain]")
{
    torch::manual_seed(1);
    auto model = micro_sam2();
    model->train();
    const auto x = torch::randn({2, 3, 64, 64});
    const auto masks = blob_masks(4, 64, 64, 12).to(torch::kFloat32);
    const auto owner = torch::tensor({0, 0, 1, 1}, torch::kInt64);
    vp::InteractiveOptions o;
    o.corrections = 3;
    o.mask_only = 2;
    auto gen = at::detail::createCPUGenerator(5);
    const auto r = vp::interactive_loss(*model, model->encode_image(x), owner, masks, o, {}, gen);
    CHECK(r.iterations == 6);
    CHECK(r.sum.total.item<double>() > 0);
    CHECK(std::isfinite(r.sum.total.item<double>()));
    r.sum.total.backward();
    CHECK(model->image_encoder->trunk->patch_embed->proj->weight.grad().abs().sum().item<double>() > 0);
    CHECK(model->sam_prompt_encoder->mask_downscaling->named_parameters()[0].value().grad().defined());  // the fed-back mask prompt

    CHECK_THROWS_WITH(vp::interactive_loss(*model, model->encode_image(x), torch::tensor({0, 0, 1, 2}), masks, o, {}, gen),
                      Contains("owner"));

    // SAM2's clicks-only loop: a mask-only iteration would repeat the previous prediction, so it is refused.
    o.feed_back_mask = false;
    CHECK_THROWS_AS(vp::interactive_loss(*model, model->encode_image(x), owner, masks, o, {}, gen), vita::argument_error);
    CHECK_THROWS_WITH(vp::interactive_loss(*model, model->encode_image(x), owner, masks, o, {}, gen), Contains("mask_only"));
    o.mask_only = 0;
    CHECK(vp::interactive_loss(*model, model->encode_image(x), owner, masks, o, {}, gen).iterations == 4);
}

TEST_CASE("pretraining lowers the loss on a fixed batch and resumes bit for bit", "[nn][pretrain]")
{
    at::set_num_threads(1);
    const auto x = torch::randn({2, 3, 64, 64});
    const auto masks = blob_masks(6, 64, 64, 21).to(torch::kFloat32);
    const auto owner = torch::tensor({0, 0, 0, 1, 1, 1}, torch::kInt64);
    vita::train::train_options o;
    o.lr_encoder = 2e-3;
    o.lr_decoder = 2e-3;
    o.weight_decay = 0.01;
    o.grad_clip = 1.0;
    o.seed = 7;
    vp::InteractiveOptions io;
    io.corrections = 2;
    io.mask_only = 1;
    const auto make = [&] {
        torch::manual_seed(4);
        return vp::Sam2Pretrainer(micro_sam2(), o, /*total_steps=*/12, io);
    };
    auto a = make();
    std::vector<double> losses;
    for (int i = 0; i < 12; ++i)
        losses.push_back(a.step({x, masks, owner}).total);
    CHECK(losses.back() < 0.7 * losses.front());

    auto b = make();
    for (int i = 0; i < 5; ++i)
        b.step({x, masks, owner});
    const auto path = (std::filesystem::temp_directory_path() / "vita_pretrain_resume.pt").string();
    b.save(path);
    auto c = make();
    c.load(path);
    CHECK(c.steps_done() == 5);
    for (int i = 5; i < 12; ++i)
        CHECK(c.step({x, masks, owner}).total == losses[static_cast<std::size_t>(i)]);
    const auto wa = vita::nn::checkpoint::state_dict_of(*a.model()), wc = vita::nn::checkpoint::state_dict_of(*c.model());
    for (const auto& item : wa)
        REQUIRE(torch::equal(item.value(), *wc.find(item.key())));
    std::filesystem::remove(path);
    CHECK_THROWS_AS(c.load("/nonexistent/vita.pt"), vita::io_error);
}

TEST_CASE("prompted evaluation: the oracle is at least the predicted-IoU choice; a perfect mask scores 1", "[nn][pretrain]")
{
    torch::manual_seed(2);
    auto model = micro_sam2();
    const auto masks = blob_masks(5, 64, 64, 30);
    auto gen = at::detail::createCPUGenerator(1);
    const auto r = vp::prompted_iou(*model, torch::randn({1, 3, 64, 64}), masks, gen);
    for (const auto& v : {r.point, r.point_oracle, r.box, r.corrected}) {
        REQUIRE(v.sizes() == torch::IntArrayRef({5}));
        CHECK(v.min().item<float>() >= 0);
        CHECK(v.max().item<float>() <= 1);
    }
    CHECK((r.point_oracle - r.point).min().item<float>() >= 0);
    CHECK(vp::mask_iou(masks, masks).min().item<float>() == 1);
    CHECK(model->is_training());  // restored
}

TEST_CASE("video-only tensors complete the official SAM2.1 B+ state dict key for key", "[nn][pretrain][sam2]")
{
    const auto expected = vita::test::read_sam2_key_list("bplus_video_keys.txt");
    REQUIRE(expected.size() == 160);
    torch::manual_seed(0);
    const auto video = vita::nn::checkpoint::sam2_video_tensors({});
    std::map<std::string, std::vector<std::int64_t>> actual;
    for (const auto& item : video)
        actual[item.key()] = item.value().sizes().vec();
    CHECK(actual == expected);
    // Initialised as SAM2 does: layer norms at (1, 0), the CXBlock layer scale at 1e-6.
    CHECK(video.find("memory_attention.norm.weight")->eq(1).all().item<bool>());
    CHECK(video.find("memory_encoder.fuser.layers.0.gamma")->eq(1e-6f).all().item<bool>());
    CHECK(video.find("maskmem_tpos_enc")->std().item<double>() == Approx(0.02).epsilon(0.3));
    // SAM2 v1 lacks no_obj_embed_spatial and obj_ptr_tpos_proj.
    const auto v1 = vita::nn::checkpoint::sam2_video_tensors(vita::nn::checkpoint::sam2_video_parts{}.sam2_1(false));
    CHECK(v1.size() == 157);
    CHECK_THROWS_AS(vita::nn::checkpoint::sam2_video_tensors(vita::nn::checkpoint::sam2_video_parts{}.mask_total_stride(12)),
                    vita::argument_error);
}
