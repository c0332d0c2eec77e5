#pragma once
/// @file
/// SAM2's mask decoder (official `sam2/modeling/sam/mask_decoder.py: MaskDecoder`): output tokens
/// (object score, IoU, mask tokens), the two-way transformer, upscaling with the high-resolution
/// skip features, hypernetwork MLPs, the IoU and object-score heads, and the mask selection
/// (multimask output, or the single mask with the stability-based fallback).

#include <cstdint>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <torch/torch.h>

#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/nn/sam2/layer_norm_2d.hpp>
#include <vita/nn/sam2/mlp.hpp>
#include <vita/nn/sam2/two_way_transformer.hpp>
#include <vita/nn/sam2/utils.hpp>

namespace vita::nn::sam2 {

/// SAM2's `output_upscaling` for a decoder width D: [ConvTranspose2d(D→D/4, 2, s2), LayerNorm2d(D/4),
/// GELU, ConvTranspose2d(D/4→D/8, 2, s2), GELU] (checkpoint indices 0, 1, 3).
inline torch::nn::Sequential make_output_upscaling(std::int64_t d)
{
    using torch::nn::ConvTranspose2d;
    using torch::nn::ConvTranspose2dOptions;
    return torch::nn::Sequential(ConvTranspose2d(ConvTranspose2dOptions(d, d / 4, 2).stride(2)), LayerNorm2d(d / 4),
                                 torch::nn::GELU(), ConvTranspose2d(ConvTranspose2dOptions(d / 4, d / 8, 2).stride(2)),
                                 torch::nn::GELU());
}

namespace detail {

/// A skip map must be (B or 1, c, h, w): with repeat_image one image serves B prompt sets.
inline void check_skip(const torch::Tensor& f, const char* name, std::int64_t b, std::int64_t c, std::int64_t h,
                       std::int64_t w)
{
    check_tensor(f, name, {"B", "C", "H", "W"});
    if ((f.size(0) != b && f.size(0) != 1) || f.size(1) != c || f.size(2) != h || f.size(3) != w)
        throw shape_error("argument '" + std::string(name) + "' has shape " + vita::to_string(shape_of(f)) +
                          " but expected " + vita::to_string(shape_t{b, c, h, w}) + " (batch " + std::to_string(b) +
                          " or 1)");
}

}  // namespace detail

/// The upscaled features U of SAM2's mask decoder (official `predict_masks`, step 5) from the
/// transformer's image tokens `src` (B, D, h, w): with `use_high_res_features`,
/// \f[ U = \mathrm{GELU}(\mathrm{dc}_2(\mathrm{GELU}(\mathrm{LN}(\mathrm{dc}_1(src) + f_{s1}))) + f_{s0}) \f]
/// with `high_res_features` = {f_s0 (B or 1, D/8, 4h, 4w), f_s1 (B or 1, D/4, 2h, 2w)} already
/// projected by conv_s0/conv_s1; without, `output_upscaling(src)`. Returns (B, D/8, 4h, 4w).
inline torch::Tensor upscale(const torch::nn::Sequential& output_upscaling, const torch::Tensor& src,
                             const std::vector<torch::Tensor>& high_res_features, bool use_high_res_features = true)
{
    check_tensor(src, "src", {"B", "D", "h", "w"});
    if (!use_high_res_features)
        return output_upscaling.ptr()->forward(src);
    const auto b = src.size(0), d = src.size(1), h = src.size(2), w = src.size(3);
    if (high_res_features.size() != 2)
        throw shape_error("argument 'high_res_features' holds " + std::to_string(high_res_features.size()) +
                          " maps but expected 2: {feat_s0 (B, D/8, 4h, 4w), feat_s1 (B, D/4, 2h, 2w)}");
    const auto& feat_s0 = high_res_features[0];
    const auto& feat_s1 = high_res_features[1];
    detail::check_skip(feat_s0, "high_res_features[0]", b, d / 8, 4 * h, 4 * w);
    detail::check_skip(feat_s1, "high_res_features[1]", b, d / 4, 2 * h, 2 * w);
    const auto& up = *output_upscaling;
    const auto u = torch::gelu(
        up[1]->as<LayerNorm2d>()->forward(up[0]->as<torch::nn::ConvTranspose2d>()->forward(src) + feat_s1));
    return torch::gelu(up[3]->as<torch::nn::ConvTranspose2d>()->forward(u) + feat_s0);
}

/// Options of `MaskDecoder`. The defaults are those SAM2 builds (`SAM2Base._build_sam_heads` with
/// the official yaml and `build_sam2(apply_postprocessing=True)`), not the class defaults, which
/// switch the high-res features, the IoU sigmoid, the object score and the dynamic fallback off.
/// `MaskDecoderOptions(256)`; read at construction, except the dynamic-multimask values, which
/// are read at every call.
struct MaskDecoderOptions
{
    explicit MaskDecoderOptions(std::int64_t transformer_dim) : transformer_dim_(transformer_dim) {}
    TORCH_ARG(std::int64_t, transformer_dim);              ///< D, divisible by 8
    TORCH_ARG(std::int64_t, num_multimask_outputs) = 3;    ///< mask tokens = this + 1
    TORCH_ARG(std::int64_t, iou_head_depth) = 3;
    TORCH_ARG(std::int64_t, iou_head_hidden_dim) = 256;
    TORCH_ARG(bool, use_high_res_features) = true;        ///< conv_s0 / conv_s1 and the skip sums
    TORCH_ARG(bool, iou_prediction_use_sigmoid) = true;
    TORCH_ARG(bool, dynamic_multimask_via_stability) = true;  ///< eval-mode single-mask fallback
    TORCH_ARG(double, dynamic_multimask_stability_delta) = 0.05;
    TORCH_ARG(double, dynamic_multimask_stability_thresh) = 0.98;
    TORCH_ARG(bool, pred_obj_scores) = true;              ///< obj_score_token + pred_obj_score_head
    TORCH_ARG(bool, pred_obj_scores_mlp) = true;          ///< the head is a 3-layer MLP (else one Linear)
    TORCH_ARG(bool, use_multimask_token_for_obj_ptr) = true;
};

/// Output of `MaskDecoder` (the official 4-tuple, named).
struct MaskDecoderOutput
{
    torch::Tensor masks;                ///< (B, M, 4h, 4w) low-resolution mask logits; M = 3 or 1
    torch::Tensor iou_pred;             ///< (B, M): sigmoid(iou_logits) with iou_prediction_use_sigmoid, else iou_logits
    torch::Tensor iou_logits;           ///< (B, M): the IoU head's output before the sigmoid
    torch::Tensor sam_tokens_out;       ///< (B, M', D) mask tokens (object pointers in the video model)
    torch::Tensor object_score_logits;  ///< (B, 1); 10 when pred_obj_scores is off
};

/// The SAM2 mask decoder. Tokens = [obj_score (if on), iou, mask₀..mask₃, sparse prompts];
/// src = image_embeddings + dense; (hs, src) = transformer(src, image_pe, tokens); then
/// \f[ u = \mathrm{GELU}(\mathrm{dc}_2(\mathrm{GELU}(\mathrm{LN}(\mathrm{dc}_1(src) + f_{s1}))) + f_{s0}),\qquad
///     \mathrm{mask}_m = \mathrm{MLP}_m(hs_{mask_m}) \cdot u, \f]
/// the skip features being added *before* each norm/activation; IoU = sigmoid(MLP(hs_iou)) (the sigmoid
/// with `iou_prediction_use_sigmoid`; `iou_logits` is the MLP's output).
/// `conv_s0`/`conv_s1` are owned here (checkpoint keys) but applied by the image model to the
/// FPN levels once per image (`Sam2ImageModel::encode_image`); `high_res_features` must already
/// be projected.
///
/// Selection: multimask → masks 1..3; otherwise, in eval mode with the dynamic fallback, mask 0
/// if its stability \f$|\{l > \delta\}| / |\{l > -\delta\}|\f$ (1 if empty) is ≥ thresh, else the
/// mask among 1..3 with the highest IoU (per batch item); otherwise mask 0.
///
/// Shapes: image_embeddings (B or 1, D, h, w); image_pe (1, D, h, w); sparse (B, N, D);
/// dense (B, D, h, w); high_res_features {(B, D/8, 4h, 4w), (B, D/4, 2h, 2w)}.
///
/// @code
/// vita::nn::sam2::MaskDecoder dec(vita::nn::sam2::MaskDecoderOptions(256), vita::nn::sam2::TwoWayTransformer(vita::nn::sam2::TwoWayTransformerOptions{}));
/// auto out = dec(embed, pe, sparse, dense, /*multimask_output=*/true, /*repeat_image=*/false, {s0, s1});
/// @endcode
class MaskDecoderImpl : public torch::nn::Module
{
public:
    MaskDecoderImpl(const MaskDecoderOptions& o, TwoWayTransformer transformer_)
        : options(o),
          transformer(register_module("transformer", std::move(transformer_))),
          output_upscaling(register_module("output_upscaling", make_output_upscaling(o.transformer_dim()))),
          output_hypernetworks_mlps(register_module("output_hypernetworks_mlps", make_hypernetworks(o))),
          iou_prediction_head(register_module(
              "iou_prediction_head",
              Mlp(MlpOptions(o.transformer_dim(), o.iou_head_hidden_dim(), num_mask_tokens(), o.iou_head_depth()))))
    {
        check_arg(o.transformer_dim() > 0 && o.transformer_dim() % 8 == 0, "transformer_dim",
                  "must be a positive multiple of 8");
        if (transformer->options.embedding_dim() != o.transformer_dim())
            throw argument_error("argument 'transformer' has embedding_dim " +
                                 std::to_string(transformer->options.embedding_dim()) +
                                 " but the decoder's transformer_dim is " + std::to_string(o.transformer_dim()));
        const auto d = o.transformer_dim();
        if (o.use_high_res_features()) {
            conv_s0 = register_module("conv_s0", torch::nn::Conv2d(torch::nn::Conv2dOptions(d, d / 8, 1)));
            conv_s1 = register_module("conv_s1", torch::nn::Conv2d(torch::nn::Conv2dOptions(d, d / 4, 1)));
        }
        if (o.pred_obj_scores()) {
            if (o.pred_obj_scores_mlp())
                pred_obj_score_head =
                    torch::nn::AnyModule(register_module("pred_obj_score_head", Mlp(MlpOptions(d, d, 1, 3))));
            else
                pred_obj_score_head =
                    torch::nn::AnyModule(register_module("pred_obj_score_head", torch::nn::Linear(d, 1)));
        }
        reset();
    }

