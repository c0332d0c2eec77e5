// Loading state dicts into modules: strict matching, errors by name, the SAM2 skip rule and
// vita's own model files.
#include <catch2/catch.hpp>

#include <torch/torch.h>

#include <vita/nn/checkpoint/model_file.hpp>
#include <vita/nn/checkpoint/sam2_video_only.hpp>

#include "support/errors.hpp"
#include "test_checkpoint_support.hpp"

namespace ck = vita::nn::checkpoint;
using Catch::Matchers::Contains;
using vita::test::checkpoint::fixture_dirs;
using vita::test::checkpoint::scratch_dir;

namespace vita::test::checkpoint {

/// The module of tests/data/checkpoint/module.pt: Linear(3, 2) then BatchNorm1d(2).
inline torch::nn::Sequential linear_bn()
{
    return torch::nn::Sequential(torch::nn::Linear(3, 2), torch::nn::BatchNorm1d(2));
}

}  // namespace vita::test::checkpoint

using vita::test::checkpoint::linear_bn;

TEST_CASE("a state dict written by PyTorch loads strictly into the same LibTorch module, buffers included",
          "[nn][checkpoint]")
{
    for (const auto& dir : fixture_dirs())
        DYNAMIC_SECTION("fixtures in " << dir)
        {
            auto net = linear_bn();
            const auto result = ck::load_model(*net, dir + "/module.pt");
            CHECK(result.loaded.size() == 7);
            CHECK(result.missing.empty());
            CHECK(result.unexpected.empty());
            // The fixture holds arange(numel) + 10 * (index of the tensor in the state dict).
            const auto sd = ck::state_dict_of(*net);
            const std::vector<std::string> keys{"0.weight",      "0.bias",        "1.weight",
                                                "1.bias",        "1.running_mean", "1.running_var",
                                                "1.num_batches_tracked"};
            CHECK(sd.keys() == keys);
            CHECK(torch::equal(sd["0.weight"], torch::arange(6, torch::kFloat).reshape({2, 3})));
            CHECK(torch::equal(sd["1.running_var"], torch::tensor({50.0f, 51.0f})));
            CHECK(sd["1.num_batches_tracked"].item<std::int64_t>() == 60);
            CHECK(sd["0.weight"].requires_grad());  // still a parameter after the copy
        }
}

TEST_CASE("vita's own model files round-trip a module strictly", "[nn][checkpoint]")
{
    scratch_dir dir;
    torch::manual_seed(3);
    auto a = linear_bn();
    auto b = linear_bn();
    a->ptr(1)->as<torch::nn::BatchNorm1d>()->running_mean.fill_(0.25);
    ck::save_model(*a, dir.file("net.pt"));
    ck::load_model(*b, dir.file("net.pt"));
    const auto sa = ck::state_dict_of(*a);
    const auto sb = ck::state_dict_of(*b);
    for (const auto& item : sa)
        CHECK(torch::equal(item.value(), sb[item.key()]));
}

TEST_CASE("vita's model files load in Python with torch.load(weights_only=True)", "[nn][checkpoint]")
{
    if (!vita::test::checkpoint::python_has_torch()) {
        WARN("/usr/bin/python3 with torch not found: skipped");
        return;
    }
    scratch_dir dir;
    auto net = linear_bn();
    {
        torch::NoGradGuard no_grad;
        std::int64_t i = 0;
        for (auto& item : ck::state_dict_of(*net))
            item.value().copy_(torch::arange(item.value().numel()).reshape(item.value().sizes()) + 10 * i++);
    }
    ck::save_model(*net, dir.file("net.pt"));
    // The same values as make_fixtures.py writes for module.pt.
    const std::string check = R"(import sys, torch
top = torch.load(sys.argv[1], weights_only=True)
assert list(top) == ["model"], list(top)
sd = top["model"]
net = torch.nn.Sequential(torch.nn.Linear(3, 2), torch.nn.BatchNorm1d(2))
assert list(sd) == list(net.state_dict()), list(sd)
for i, (k, t) in enumerate(net.state_dict().items()):
    expected = torch.arange(t.numel()).reshape(t.shape) + 10 * i
    assert sd[k].dtype == t.dtype and torch.equal(sd[k], expected.to(t.dtype)), k
net.load_state_dict(sd)
)";
    vita::test::checkpoint::write_bytes(dir.file("check.py"), check);
    const auto command = std::string(vita::test::checkpoint::python()) + " " + dir.file("check.py") + " " +
                         dir.file("net.pt");
    CHECK(std::system(command.c_str()) == 0);
}

