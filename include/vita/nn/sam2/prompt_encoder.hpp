#pragma once
/// @file
/// SAM2's prompt encoder (official `sam2/modeling/sam/prompt_encoder.py: PromptEncoder`): points
/// and boxes become sparse tokens (random-Fourier PE plus a learned embedding per label), a mask
/// becomes a dense embedding (or the learned "no mask" embedding).

#include <cstdint>
#include <string>
#include <utility>

#include <torch/torch.h>

#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/nn/sam2/layer_norm_2d.hpp>
#include <vita/nn/sam2/position_encoding.hpp>
#include <vita/nn/sam2/utils.hpp>

namespace vita::nn::sam2 {

/// Options of `PromptEncoder`: `PromptEncoderOptions(256, {64, 64}, {1024, 1024})` for S = 1024.
struct PromptEncoderOptions
{
    PromptEncoderOptions(std::int64_t embed_dim, size_hw image_embedding_size, size_hw input_image_size)
        : embed_dim_(embed_dim), image_embedding_size_(image_embedding_size), input_image_size_(input_image_size)
    {
    }
    TORCH_ARG(std::int64_t, embed_dim);                                       ///< D, even
    TORCH_ARG(size_hw, image_embedding_size);  ///< (h, w) = (S/16, S/16)
    TORCH_ARG(size_hw, input_image_size);      ///< (H, W) = (S, S), pixels
    TORCH_ARG(std::int64_t, mask_in_chans) = 16;                              ///< divisible by 4
};

/// The prompts of one call; an undefined tensor means "none" (the official `None`).
struct Prompts
{
    torch::Tensor point_coords;  ///< (B, N, 2) as (x, y) in input-image pixels (0..S)
    torch::Tensor point_labels;  ///< (B, N): 1 positive, 0 negative, 2/3 box corners, −1 padding
    torch::Tensor boxes;         ///< (B, 4) as (x0, y0, x1, y1) in input-image pixels
    torch::Tensor masks;         ///< (B, 1, 4h, 4w) mask logits
};

/// Sparse and dense prompt embeddings.
struct PromptEmbeddings
{
    torch::Tensor sparse;  ///< (B, N', D), N' = N (+1 padding point without boxes) (+2 per box)
    torch::Tensor dense;   ///< (B, D, h, w)
};

/// The prompt encoder. A point p (pixels) with label l becomes
/// \f$\mathrm{pe}((p + 0.5)/(W, H)) + e_l\f$ for l ∈ {0, 1, 2, 3}; label −1 becomes
/// `not_a_point_embed` (the PE is *replaced*). Without boxes, a padding point (0, 0) with label −1
/// is appended to the points. A box gives its two corners with e₂ and e₃. A mask goes through
/// `mask_downscaling` = Conv(1→c/4, 2, s2), LN2d, GELU, Conv(c/4→c, 2, s2), LN2d, GELU, Conv(c→D, 1);
/// without one the dense embedding is `no_mask_embed` broadcast to (B, D, h, w). B is taken from
/// the points, else the boxes, else the mask, else 1.
///
/// `pe_layer.positional_encoding_gaussian_matrix` is a buffer drawn at construction: load it.
///
/// @code
/// vita::nn::sam2::PromptEncoder enc(vita::nn::sam2::PromptEncoderOptions(256, {32, 32}, {512, 512}));
/// auto emb = enc({torch::tensor({{{100.f, 200.f}}}), torch::tensor({{1}}), {}, {}});
/// @endcode
class PromptEncoderImpl : public torch::nn::Module
{
public:
    explicit PromptEncoderImpl(const PromptEncoderOptions& o)
        : options(o),
          pe_layer(register_module("pe_layer", PositionEmbeddingRandom(o.embed_dim() / 2))),
          point_embeddings(register_module("point_embeddings", make_point_embeddings(o))),
          not_a_point_embed(register_module("not_a_point_embed", torch::nn::Embedding(1, o.embed_dim()))),
          mask_downscaling(register_module("mask_downscaling", make_mask_downscaling(o))),
          no_mask_embed(register_module("no_mask_embed", torch::nn::Embedding(1, o.embed_dim())))
    {
    }

