#pragma once
/// @file
/// The architecture options of the ViTA model (paper Sec. III-A to III-E, Fig. 2) and the closed
/// choices that they and the variant configurations (<vita/nn/vita_model/config.hpp>) are made of.
///
/// Note on the namespace: inside `vita::nn::vita_model`, an unqualified `vita::` names this namespace,
/// so the code here always writes `::vita::` for the library.

#include <cstdint>
#include <string>
#include <vector>

#include <torch/torch.h>

#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/nn/sam2/config.hpp>
#include <vita/nn/sam2/fpn_neck.hpp>
#include <vita/nn/sam2/hiera.hpp>
#include <vita/nn/sam2/two_way_transformer.hpp>

namespace vita::nn::vita_model {

/// How the semantic and geometric tokens share the Cross-Modal Transformer (paper Sec. III-B;
/// the "CMT" column of the ablation table, A4 vs A5).
///
/// The paper concatenates prompt, semantic and geometric tokens "into a single query sequence"
/// (A5) and its A4 "without CMT" keeps the same model with the cross-modal interaction removed.
/// Two readings of A4 are offered:
/// - `masked`: one sequence, the token self-attention masked so that semantic and geometric
///   tokens do not attend to each other (prompts attend to and are attended by both). This blocks
///   only the direct path: information still flows through the prompt tokens and through the
///   image tokens, which the image→token attention updates from every token.
/// - `separate`: the same transformer and parameters run twice over the same image features,
///   once on [prompts, semantic] and once on [prompts, geometric], each pass with its own
///   image tokens and upscaled features. Nothing flows between the groups (the test "A4 blocks the
///   cross-modal flow" checks it); this is the default of the a4 presets.
enum class cross_modal { joint, masked, separate };

/// Keys/values of the CMT besides the image embedding (Sec. III-B): SAM2's dense "no mask"
/// embedding plus the random-Fourier (sin/cos) dense positional encoding of its prompt encoder,
/// which works at any resolution (`no_mask`), or GeNIE's learned dense embedding and learned
/// positional map, which fix the resolution (`learned`; GeNIE fidelity for A1).
enum class dense_embedding { no_mask, learned };

/// Options of `VitaModel` (the inference model plus the training-only auxiliary depth head).
///
/// The image path is SAM2's (`Sam2ImageModel::encode_image`): the Hiera trunk of `trunk`, the
/// FPN neck (d_model = `hidden_dim`, scalp 1), conv_s0/conv_s1 and `no_mem_embed`. The CMT is
/// SAM2's two-way transformer (`transformer`, the B+ decoder settings by default) over
/// [N_p prompt tokens, K_s semantic tokens, K_g geometric tokens]. All values are read at
/// construction. `image_size` must be a multiple of the trunk's input multiple (32).
///
/// @code
/// auto o = vita::nn::vita_model::VitaModelOptions(vita::nn::sam2::hiera_options(vita::nn::sam2::model_size::base_plus), 512);
/// vita::nn::vita_model::VitaModel model(o.semantic_tokens(3).geometric_tokens(2));
/// @endcode
struct VitaModelOptions
{
    VitaModelOptions(sam2::HieraOptions trunk, std::int64_t image_size)
        : trunk_(std::move(trunk)), image_size_(image_size)
    {
    }
    TORCH_ARG(sam2::HieraOptions, trunk);                 ///< the Hiera trunk (an official size or a custom one)
    TORCH_ARG(std::int64_t, image_size);                  ///< S: the square network input, multiple of 32
    TORCH_ARG(std::int64_t, hidden_dim) = 256;            ///< D: neck d_model = CMT width
    TORCH_ARG(sam2::TwoWayTransformerOptions, transformer) = sam2::TwoWayTransformerOptions{};
    TORCH_ARG(std::int64_t, prompt_tokens) = 4;           ///< N_p >= 1 learnable traversability prompts
    TORCH_ARG(std::int64_t, semantic_tokens) = 3;         ///< K_s >= 1 (1 or 3: con, neu, agg)
    TORCH_ARG(std::int64_t, geometric_tokens) = 2;        ///< K_g: 0 or 2 (slope, elev)
    TORCH_ARG(vita_model::cross_modal, cross_modal) = vita_model::cross_modal::joint;
    TORCH_ARG(vita_model::dense_embedding, dense_embedding) = vita_model::dense_embedding::no_mask;
    TORCH_ARG(bool, aux_depth) = true;                    ///< build the training-only depth head
    TORCH_ARG(std::int64_t, aux_depth_channels) = 64;     ///< width of the depth head
    TORCH_ARG(bool, freeze_encoder) = false;              ///< trunk + neck without gradients (SAM2-FZ)

public:

