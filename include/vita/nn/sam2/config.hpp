#pragma once
/// @file
/// The options of the single-image SAM2 model and named factories for the official sizes
/// (`sam2/configs/sam2/sam2_hiera_{t,s,b+,l}.yaml` and `sam2/configs/sam2.1/sam2.1_hiera_*.yaml`,
/// plus the mask-decoder settings that `SAM2Base._build_sam_heads` and `build_sam2` add).
///
/// SAM2 and SAM2.1 have the same image path (trunk, neck, prompt encoder, mask decoder, the
/// `no_mem_embed`); they differ only in video-only settings (`no_obj_embed_spatial`,
/// `obj_ptr_tpos_proj`, ...), so both versions map to the same options here. The `version` is
/// kept in the options for loaders that want to name the checkpoint family.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/nn/sam2/fpn_neck.hpp>
#include <vita/nn/sam2/hiera.hpp>
#include <vita/nn/sam2/mask_decoder.hpp>
#include <vita/nn/sam2/two_way_transformer.hpp>

namespace vita::nn::sam2 {

/// The four official model sizes.
enum class model_size { tiny, small, base_plus, large };
/// The two checkpoint families (same image-path architecture).
enum class model_version { sam2, sam2_1 };

/// Options of `Sam2ImageModel` (image encoder + `no_mem_embed` + prompt encoder + mask decoder).
///
/// `hidden_dim` (the prompt/decoder width) is the neck's `d_model`; the prompt encoder is built
/// with image_embedding_size = image_size / backbone_stride, input_image_size = image_size and
/// `mask_in_chans`. The constructor of `Sam2ImageModel` checks that the pieces agree. All values
/// are read at construction. `image_size` must be a multiple of the trunk's `input_multiple()` (32).
///
/// @code
/// auto options = vita::nn::sam2::base_plus().image_size(512);
/// vita::nn::sam2::Sam2ImageModel model(options);
/// @endcode
struct Sam2ImageModelOptions
{
    Sam2ImageModelOptions(HieraOptions trunk, FpnNeckOptions neck)
        : trunk_(std::move(trunk)), neck_(std::move(neck))
    {
    }
    TORCH_ARG(HieraOptions, trunk);
    TORCH_ARG(FpnNeckOptions, neck);
    TORCH_ARG(std::int64_t, scalp) = 1;                 ///< lowest-resolution levels dropped
    TORCH_ARG(TwoWayTransformerOptions, transformer) = TwoWayTransformerOptions{};
    TORCH_ARG(MaskDecoderOptions, mask_decoder) = MaskDecoderOptions(256);
    TORCH_ARG(std::int64_t, image_size) = 1024;         ///< S: the square network input
    TORCH_ARG(std::int64_t, backbone_stride) = 16;      ///< stride of the image embedding
    TORCH_ARG(std::int64_t, mask_in_chans) = 16;        ///< prompt encoder mask branch
    TORCH_ARG(model_version, version) = model_version::sam2_1;
};

/// The trunk options of an official size (identical for SAM2 and SAM2.1).
inline HieraOptions hiera_options(model_size size)
{
    switch (size) {
    case model_size::tiny:
        return HieraOptions().embed_dim(96).num_heads(1).stages({1, 2, 7, 2}).global_att_blocks({5, 7, 9})
            .window_pos_embed_bkg_spatial_size({7, 7});
    case model_size::small:
        return HieraOptions().embed_dim(96).num_heads(1).stages({1, 2, 11, 2}).global_att_blocks({7, 10, 13})
            .window_pos_embed_bkg_spatial_size({7, 7});
    case model_size::base_plus:
        return HieraOptions().embed_dim(112).num_heads(2);  // the class defaults
    case model_size::large:
        return HieraOptions().embed_dim(144).num_heads(2).stages({2, 6, 36, 4}).global_att_blocks({23, 33, 43})
            .window_pos_embed_bkg_spatial_size({7, 7}).window_spec({8, 4, 16, 8});
    }
    throw argument_error("argument 'size' is not a known SAM2 model size");
}

/// The single-image options of SAM2 on any Hiera `trunk`, as `build_sam2` assembles them from a
/// config: the neck at width `d_model` (and sine encodings of d_model channels) on the trunk's
/// stage channels (reversed, as `backbone_channel_list`), and the decoder SAM2Base hard-codes on that width (two-way
/// transformer of depth 2, 8 heads, MLP 2048; IoU head 3 × 256). Throws `vita::argument_error`
/// for a `d_model` < 8 (conv_s0 has d_model / 8 channels).
inline Sam2ImageModelOptions sam2_options_for_trunk(const HieraOptions& trunk, std::int64_t d_model,
                                                    std::int64_t image_size, model_version version = model_version::sam2_1)
{
    check_arg(d_model >= 8 && d_model % 8 == 0, "d_model", "is " + std::to_string(d_model) + " but must be a positive multiple of 8");
    std::vector<std::int64_t> channels;
    for (const auto& spec : hiera_block_specs(trunk))
        if (channels.empty() || channels.back() != spec.dim_out)
            channels.push_back(spec.dim_out);
    return Sam2ImageModelOptions(trunk, FpnNeckOptions(d_model, std::vector<std::int64_t>(channels.rbegin(), channels.rend()))
                                            .position_encoding(PositionEmbeddingSineOptions(d_model)))
        .transformer(TwoWayTransformerOptions{}.embedding_dim(d_model))
        .mask_decoder(MaskDecoderOptions(d_model))
        .image_size(image_size)
        .version(version);
}

/// The full single-image options of an official size and version at input resolution `image_size`.
inline Sam2ImageModelOptions sam2_options(model_size size, model_version version = model_version::sam2_1,
                                          std::int64_t image_size = 1024)
{
    return sam2_options_for_trunk(hiera_options(size), 256, image_size, version);
}

/// Named factories: `tiny()`, `small()`, `base_plus()`, `large()` (SAM2.1 by default).
inline Sam2ImageModelOptions tiny(model_version v = model_version::sam2_1, std::int64_t image_size = 1024)
{
    return sam2_options(model_size::tiny, v, image_size);
}
inline Sam2ImageModelOptions small(model_version v = model_version::sam2_1, std::int64_t image_size = 1024)
{
    return sam2_options(model_size::small, v, image_size);
}
inline Sam2ImageModelOptions base_plus(model_version v = model_version::sam2_1, std::int64_t image_size = 1024)
{
    return sam2_options(model_size::base_plus, v, image_size);
}
inline Sam2ImageModelOptions large(model_version v = model_version::sam2_1, std::int64_t image_size = 1024)
{
    return sam2_options(model_size::large, v, image_size);
}

/// "tiny", "small", "base+", "large" (also "t", "s", "b+", "l", "base_plus", "base-plus").
inline std::string to_string(model_size size)
{
    switch (size) {
    case model_size::tiny: return "tiny";
    case model_size::small: return "small";
    case model_size::base_plus: return "base+";
    case model_size::large: return "large";
    }
    return "unknown";
}

/// Parses a size name; std::nullopt when unknown.
inline std::optional<model_size> parse_model_size(const std::string& name)
{
    if (name == "tiny" || name == "t")
        return model_size::tiny;
    if (name == "small" || name == "s")
        return model_size::small;
    if (name == "base+" || name == "b+" || name == "base_plus" || name == "base-plus")
        return model_size::base_plus;
    if (name == "large" || name == "l")
        return model_size::large;
    return std::nullopt;
}

/// The official size whose trunk has this `embed_dim` and number of blocks (what a checkpoint's
/// `image_encoder.trunk.pos_embed` shape and `blocks.N` keys reveal); std::nullopt when none.
inline std::optional<model_size> model_size_from_trunk(std::int64_t embed_dim, std::int64_t num_blocks)
{
    for (auto s : {model_size::tiny, model_size::small, model_size::base_plus, model_size::large}) {
        const auto o = hiera_options(s);
        std::int64_t depth = 0;
        for (auto n : o.stages())
            depth += n;
        if (o.embed_dim() == embed_dim && depth == num_blocks)
            return s;
    }
    return std::nullopt;
}

}  // namespace vita::nn::sam2
