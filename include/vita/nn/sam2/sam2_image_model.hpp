#pragma once
/// @file
/// The assembled single-image SAM2 (official `SAM2Base` as used by `SAM2ImagePredictor`): image
/// encoder, the `no_mem_embed` that SAM2 adds to the stride-16 features of a single image,
/// prompt encoder and mask decoder, with the checkpoint's submodule names.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <torch/torch.h>

#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/nn/sam2/config.hpp>
#include <vita/nn/sam2/fpn_neck.hpp>
#include <vita/nn/sam2/hiera.hpp>
#include <vita/nn/sam2/image_encoder.hpp>
#include <vita/nn/sam2/mask_decoder.hpp>
#include <vita/nn/sam2/prompt_encoder.hpp>
#include <vita/nn/sam2/two_way_transformer.hpp>
#include <vita/nn/sam2/utils.hpp>

namespace vita::nn::sam2 {

/// The per-image features that the decoder consumes (official `SAM2ImagePredictor._features`
/// plus the raw FPN levels and their encodings).
struct Sam2ImageFeatures
{
    torch::Tensor image_embed;                  ///< (B, D, S/16, S/16): FPN level 2 + no_mem_embed
    std::vector<torch::Tensor> high_res_feats;  ///< {conv_s0(level 0) (B, D/8, S/4, S/4), conv_s1(level 1) (B, D/4, S/8, S/8)}
    std::vector<torch::Tensor> backbone_fpn;    ///< neck levels after the scalp, before conv_s0/s1: strides 4, 8, 16
    std::vector<torch::Tensor> vision_pos_enc;  ///< their sine encodings (unused by the image decoder)
};

/// The decoder's answer for a set of prompts.
struct Sam2Prediction
{
    torch::Tensor low_res_masks;        ///< (B, M, S/4, S/4) mask logits, not clamped; M = 3 (multimask) or 1
    torch::Tensor iou_predictions;      ///< (B, M)
    torch::Tensor object_score_logits;  ///< (B, 1); the image predictor does not apply it to the masks
    torch::Tensor iou_logits;           ///< (B, M): the IoU head before its sigmoid (for a loss that must not saturate)
};

/// Single-image SAM2. Submodules and parameters carry the official state-dict names:
/// `image_encoder.trunk.*`, `image_encoder.neck.*`, `sam_prompt_encoder.*`, `sam_mask_decoder.*`,
/// `no_mem_embed` (1, 1, D); the video-only parts (memory attention/encoder, object pointers) do
/// not exist here.
///
/// `encode_image` runs once per image: trunk, neck, scalp, then conv_s0/conv_s1 on levels 0/1
/// (they belong to the decoder's keys but run on the encoder side) and image_embed = level 2 +
/// no_mem_embed. `predict` follows `SAM2ImagePredictor._predict`: a box becomes two points with
/// labels 2 and 3 placed before the clicks, the prompt encoder always appends its padding point,
/// the dense PE is `get_dense_pe()`, and one image serves B prompt sets (repeat_image) when the
/// features have batch 1.
///
/// Shapes: x (B, 3, S, S), S = image_size, normalised as `transforms.hpp` does; prompt
/// coordinates in input pixels (0..S). Bad input throws `vita::shape_error` naming the argument.
///
/// @code
/// vita::nn::sam2::Sam2ImageModel model(vita::nn::sam2::base_plus().image_size(512));
/// auto pred = model->predict(model->encode_image(x), {torch::tensor({{{256.f, 256.f}}}), torch::tensor({{1}}), {}, {}});
/// @endcode
class Sam2ImageModelImpl : public torch::nn::Module
{
public:
    explicit Sam2ImageModelImpl(const Sam2ImageModelOptions& o)
        : options(o),
          image_encoder(register_module("image_encoder", ImageEncoder(Hiera(o.trunk()), FpnNeck(o.neck()), o.scalp()))),
          sam_prompt_encoder(register_module("sam_prompt_encoder", PromptEncoder(make_prompt_options(o)))),
          sam_mask_decoder(register_module("sam_mask_decoder",
                                           MaskDecoder(o.mask_decoder(), TwoWayTransformer(o.transformer()))))
    {
        if (o.mask_decoder().transformer_dim() != hidden_dim())
            throw argument_error("argument 'mask_decoder' has transformer_dim " +
                                 std::to_string(o.mask_decoder().transformer_dim()) + " but the neck's d_model is " +
                                 std::to_string(hidden_dim()));
        const auto m = image_encoder->trunk->input_multiple();
        check_arg(o.image_size() % m == 0, "image_size", "must be a multiple of " + std::to_string(m));
        check_arg(o.scalp() == 1 && o.backbone_stride() == 16, "scalp",
                  "and backbone_stride must be 1 and 16: the image path reads FPN levels 0..2 (strides 4, 8, 16)");
        check_arg(o.mask_decoder().use_high_res_features(), "mask_decoder",
                  "must use high-res features, as every official SAM2 config");
        reset();
    }