    /// Creates the learned tokens (`iou_token`, `mask_tokens`, `obj_score_token`), N(0, 1) as
    /// `nn.Embedding`. Stored as `<name>.weight` to match the checkpoint keys.
    void reset()
    {
        const auto d = options.transformer_dim();
        const auto make = [this, d](const char* name, std::int64_t n) {
            return register_module(name, torch::nn::Embedding(n, d));
        };
        iou_token = make("iou_token", 1);
        mask_tokens = make("mask_tokens", num_mask_tokens());
        if (options.pred_obj_scores())
            obj_score_token = make("obj_score_token", 1);
    }

    MaskDecoderOutput forward(const torch::Tensor& image_embeddings, const torch::Tensor& image_pe,
                              const torch::Tensor& sparse_prompt_embeddings, const torch::Tensor& dense_prompt_embeddings,
                              bool multimask_output, bool repeat_image,
                              const std::vector<torch::Tensor>& high_res_features = {})
    {
        auto [masks, iou_logits, mask_tokens_out, object_score_logits] = predict_masks(
            image_embeddings, image_pe, sparse_prompt_embeddings, dense_prompt_embeddings, repeat_image, high_res_features);
        MaskDecoderOutput out;
        if (multimask_output) {
            out.masks = masks.slice(1, 1);
            out.iou_logits = iou_logits.slice(1, 1);
        } else if (options.dynamic_multimask_via_stability() && !is_training()) {
            // the sigmoid is monotonic: selecting on the logits selects what the official code selects
            std::tie(out.masks, out.iou_logits) = dynamic_multimask_via_stability(masks, iou_logits);
        } else {
            out.masks = masks.slice(1, 0, 1);
            out.iou_logits = iou_logits.slice(1, 0, 1);
        }
        out.iou_pred = options.iou_prediction_use_sigmoid() ? torch::sigmoid(out.iou_logits) : out.iou_logits;
        out.sam_tokens_out = multimask_output && options.use_multimask_token_for_obj_ptr()
                                 ? mask_tokens_out.slice(1, 1)
                                 : mask_tokens_out.slice(1, 0, 1);
        out.object_score_logits = object_score_logits;
        return out;
    }