TEST_CASE("mis-shaped, missing and unexpected keys are reported by name, and nothing is copied",
          "[nn][checkpoint]")
{
    auto net = linear_bn();
    const auto before = net->ptr(0)->as<torch::nn::Linear>()->weight.clone();
    const auto untouched = [&] { return torch::equal(net->ptr(0)->as<torch::nn::Linear>()->weight, before); };
    auto tensors = ck::state_dict_of(*linear_bn());

    SECTION("a tensor of another shape is a shape_error naming the key and both shapes, even when not strict")
    {
        tensors["0.weight"] = torch::zeros({4, 3});
        for (bool strict : {true, false})
            CHECK_THROWS_MATCHES(
                ck::load_state_dict(*net, tensors, {strict, {}}, "checkpoint 'x.pt'"), vita::shape_error,
                Catch::Matchers::Message("vita: checkpoint 'x.pt' does not fit the module; 1 tensors differ in "
                                         "shape, first '0.weight' is (4, 3) in the file but (2, 3) in the module "
                                         "(a checkpoint of another model size?)"));
        CHECK(untouched());
    }
    SECTION("a missing key is an io_error when strict, and reported otherwise")
    {
        auto fewer = ck::state_dict{};
        for (const auto& item : tensors)
            if (item.key() != "1.running_var")
                fewer.insert(item.key(), item.value());
        CHECK_THROWS_MATCHES(ck::load_state_dict(*net, fewer), vita::io_error,
                             Catch::Matchers::Message("vita: the state dict does not fit the module; 1 module "
                                                      "tensors are missing: '1.running_var'"));
        CHECK(vita::test::throws_exactly<vita::missing_key_error>([&] { ck::load_state_dict(*net, fewer); }));
        CHECK(untouched());
        const auto result = ck::load_state_dict(*net, fewer, {/*strict=*/false, {}});
        CHECK(result.missing == std::vector<std::string>(1, "1.running_var"));
        CHECK(result.loaded.size() == 6);
    }
    SECTION("unexpected keys are listed, five at most")
    {
        for (int i = 0; i < 7; ++i)
            tensors.insert("extra." + std::to_string(i), torch::zeros({1}));
        CHECK_THROWS_WITH(ck::load_state_dict(*net, tensors),
                          Contains("7 tensors are unexpected: 'extra.0', 'extra.1', 'extra.2', 'extra.3', "
                                   "'extra.4', ... (2 more)"));
        CHECK(untouched());
        const auto result = ck::load_state_dict(*net, tensors, {false, {}});
        CHECK(result.unexpected.size() == 7);
    }
}

TEST_CASE("values are converted to the module's dtype", "[nn][checkpoint]")
{
    auto net = linear_bn();
    auto tensors = ck::state_dict_of(*linear_bn());
    tensors["0.bias"] = torch::tensor({0.5, -1.5}).to(torch::kHalf);
    ck::load_state_dict(*net, tensors);
    const auto& bias = net->ptr(0)->as<torch::nn::Linear>()->bias;
    CHECK(bias.scalar_type() == torch::kFloat);
    CHECK(torch::equal(bias, torch::tensor({0.5f, -1.5f})));
}

TEST_CASE("the SAM2 skip rule drops exactly the video-only tensors of the official checkpoints", "[nn][checkpoint]")
{
    const ck::sam2_video_only video;
    // One key of each video-only group of sam2.1_hiera_base_plus.pt (SAM2Base.state_dict()).
    for (const char* key :
         {"maskmem_tpos_enc", "no_mem_pos_enc", "no_obj_ptr", "no_obj_embed_spatial", "mask_downsample.weight",
          "memory_attention.layers.0.self_attn.q_proj.weight", "memory_encoder.mask_downsampler.encoder.0.weight",
          "memory_encoder.out_proj.bias", "obj_ptr_proj.layers.2.weight", "obj_ptr_tpos_proj.bias"})
        CHECK(video(key));
    for (const char* key : {"no_mem_embed", "image_encoder.trunk.pos_embed", "image_encoder.neck.convs.0.conv.weight",
                            "sam_mask_decoder.conv_s0.weight", "sam_mask_decoder.obj_score_token",
                            "sam_prompt_encoder.pe_layer.positional_encoding_gaussian_matrix",
                            "memory_attention_extra", "no_obj_ptrs"})
        CHECK_FALSE(video(key));

    // With the rule, a file with video tensors loads strictly into an image-only module.
    auto net = linear_bn();
    auto tensors = ck::state_dict_of(*linear_bn());
    tensors.insert("memory_attention.layers.0.norm1.weight", torch::ones({256}));
    tensors.insert("no_obj_ptr", torch::ones({1, 256}));
    CHECK_THROWS_WITH(ck::load_state_dict(*net, tensors), Contains("2 tensors are unexpected"));
    const auto result = ck::load_state_dict(*net, tensors, {true, ck::sam2_video_only{}});
    const std::vector<std::string> skipped{"memory_attention.layers.0.norm1.weight", "no_obj_ptr"};
    CHECK(result.skipped == skipped);
    CHECK(result.loaded.size() == 7);
}
