// Training (vita/nn/training/): AdamW against LibTorch's, the component-wise parameter groups, a
// step of every preset lowering the loss on a fixed batch, frozen parameters, divergence stops,
// and checkpoints that resume a run bit for bit.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include <torch/torch.h>

#include <vita/core/error.hpp>
#include <vita/nn/training/adamw.hpp>
#include <vita/nn/training/checkpoint.hpp>
#include <vita/nn/training/parameter_groups.hpp>
#include <vita/nn/training/trainer.hpp>
#include <vita/nn/vita_model/checkpoint.hpp>
#include <vita/train/options.hpp>

#include "micro_vita.hpp"

namespace vt = vita::nn::training;
using Catch::Matchers::Contains;

namespace {

/// A fixed batch of `b` images at the micro model's 64 x 64 with targets.
vt::VitaBatch fixed_batch(std::int64_t b, std::uint64_t seed)
{
    torch::manual_seed(seed);
    vt::VitaBatch batch;
    batch.image = torch::randn({b, 3, 64, 64});
    batch.targets = vita::test::random_targets(b, 64);
    // Targets a small model can fit: the left half traversable, slope rising and elevation falling
    // down the image; the random ignore band and depth holes stay.
    const auto column = torch::arange(64).view({1, 1, 64}).expand({b, 64, 64});
    const auto row = torch::linspace(0, 1, 64).view({1, 64, 1}).expand({b, 64, 64});
    batch.targets.label = torch::where(batch.targets.label == 255, batch.targets.label, (column < 32).to(torch::kFloat32));
    batch.targets.slope = row.clone();
    batch.targets.elev = 1 - row;
    return batch;
}

/// Training options for a few fast steps: one rate for every group, no warm-up.
vita::train::train_options fast_options(double lr = 1e-3)
{
    vita::train::train_options o;
    o.epochs = 1;
    o.batch_size = 2;
    o.lr_encoder = o.lr_decoder = o.lr_geometric = lr;
    o.grad_clip = 1.0;
    return o;
}

bool same_weights(const torch::nn::Module& a, const torch::nn::Module& b)
{
    const auto pa = a.named_parameters(), pb = b.named_parameters();
    for (const auto& p : pa)
        if (!torch::equal(p.value(), pb[p.key()]))
            return false;
    return true;
}

}  // namespace

TEST_CASE("AdamW equals torch::optim::AdamW step for step, with weight decay and two learning rates", "[nn][training]")
{
    torch::manual_seed(1);
    torch::nn::Linear a(6, 4), b(6, 4);
    {
        torch::NoGradGuard g;
        b->weight.copy_(a->weight);
        b->bias.copy_(a->bias);
    }
    vt::AdamW mine({{"w", 2e-2, 0.1, {"weight"}, {a->weight}}, {"b", 5e-3, 0.0, {"bias"}, {a->bias}}}, {0.8, 0.95, 1e-7});
    std::vector<torch::optim::OptimizerParamGroup> groups;
    groups.emplace_back(std::vector<torch::Tensor>{b->weight},
                        std::make_unique<torch::optim::AdamWOptions>(torch::optim::AdamWOptions(2e-2).betas({0.8, 0.95}).eps(1e-7).weight_decay(0.1)));
    groups.emplace_back(std::vector<torch::Tensor>{b->bias},
                        std::make_unique<torch::optim::AdamWOptions>(torch::optim::AdamWOptions(5e-3).betas({0.8, 0.95}).eps(1e-7).weight_decay(0.0)));
    torch::optim::AdamW reference(std::move(groups), torch::optim::AdamWOptions(1.0));
    const auto x = torch::randn({5, 6}), y = torch::randn({5, 4});
    for (int step = 0; step < 5; ++step) {
        mine.zero_grad();
        reference.zero_grad();
        (a(x) - y).pow(3).abs().mean().backward();
        (b(x) - y).pow(3).abs().mean().backward();
        mine.step();
        reference.step();
        CHECK(torch::allclose(a->weight, b->weight, 1e-6, 1e-7));
        CHECK(torch::allclose(a->bias, b->bias, 1e-6, 1e-7));
    }
    CHECK(mine.state()[0].second.step == 5);
}