    /// Stability of mask logits (..., H, W) → (...): area(l > δ) / area(l > −δ), 1 when empty.
    torch::Tensor stability_scores(const torch::Tensor& mask_logits) const
    {
        const auto flat = mask_logits.flatten(-2);
        const auto delta = options.dynamic_multimask_stability_delta();
        const auto area_i = (flat > delta).sum(-1).to(torch::kFloat32);
        const auto area_u = (flat > -delta).sum(-1).to(torch::kFloat32);
        return torch::where(area_u > 0, area_i / area_u, torch::ones_like(area_u));
    }

    std::int64_t num_mask_tokens() const { return options.num_multimask_outputs() + 1; }

    MaskDecoderOptions options;
    TwoWayTransformer transformer;
    torch::nn::Sequential output_upscaling;
    torch::nn::ModuleList output_hypernetworks_mlps;
    Mlp iou_prediction_head;
    torch::nn::Conv2d conv_s0{nullptr};           ///< D → D/8, with use_high_res_features
    torch::nn::Conv2d conv_s1{nullptr};           ///< D → D/4, with use_high_res_features
    torch::nn::AnyModule pred_obj_score_head;     ///< Mlp or Linear, with pred_obj_scores
    torch::nn::Embedding iou_token{nullptr};
    torch::nn::Embedding mask_tokens{nullptr};
    torch::nn::Embedding obj_score_token{nullptr};  ///< with pred_obj_scores

private:
    std::tuple<torch::Tensor, torch::Tensor, torch::Tensor, torch::Tensor> predict_masks(
        const torch::Tensor& image_embeddings, const torch::Tensor& image_pe, const torch::Tensor& sparse,
        const torch::Tensor& dense, bool repeat_image, const std::vector<torch::Tensor>& high_res_features)
    {
        const auto d = options.transformer_dim();
        check_tensor(sparse, "sparse_prompt_embeddings", {"B", "N", "D"});
        check_extent(sparse, "sparse_prompt_embeddings", 2, "last", d);
        check_tensor(image_embeddings, "image_embeddings", {"B", "D", "h", "w"});
        check_extent(image_embeddings, "image_embeddings", 1, "channel", d);
        check_tensor(image_pe, "image_pe", {"1", "D", "h", "w"});
        check_extent(image_pe, "image_pe", 0, "batch", 1);
        const auto b = sparse.size(0);
        const auto s = options.pred_obj_scores() ? 1 : 0;

        std::vector<torch::Tensor> token_list;
        if (options.pred_obj_scores())
            token_list.push_back(obj_score_token->weight);
        token_list.push_back(iou_token->weight);
        token_list.push_back(mask_tokens->weight);
        const auto output_tokens = torch::cat(token_list, 0).unsqueeze(0).expand({b, -1, -1});
        const auto tokens = torch::cat({output_tokens, sparse}, 1);

        torch::Tensor src;
        if (repeat_image) {
            src = torch::repeat_interleave(image_embeddings, b, 0);
        } else {
            check_extent(image_embeddings, "image_embeddings", 0, "batch (without repeat_image)", b);
            src = image_embeddings;
        }
        check_same_shape(shape_of(dense), "dense_prompt_embeddings", shape_of(src), "image_embeddings");
        check_same_shape(shape_of(image_pe), "image_pe", shape_t{1, d, src.size(2), src.size(3)}, "image_embeddings");
        src = src + dense;
        const auto pos_src = image_pe.expand({b, -1, -1, -1});
        const auto h = src.size(2), w = src.size(3);

        auto [hs, keys] = transformer(src, pos_src, tokens);
        const auto iou_token_out = hs.select(1, s);
        const auto mask_tokens_out = hs.slice(1, s + 1, s + 1 + num_mask_tokens());

        src = keys.transpose(1, 2).reshape({b, d, h, w});
        const auto upscaled = upscale(output_upscaling, src, high_res_features, options.use_high_res_features());

        std::vector<torch::Tensor> hyper_in_list;
        for (std::int64_t i = 0; i < num_mask_tokens(); ++i)
            hyper_in_list.push_back(output_hypernetworks_mlps[i]->as<Mlp>()->forward(mask_tokens_out.select(1, i)));
        const auto hyper_in = torch::stack(hyper_in_list, 1);
        const auto uc = upscaled.size(1), uh = upscaled.size(2), uw = upscaled.size(3);
        const auto masks = torch::matmul(hyper_in, upscaled.reshape({b, uc, uh * uw})).view({b, -1, uh, uw});

        const auto iou_logits = iou_prediction_head(iou_token_out);
        const auto object_score_logits = options.pred_obj_scores()
                                             ? pred_obj_score_head.forward(hs.select(1, 0))
                                             : torch::full({b, 1}, 10.0, iou_logits.options());
        return {masks, iou_logits, mask_tokens_out, object_score_logits};
    }