    PromptEmbeddings forward(const Prompts& prompts)
    {
        const auto d = options.embed_dim();
        const auto [h, w] = options.image_embedding_size();
        const bool has_points = prompts.point_coords.defined();
        const bool has_boxes = prompts.boxes.defined();
        const bool has_masks = prompts.masks.defined();
        const auto b = has_points ? prompts.point_coords.size(0)
                       : has_boxes ? prompts.boxes.size(0)
                       : has_masks ? prompts.masks.size(0)
                                   : std::int64_t{1};
        auto sparse = torch::empty({b, 0, d}, weight_options());
        if (has_points)
            sparse = torch::cat({sparse, embed_points(prompts.point_coords, prompts.point_labels, !has_boxes)}, 1);
        if (has_boxes)
            sparse = torch::cat({sparse, embed_boxes(prompts.boxes)}, 1);
        torch::Tensor dense;
        if (has_masks) {
            check_tensor(prompts.masks, "masks", {"B", "1", "4h", "4w"});
            check_same_shape(shape_of(prompts.masks), "masks", shape_t{b, 1, 4 * h, 4 * w}, "(B, 1, 4h, 4w)");
            dense = mask_downscaling->forward(prompts.masks);
        } else {
            dense = no_mask_embed->weight.reshape({1, -1, 1, 1}).expand({b, -1, h, w});
        }
        return {sparse, dense};
    }

    /// The (1, D, h, w) encoding of the image-embedding grid (official `get_dense_pe`).
    torch::Tensor get_dense_pe() const
    {
        const auto [h, w] = options.image_embedding_size();
        return pe_layer->grid(h, w).unsqueeze(0);
    }

    PromptEncoderOptions options;
    PositionEmbeddingRandom pe_layer;
    torch::nn::ModuleList point_embeddings;  ///< 4 × Embedding(1, D): negative, positive, box corners
    torch::nn::Embedding not_a_point_embed;
    torch::nn::Sequential mask_downscaling;
    torch::nn::Embedding no_mask_embed;

private:
    torch::TensorOptions weight_options() const { return no_mask_embed->weight.options(); }

    torch::Tensor point_embedding(std::size_t i) const
    {
        return point_embeddings->ptr(i)->as<torch::nn::Embedding>()->weight;
    }

    torch::Tensor embed_points(const torch::Tensor& coords, const torch::Tensor& labels, bool pad) const
    {
        check_tensor(coords, "point_coords", {"B", "N", "2"});
        check_extent(coords, "point_coords", 2, "last", 2);
        check_tensor(labels, "point_labels", {"B", "N"});
        check_same_shape(shape_of(labels), "point_labels", shape_t{coords.size(0), coords.size(1)}, "(B, N) of point_coords");
        auto points = coords.to(torch::kFloat32) + 0.5;
        auto lab = labels;
        if (pad) {
            points = torch::cat({points, torch::zeros({points.size(0), 1, 2}, points.options())}, 1);
            lab = torch::cat({lab, -torch::ones({lab.size(0), 1}, lab.options())}, 1);
        }
        auto pe = pe_layer->encode_pixels(points, options.input_image_size());
        pe = torch::where((lab == -1).unsqueeze(-1), torch::zeros_like(pe) + not_a_point_embed->weight, pe);
        for (std::size_t i = 0; i < 4; ++i)
            pe = torch::where((lab == static_cast<std::int64_t>(i)).unsqueeze(-1), pe + point_embedding(i), pe);
        return pe;
    }

    torch::Tensor embed_boxes(const torch::Tensor& boxes) const
    {
        check_tensor(boxes, "boxes", {"B", "4"});
        check_extent(boxes, "boxes", 1, "last", 4);
        const auto corners = pe_layer->encode_pixels((boxes.to(torch::kFloat32) + 0.5).reshape({-1, 2, 2}),
                                                     options.input_image_size());
        return corners + torch::stack({point_embedding(2)[0], point_embedding(3)[0]}, 0);
    }

    static torch::nn::ModuleList make_point_embeddings(const PromptEncoderOptions& o)
    {
        check_arg(o.embed_dim() > 0 && o.embed_dim() % 2 == 0, "embed_dim", "must be positive and even");
        torch::nn::ModuleList list;
        for (int i = 0; i < 4; ++i)
            list->push_back(torch::nn::Embedding(1, o.embed_dim()));
        return list;
    }

    static torch::nn::Sequential make_mask_downscaling(const PromptEncoderOptions& o)
    {
        check_arg(o.mask_in_chans() > 0 && o.mask_in_chans() % 4 == 0, "mask_in_chans", "must be a positive multiple of 4");
        using torch::nn::Conv2d;
        using torch::nn::Conv2dOptions;
        const auto c = o.mask_in_chans();
        return torch::nn::Sequential(Conv2d(Conv2dOptions(1, c / 4, 2).stride(2)), LayerNorm2d(c / 4), torch::nn::GELU(),
                                     Conv2d(Conv2dOptions(c / 4, c, 2).stride(2)), LayerNorm2d(c), torch::nn::GELU(),
                                     Conv2d(Conv2dOptions(c, o.embed_dim(), 1)));
    }
};
TORCH_MODULE(PromptEncoder);

}  // namespace vita::nn::sam2