TEST_CASE("parameter groups: each trainable parameter once, at its component's rate, no decay on vectors",
          "[nn][training]")
{
    auto o = fast_options();
    o.lr_encoder = 1e-5;
    o.lr_decoder = 5e-6;
    o.lr_geometric = 5e-4;
    o.weight_decay = 0.1;
    vita::nn::vita_model::VitaModel model(vita::test::micro());
    const auto groups = vt::parameter_groups(*model, o);
    std::set<std::string> seen;
    for (const auto& g : groups) {
        for (std::size_t i = 0; i < g.names.size(); ++i) {
            const auto& name = g.names[i];
            CHECK(seen.insert(name).second);
            const auto c = vt::component_of(name);
            const double lr = c == vt::component::encoder ? 1e-5 : c == vt::component::decoder ? 5e-6 : 5e-4;
            CHECK(g.lr == lr);
            CHECK(g.weight_decay == (g.params[i].dim() <= 1 ? 0.0 : 0.1));
        }
    }
    CHECK(seen.size() == model->parameters().size());
    CHECK(vt::component_of("image_encoder.trunk.blocks.0.attn.qkv.weight") == vt::component::encoder);
    CHECK(vt::component_of("transformer.layers.0.mlp.layers.0.weight") == vt::component::decoder);
    CHECK(vt::component_of("semantic_mlps.2.layers.0.weight") == vt::component::decoder);
    CHECK(vt::component_of("geometric_mlps.1.layers.0.weight") == vt::component::geometric);
    CHECK(vt::component_of("depth_head.out.weight") == vt::component::geometric);
    CHECK_THROWS_WITH(vt::component_of("mystery.weight"), Contains("'mystery.weight'"));

    vita::nn::vita_model::VitaModel frozen(vita::test::micro().freeze_encoder(true));
    for (const auto& g : vt::parameter_groups(*frozen, o))
        for (const auto& name : g.names)
            CHECK(name.rfind("image_encoder.", 0) != 0);  // no_mem_embed stays trainable
}

TEST_CASE("a training step of every preset lowers its loss on a fixed batch", "[nn][training]")
{
    at::set_num_threads(1);
    for (const char* name : {"a1-genie", "a2-su", "a3-gd", "a4-su-gd", "a5-vita"}) {
        DYNAMIC_SECTION(name)
        {
            torch::manual_seed(3);
            const auto config = vita::test::micro_config(name);
            vt::Trainer trainer(vita::nn::vita_model::VitaModel(config.model), config, fast_options(5e-3), 100);
            const auto batch = fixed_batch(2, 5);
            const double first = trainer.step({batch}).total;
            double last = first;
            for (int i = 0; i < 24; ++i)
                last = trainer.step({batch}).total;
            INFO("loss " << first << " -> " << last);
            CHECK(last < 0.7 * first);
            CHECK(trainer.progress().step == 25);
        }
    }
}

TEST_CASE("a frozen encoder stays unchanged while the heads train", "[nn][training]")
{
    at::set_num_threads(1);
    torch::manual_seed(4);
    auto config = vita::test::micro_config("a5-vita");
    config.model.freeze_encoder(true);
    vt::Trainer trainer(vita::nn::vita_model::VitaModel(config.model), config, fast_options(), 10);
    const auto before = trainer.model()->image_encoder->parameters()[0].clone();
    const auto head_before = trainer.model()->semantic_tokens->weight.clone();
    const auto batch = fixed_batch(2, 6);
    trainer.step({batch});
    trainer.step({batch});
    for (const auto& p : trainer.model()->image_encoder->parameters())
        CHECK_FALSE(p.grad().defined());
    CHECK(torch::equal(trainer.model()->image_encoder->parameters()[0], before));
    CHECK_FALSE(torch::equal(trainer.model()->semantic_tokens->weight, head_before));
}

TEST_CASE("aMCL's temperature anneals by epoch as the options say, and the step uses it", "[nn][training]")
{
    at::set_num_threads(1);
    torch::manual_seed(6);
    auto config = vita::test::micro_config("a2-su");
    config.loss.strategy = vita::nn::vita_model::semantic_strategy::amcl;
    config.loss.amcl_temperature = 2.0;
    auto o = fast_options();
    o.epochs = 6;
    o.amcl_temperature_decay = 0.5;
    o.amcl_temperature_floor = 0.1;
    vt::Trainer trainer(vita::nn::vita_model::VitaModel(config.model), config, o, 10);
    // T(e) = max(floor, T0 · decay^e)
    CHECK(trainer.loss_of_epoch(0).amcl_temperature == 2.0);
    CHECK(trainer.loss_of_epoch(3).amcl_temperature == Approx(0.25));
    CHECK(trainer.loss_of_epoch(5).amcl_temperature == Approx(0.1));  // 0.0625 floored
    CHECK(trainer.config().loss.amcl_temperature == 2.0);             // the configuration keeps T0

    for (int e = 0; e < 3; ++e)
        trainer.end_epoch();
    const auto batch = fixed_batch(2, 8);
    trainer.model()->train();
    const auto out = trainer.model()->forward(batch.image);
    auto at_epoch_3 = config.loss;
    at_epoch_3.amcl_temperature = 0.25;
    const double expected = at_epoch_3(out, batch.targets).total.item<double>();
    const double unannealed = config.loss(out, batch.targets).total.item<double>();
    REQUIRE(std::abs(expected - unannealed) > 1e-4);  // the temperature matters on this batch
    CHECK(trainer.step({batch}).total == Approx(expected).epsilon(1e-5));

    // Other strategies ignore the schedule.
    auto pdt = vita::test::micro_config("a2-su");
    vt::Trainer plain(vita::nn::vita_model::VitaModel(pdt.model), pdt, o, 10);
    CHECK(plain.loss_of_epoch(4).amcl_temperature == pdt.loss.amcl_temperature);
}