    std::pair<torch::Tensor, torch::Tensor> dynamic_multimask_via_stability(const torch::Tensor& all_masks,
                                                                            const torch::Tensor& all_iou) const
    {
        const auto multi_masks = all_masks.slice(1, 1);
        const auto multi_iou = all_iou.slice(1, 1);
        const auto best = multi_iou.argmax(-1);
        const auto batch = torch::arange(multi_iou.size(0), best.options());
        const auto best_masks = multi_masks.index({batch, best}).unsqueeze(1);
        const auto best_iou = multi_iou.index({batch, best}).unsqueeze(1);
        const auto single_masks = all_masks.slice(1, 0, 1);
        const auto single_iou = all_iou.slice(1, 0, 1);
        const auto stable = stability_scores(single_masks) >= options.dynamic_multimask_stability_thresh();  // (B, 1)
        return {torch::where(stable.unsqueeze(-1).unsqueeze(-1).expand_as(single_masks), single_masks, best_masks),
                torch::where(stable.expand_as(single_iou), single_iou, best_iou)};
    }

    static torch::nn::ModuleList make_hypernetworks(const MaskDecoderOptions& o)
    {
        torch::nn::ModuleList list;
        const auto d = o.transformer_dim();
        for (std::int64_t i = 0; i <= o.num_multimask_outputs(); ++i)
            list->push_back(Mlp(MlpOptions(d, d, d / 8, 3)));
        return list;
    }
};
TORCH_MODULE(MaskDecoder);

}  // namespace vita::nn::sam2
