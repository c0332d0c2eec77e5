// Checkpoints of the SAM2 image model: its own files round-trip strictly, official-style files
// with video-only tensors load through the skip rule, and a checkpoint of another size is named.
#include <catch2/catch.hpp>

#include <torch/torch.h>

#include <vita/nn/checkpoint/model_file.hpp>
#include <vita/nn/checkpoint/sam2_video_only.hpp>
#include <vita/nn/sam2/sam2_image_model.hpp>

#include "test_checkpoint_support.hpp"

namespace ck = vita::nn::checkpoint;
namespace sam2 = vita::nn::sam2;
using Catch::Matchers::Contains;
using vita::test::checkpoint::scratch_dir;

namespace vita::test::checkpoint {

/// A SAM2 image model small enough for a unit test: a 4-stage trunk of width `embed_dim` with 5
/// blocks (the last global), decoder width 32, 64 x 64 input.
inline sam2::Sam2ImageModelOptions tiny_sam2(std::int64_t embed_dim = 8)
{
    const auto trunk = sam2::HieraOptions()
                           .embed_dim(embed_dim)
                           .num_heads(1)
                           .stages({1, 1, 1, 2})
                           .global_att_blocks({4})
                           .window_spec({4, 2, 2, 1})
                           .window_pos_embed_bkg_spatial_size({4, 4});
    const std::int64_t d = 32;
    const auto c = embed_dim;
    return sam2::Sam2ImageModelOptions(trunk, sam2::FpnNeckOptions(d, {8 * c, 4 * c, 2 * c, c}).position_encoding(d))
        .transformer(sam2::TwoWayTransformerOptions{}.embedding_dim(d).num_heads(2).mlp_dim(64))
        .mask_decoder(sam2::MaskDecoderOptions(d).iou_head_hidden_dim(32))
        .image_size(64);
}

/// Every parameter and buffer of `a` equals that of `b`.
inline bool same_tensors(const torch::nn::Module& a, const torch::nn::Module& b)
{
    const auto ta = ck::state_dict_of(a);
    const auto tb = ck::state_dict_of(b);
    if (ta.keys() != tb.keys())
        return false;
    for (const auto& item : ta)
        if (!torch::equal(item.value(), tb[item.key()]))
            return false;
    return true;
}

}  // namespace vita::test::checkpoint

using vita::test::checkpoint::same_tensors;
using vita::test::checkpoint::tiny_sam2;

TEST_CASE("a SAM2 image model saved with vita loads strictly into a fresh one", "[nn][checkpoint][sam2]")
{
    scratch_dir dir;
    torch::manual_seed(1);
    sam2::Sam2ImageModel a(tiny_sam2());
    {
        torch::NoGradGuard no_grad;
        a->no_mem_embed.normal_();  // zeros at construction: give it values to compare
    }
    sam2::Sam2ImageModel b(tiny_sam2());
    REQUIRE_FALSE(same_tensors(*a, *b));
    ck::save_model(*a, dir.file("sam2.pt"));
    const auto result = ck::load_model(*b, dir.file("sam2.pt"));
    CHECK(result.missing.empty());
    CHECK(result.unexpected.empty());
    CHECK(same_tensors(*a, *b));

    // The file carries the official names, the prompt encoder's random-Fourier buffer included.
    const auto file = ck::load_checkpoint(dir.file("sam2.pt"));
    for (const char* key : {"no_mem_embed", "image_encoder.trunk.pos_embed", "image_encoder.trunk.blocks.1.proj.weight",
                            "image_encoder.neck.convs.0.conv.weight", "sam_mask_decoder.conv_s0.weight",
                            "sam_prompt_encoder.pe_layer.positional_encoding_gaussian_matrix"})
        CHECK(file.contains(key));
}

TEST_CASE("an official-style SAM2 checkpoint with video-only tensors loads into the image model through the skip rule",
          "[nn][checkpoint][sam2]")
{
    scratch_dir dir;
    sam2::Sam2ImageModel a(tiny_sam2());
    auto tensors = ck::state_dict_of(*a);
    tensors.insert("maskmem_tpos_enc", torch::zeros({7, 1, 1, 64}));
    tensors.insert("memory_attention.layers.0.self_attn.q_proj.weight", torch::zeros({32, 32}));
    tensors.insert("memory_encoder.out_proj.weight", torch::zeros({64, 32, 1, 1}));
    tensors.insert("obj_ptr_proj.layers.0.weight", torch::zeros({32, 32}));
    tensors.insert("no_obj_embed_spatial", torch::zeros({1, 64}));
    ck::save_checkpoint(dir.file("official.pt"), tensors);

    sam2::Sam2ImageModel b(tiny_sam2());
    CHECK_THROWS_WITH(ck::load_model(*b, dir.file("official.pt")),
                      Contains("5 tensors are unexpected: 'maskmem_tpos_enc', "
                               "'memory_attention.layers.0.self_attn.q_proj.weight'"));
    const auto result = ck::load_model(*b, dir.file("official.pt"), {true, ck::sam2_video_only{}});
    CHECK(result.skipped.size() == 5);
    CHECK(same_tensors(*a, *b));
}

TEST_CASE("a SAM2 checkpoint of another size is a shape_error naming the file, the first key and both shapes",
          "[nn][checkpoint][sam2]")
{
    scratch_dir dir;
    const auto path = dir.file("wider.pt");
    ck::save_model(*sam2::Sam2ImageModel(tiny_sam2(/*embed_dim=*/16)), path);
    sam2::Sam2ImageModel model(tiny_sam2(/*embed_dim=*/8));
    CHECK_THROWS_AS(ck::load_model(*model, path, {true, ck::sam2_video_only{}}), vita::shape_error);
    CHECK_THROWS_WITH(ck::load_model(*model, path, {true, ck::sam2_video_only{}}),
                      Contains("checkpoint '" + path + "' does not fit the module; ") &&
                          Contains("first 'image_encoder.trunk.pos_embed' is (1, 16, 4, 4) in the file but "
                                   "(1, 8, 4, 4) in the module"));
}