TEST_CASE("accumulating two half batches gives the gradient of the whole batch", "[nn][training]")
{
    at::set_num_threads(1);
    auto config = vita::test::micro_config("a2-su");
    auto o = fast_options();
    o.grad_clip = 0;
    torch::manual_seed(7);
    vita::nn::vita_model::VitaModel m1(config.model), m2(config.model);
    vita::test::copy_weights(*m1, *m2);
    vt::Trainer whole(m1, config, o, 10);
    o.accumulate = 2;
    vt::Trainer halves(m2, config, o, 10);
    const auto batch = fixed_batch(2, 8);
    const auto part = [&](std::int64_t from, std::int64_t to) {
        vt::VitaBatch b;
        b.image = batch.image.slice(0, from, to);
        b.targets.label = batch.targets.label.slice(0, from, to);
        return b;
    };
    const auto r1 = whole.step({part(0, 2)});
    const auto r2 = halves.step({part(0, 1), part(1, 2)});
    CHECK(r2.grad_norm == Approx(r1.grad_norm).epsilon(1e-4));
    CHECK(r2.total == Approx(r1.total).epsilon(1e-5));
}

TEST_CASE("a diverging loss stops the step with the step and the term named, the weights untouched",
          "[nn][training]")
{
    torch::manual_seed(9);
    const auto config = vita::test::micro_config("a5-vita");
    vt::Trainer trainer(vita::nn::vita_model::VitaModel(config.model), config, fast_options(), 10);
    auto batch = fixed_batch(1, 10);
    trainer.step({batch});
    const auto before = trainer.model()->prompt_tokens->weight.clone();
    batch.image[0][0][0][0] = std::numeric_limits<float>::quiet_NaN();
    CHECK_THROWS_AS(trainer.step({batch}), vita::numeric_error);
    try {
        trainer.step({batch});
    } catch (const vita::numeric_error& e) {
        CHECK_THAT(e.what(), Contains("training step 2") && Contains("not finite"));
    }
    CHECK(torch::equal(trainer.model()->prompt_tokens->weight, before));
    CHECK(trainer.progress().step == 1);
}

TEST_CASE("a checkpoint resumes a run bit for bit and is a ViTA model file", "[nn][training]")
{
    at::set_num_threads(1);
    const auto dir = std::filesystem::temp_directory_path() / "vita_test_training";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    const auto path = (dir / "last.pt").string();
    const auto config = vita::test::micro_config("a5-vita");
    auto o = fast_options();
    o.epochs = 2;
    o.warmup_steps = 1;
    std::vector<vt::VitaBatch> batches;
    for (int i = 0; i < 6; ++i)
        batches.push_back(fixed_batch(1, 20 + static_cast<std::uint64_t>(i)));

    torch::manual_seed(11);
    vita::nn::vita_model::VitaModel init(config.model);
    vita::nn::vita_model::VitaModel m1(config.model), m2(config.model), m3(config.model);
    vita::test::copy_weights(*init, *m1);
    vita::test::copy_weights(*init, *m2);
    vt::Trainer straight(m1, config, o, 3);
    for (int i = 0; i < 6; ++i) {
        straight.step({batches[static_cast<std::size_t>(i)]});
        if (i == 2)
            straight.end_epoch();
    }

    vt::Trainer interrupted(m2, config, o, 3);
    for (int i = 0; i < 4; ++i) {
        interrupted.step({batches[static_cast<std::size_t>(i)]});
        if (i == 2)
            interrupted.end_epoch();
    }
    vt::save_training_checkpoint(path, interrupted);
    CHECK_FALSE(std::filesystem::exists(path + ".tmp"));

    vt::Trainer resumed(m3, config, vt::read_training_options(path), 3);
    vt::load_training_checkpoint(path, resumed);
    CHECK(resumed.progress().step == 4);
    CHECK(resumed.progress().epoch == 1);
    CHECK(resumed.progress().batch_in_epoch == 1);
    for (int i = 4; i < 6; ++i)
        resumed.step({batches[static_cast<std::size_t>(i)]});
    CHECK(same_weights(*straight.model(), *resumed.model()));

    auto [read_config, loaded] = vita::nn::vita_model::load_vita_model(path);
    CHECK(read_config.name == config.name);
    CHECK(vita::nn::vita_model::to_key_values(read_config) == vita::nn::vita_model::to_key_values(config));
    CHECK_THROWS_WITH(vt::read_training_options(dir.string() + "/missing.pt"), Contains("missing.pt"));
    vita::nn::vita_model::save_vita_model((dir / "plain.pt").string(), config, *m1);
    CHECK_THROWS_WITH(vt::read_training_options((dir / "plain.pt").string()), Contains("not a training checkpoint"));
    std::filesystem::remove_all(dir);
}