    /// Creates `no_mem_embed` (zeros; the official value is learned: load it from a checkpoint).
    void reset() { no_mem_embed = register_parameter("no_mem_embed", torch::zeros({1, 1, hidden_dim()})); }

    /// Runs the image encoder once: x (B, 3, S, S) → `Sam2ImageFeatures`.
    Sam2ImageFeatures encode_image(const torch::Tensor& x)
    {
        check_tensor(x, "x", {"B", "3", "S", "S"});
        check_extent(x, "x", 1, "channel", 3);
        check_same_shape(shape_of(x), "x", shape_t{x.size(0), 3, options.image_size(), options.image_size()},
                         "(B, 3, image_size, image_size)");
        auto enc = image_encoder(x);
        Sam2ImageFeatures f;
        f.high_res_feats = {sam_mask_decoder->conv_s0(enc.backbone_fpn[0]), sam_mask_decoder->conv_s1(enc.backbone_fpn[1])};
        f.image_embed = enc.backbone_fpn[2] + no_mem_embed.view({1, -1, 1, 1});
        f.backbone_fpn = std::move(enc.backbone_fpn);
        f.vision_pos_enc = std::move(enc.vision_pos_enc);
        return f;
    }

    /// Decodes prompts against encoded features (official `SAM2ImagePredictor._predict`).
    Sam2Prediction predict(const Sam2ImageFeatures& features, const Prompts& prompts, bool multimask_output = true)
    {
        Prompts p;
        p.masks = prompts.masks;
        if (prompts.boxes.defined()) {
            check_tensor(prompts.boxes, "boxes", {"B", "4"});
            check_extent(prompts.boxes, "boxes", 1, "last", 4);
            const auto box_coords = prompts.boxes.to(torch::kFloat32).reshape({-1, 2, 2});
            // On the boxes' device: a CPU tensor here failed the cat below for prompts on CUDA.
            const auto box_labels =
                torch::tensor({2, 3}, box_coords.options().dtype(torch::kInt64)).repeat({box_coords.size(0), 1});
            if (prompts.point_coords.defined()) {
                p.point_coords = torch::cat({box_coords, prompts.point_coords.to(torch::kFloat32)}, 1);
                p.point_labels = torch::cat({box_labels, prompts.point_labels.to(torch::kInt64)}, 1);
            } else {
                p.point_coords = box_coords;
                p.point_labels = box_labels;
            }
        } else {
            p.point_coords = prompts.point_coords;
            p.point_labels = prompts.point_labels;
        }
        const auto emb = sam_prompt_encoder(p);
        const auto b = emb.sparse.size(0);
        const auto b_img = features.image_embed.size(0);
        if (b_img != b && b_img != 1)
            throw shape_error("argument 'prompts' has batch " + std::to_string(b) + " but the features have batch " +
                              std::to_string(b_img) + " (expected the same batch, or features of one image)");
        auto out = sam_mask_decoder(features.image_embed, sam_prompt_encoder->get_dense_pe(), emb.sparse, emb.dense,
                                    multimask_output, /*repeat_image=*/b_img == 1 && b > 1, features.high_res_feats);
        return {out.masks, out.iou_pred, out.object_score_logits, out.iou_logits};
    }

    /// `predict(encode_image(x), prompts, multimask_output)`.
    Sam2Prediction forward(const torch::Tensor& x, const Prompts& prompts, bool multimask_output = true)
    {
        return predict(encode_image(x), prompts, multimask_output);
    }

    /// The prompt/decoder width D (the neck's d_model).
    std::int64_t hidden_dim() const { return options.neck().d_model(); }

    Sam2ImageModelOptions options;
    ImageEncoder image_encoder;
    PromptEncoder sam_prompt_encoder;
    MaskDecoder sam_mask_decoder;
    torch::Tensor no_mem_embed;

private:
    static PromptEncoderOptions make_prompt_options(const Sam2ImageModelOptions& o)
    {
        const auto e = o.image_size() / o.backbone_stride();
        return PromptEncoderOptions(o.neck().d_model(), {e, e}, {o.image_size(), o.image_size()})
            .mask_in_chans(o.mask_in_chans());
    }
};
TORCH_MODULE(Sam2ImageModel);

}  // namespace vita::nn::sam2