    /// The neck options that fit `trunk` (SAM2's FpnNeck with d_model = hidden_dim).
    sam2::FpnNeckOptions neck() const
    {
        std::vector<std::int64_t> channels;
        for (const auto& spec : sam2::hiera_block_specs(trunk_))
            if (channels.empty() || channels.back() != spec.dim_out)
                channels.push_back(spec.dim_out);
        return sam2::FpnNeckOptions(hidden_dim_, std::vector<std::int64_t>(channels.rbegin(), channels.rend()))
            .position_encoding(hidden_dim_);
    }

    /// Throws `vita::argument_error` naming the option for an impossible combination.
    void check() const
    {
        // hiera_input_multiple divides by nothing but is a divisor here: a first window of 0 made it 0
        // (image_size % 0, undefined; found by fuzz_model_config), a huge one overflows 4 · lcm.
        const auto& windows = trunk_.window_spec();
        check_arg(!windows.empty() && windows[0] >= 1 && windows[0] <= (std::int64_t{1} << 20), "trunk.window_spec",
                  "must begin with a window of 1 to 1048576 patches, not " +
                      (windows.empty() ? std::string("nothing") : std::to_string(windows[0])));
        const auto m = sam2::hiera_input_multiple(trunk_);
        check_arg(image_size_ > 0 && image_size_ % m == 0, "image_size",
                  "is " + std::to_string(image_size_) + " but must be a positive multiple of " + std::to_string(m) +
                      " (the trunk's input multiple)");
        check_arg(prompt_tokens_ >= 1, "prompt_tokens",
                  "is " + std::to_string(prompt_tokens_) + " but must be >= 1 (N_p replaces the user prompt)");
        check_arg(semantic_tokens_ >= 1, "semantic_tokens",
                  "is " + std::to_string(semantic_tokens_) + " but must be >= 1");
        check_arg(geometric_tokens_ == 0 || geometric_tokens_ == 2, "geometric_tokens",
                  "is " + std::to_string(geometric_tokens_) + " but must be 0 or 2 (slope, elevation)");
        check_arg(cross_modal_ == vita_model::cross_modal::joint || geometric_tokens_ > 0, "cross_modal",
                  "must be 'joint' without geometric tokens (there is no cross-modal flow to block)");
        check_arg(transformer_.embedding_dim() == hidden_dim_, "transformer",
                  "has embedding_dim " + std::to_string(transformer_.embedding_dim()) + " but hidden_dim is " +
                      std::to_string(hidden_dim_));
        check_arg(hidden_dim_ > 0 && hidden_dim_ % 8 == 0, "hidden_dim", "must be a positive multiple of 8");
        check_arg(aux_depth_channels_ > 0, "aux_depth_channels", "must be positive");
    }
};

/// ViTA options on an official SAM2 trunk size (SAM2.1 settings) at input side `image_size`.
inline VitaModelOptions vita_model_options(sam2::model_size size, std::int64_t image_size = 512)
{
    return VitaModelOptions(sam2::hiera_options(size), image_size);
}

}  // namespace vita::nn::vita_model
