#pragma once
// A ViTA model small enough for unit tests (micro Hiera trunk, D = 32, 64 x 64) and random targets:
// shared by the model and the training tests.
#include <cmath>
#include <cstdint>
#include <string>

#include <torch/torch.h>

#include <vita/nn/checkpoint/state_dict.hpp>
#include <vita/nn/sam2/hiera.hpp>
#include <vita/nn/sam2/two_way_transformer.hpp>
#include <vita/nn/vita_model/config.hpp>
#include <vita/nn/vita_model/loss.hpp>
#include <vita/nn/vita_model/options.hpp>

namespace vita::test {

namespace vn = vita::nn::vita_model;
namespace s2 = vita::nn::sam2;
/// A trunk small enough for unit tests (4 stages, 5 blocks, width 8), as the SAM2 checkpoint tests use.
inline s2::HieraOptions micro_trunk()
{
    return s2::HieraOptions()
        .embed_dim(8)
        .num_heads(1)
        .stages({1, 1, 1, 2})
        .global_att_blocks({4})
        .window_spec({4, 2, 2, 1})
        .window_pos_embed_bkg_spatial_size({4, 4});
}

constexpr std::int64_t micro_d = 32;

inline s2::TwoWayTransformerOptions micro_transformer()
{
    return s2::TwoWayTransformerOptions{}.embedding_dim(micro_d).num_heads(2).mlp_dim(64);
}

/// ViTA on the micro trunk at 64 x 64, D = 32.
inline vn::VitaModelOptions micro(std::int64_t ks = 3, std::int64_t kg = 2)
{
    return vn::VitaModelOptions(micro_trunk(), 64)
        .hidden_dim(micro_d)
        .transformer(micro_transformer())
        .semantic_tokens(ks)
        .geometric_tokens(kg)
        .aux_depth(kg > 0)
        .aux_depth_channels(8);
}

/// Copies every tensor of `from` into `to` (same keys).
inline void copy_weights(const torch::nn::Module& from, torch::nn::Module& to)
{
    vita::nn::checkpoint::load_state_dict(to, vita::nn::checkpoint::state_dict_of(from));
}

/// Targets for a batch at `s` x `s`: labels with a band of ignored pixels, risks, depth with NaN holes.
inline vn::VitaTargets random_targets(std::int64_t b, std::int64_t s)
{
    vn::VitaTargets t;
    t.label = (torch::rand({b, s, s}) > 0.5).to(torch::kFloat32);
    t.label.slice(1, 0, 4).fill_(255.0);
    t.slope = torch::rand({b, s, s});
    t.elev = torch::rand({b, s, s});
    t.depth = torch::rand({b, s, s}) + 0.5;
    t.depth.slice(2, 0, 3).fill_(std::nan(""));
    return t;
}


/// The preset `name` (its tokens, loss and fusion) on the micro architecture.
inline vn::VitaConfig micro_config(const std::string& name)
{
    auto c = vn::preset(name);
    const auto& m = c.model;
    c.model = micro(m.semantic_tokens(), m.geometric_tokens()).cross_modal(m.cross_modal()).freeze_encoder(m.freeze_encoder());
    return c;
}

}  // namespace vita::test
