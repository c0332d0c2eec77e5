// Parameter counts and state-dict names of the SAM2 modules for the four official sizes.
#include <catch2/catch.hpp>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <torch/torch.h>

#include <vita/nn/sam2/config.hpp>
#include <vita/nn/sam2/sam2_image_model.hpp>

#include "sam2_key_list.hpp"

namespace {

std::int64_t count_parameters(const torch::nn::Module& m)
{
    std::int64_t n = 0;
    for (const auto& p : m.parameters())
        n += p.numel();
    return n;
}

struct expected_counts
{
    vita::nn::sam2::model_size size;
    std::int64_t trunk, neck, mask_decoder, prompt_encoder;
};

}  // namespace

TEST_CASE("SAM2 components have the official parameter counts for every size", "[nn][sam2]")
{
    using vita::nn::sam2::model_size;
    // Counted from the official modules (buffers excluded); see docs/nn/sam2.md.
    const auto e = GENERATE(expected_counts{model_size::tiny, 26'849'472, 369'664, 4'215'109, 6'220},
                            expected_counts{model_size::small, 33'947'328, 369'664, 4'215'109, 6'220},
                            expected_counts{model_size::base_plus, 68'675'712, 431'104, 4'215'109, 6'220},
                            expected_counts{model_size::large, 212'149'296, 553'984, 4'215'109, 6'220});
    for (auto version : {vita::nn::sam2::model_version::sam2, vita::nn::sam2::model_version::sam2_1}) {
        CAPTURE(vita::nn::sam2::to_string(e.size), static_cast<int>(version));
        const vita::nn::sam2::Sam2ImageModel model(vita::nn::sam2::sam2_options(e.size, version));
        CHECK(count_parameters(*model->image_encoder->trunk) == e.trunk);
        CHECK(count_parameters(*model->image_encoder->neck) == e.neck);
        CHECK(count_parameters(*model->sam_mask_decoder) == e.mask_decoder);
        CHECK(count_parameters(*model->sam_prompt_encoder) == e.prompt_encoder);
        CHECK(model->no_mem_embed.numel() == 256);
    }
}

TEST_CASE("SAM2 image model registers exactly the official image-path state-dict keys", "[nn][sam2]")
{
    // Every key of the reference b+ state dict tagged IMG, IMG*, DEC or PE (all but the video-only
    // ones), with its shape; the list is kept in tests/data/sam2/bplus_image_keys.txt.
    const auto expected = vita::test::read_sam2_key_list("bplus_image_keys.txt");
    REQUIRE(expected.size() == 455);

    const vita::nn::sam2::Sam2ImageModel model(vita::nn::sam2::base_plus());
    std::map<std::string, std::vector<std::int64_t>> actual;
    for (const auto& item : model->named_parameters())
        actual[item.key()] = item.value().sizes().vec();
    for (const auto& item : model->named_buffers())
        actual[item.key()] = item.value().sizes().vec();
    for (const auto& [k, shape] : expected) {
        CAPTURE(k);
        REQUIRE(actual.count(k) == 1);
        CHECK(actual.at(k) == shape);
    }
    for (const auto& [k, shape] : actual) {
        CAPTURE(k);
        CHECK(expected.count(k) == 1);
    }
}

TEST_CASE("Hiera derives the official per-block schedule", "[nn][sam2]")
{
    // b+ (notes §1.3): q-pool at the first block of stages 2..4, windows lag one block, global 12/16/20.
    const auto specs = vita::nn::sam2::hiera_block_specs(vita::nn::sam2::hiera_options(vita::nn::sam2::model_size::base_plus));
    REQUIRE(specs.size() == 24);
    const std::int64_t windows[24] = {8, 8, 8, 4, 4, 4, 14, 14, 14, 14, 14, 14, 0, 14, 14, 14, 0, 14, 14, 14, 0, 14, 7, 7};
    for (std::size_t i = 0; i < specs.size(); ++i) {
        CAPTURE(i);
        CHECK(specs[i].window_size == windows[i]);
        CHECK(specs[i].q_pool == (i == 2 || i == 5 || i == 21));
    }
    CHECK(specs[2].dim == 112);
    CHECK(specs[2].dim_out == 224);
    CHECK(specs[2].num_heads == 4);
    CHECK(specs[23].dim_out == 896);
    CHECK(specs[23].num_heads == 16);
}

TEST_CASE("SAM2 size names and trunk shapes are recognised", "[nn][sam2]")
{
    using vita::nn::sam2::model_size;
    CHECK(vita::nn::sam2::parse_model_size("b+") == model_size::base_plus);
    CHECK(vita::nn::sam2::parse_model_size("tiny") == model_size::tiny);
    CHECK_FALSE(vita::nn::sam2::parse_model_size("huge").has_value());
    CHECK(vita::nn::sam2::model_size_from_trunk(96, 12) == model_size::tiny);
    CHECK(vita::nn::sam2::model_size_from_trunk(96, 16) == model_size::small);
    CHECK(vita::nn::sam2::model_size_from_trunk(112, 24) == model_size::base_plus);
    CHECK(vita::nn::sam2::model_size_from_trunk(144, 48) == model_size::large);
    CHECK_FALSE(vita::nn::sam2::model_size_from_trunk(64, 12).has_value());
}
