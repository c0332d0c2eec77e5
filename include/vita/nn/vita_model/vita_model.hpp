#pragma once
/// @file
/// The ViTA model (paper Sec. III, Fig. 2), composed of the SAM2 port's pieces: SAM2's image
/// path, the two-way transformer as Cross-Modal Transformer over learnable prompt, semantic and
/// geometric tokens, SAM2's upscaling and one hypernetwork MLP per token, and the training-only
/// auxiliary depth head.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <torch/torch.h>

#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/nn/sam2/fpn_neck.hpp>
#include <vita/nn/sam2/hiera.hpp>
#include <vita/nn/sam2/image_encoder.hpp>
#include <vita/nn/sam2/mask_decoder.hpp>
#include <vita/nn/sam2/mlp.hpp>
#include <vita/nn/sam2/position_encoding.hpp>
#include <vita/nn/sam2/sam2_image_model.hpp>
#include <vita/nn/sam2/two_way_transformer.hpp>
#include <vita/nn/sam2/utils.hpp>
#include <vita/nn/vita_model/depth_head.hpp>
#include <vita/nn/vita_model/options.hpp>

namespace vita::nn::vita_model {

/// What `VitaModel::forward` returns.
struct VitaOutput
{
    torch::Tensor semantic_logits;   ///< M: (B, K_s, S/4, S/4), token order con, neu, agg
    torch::Tensor geometric_logits;  ///< G: (B, K_g, S/4, S/4), R_c = σ(G_c), order slope, elev; undefined when K_g = 0
    torch::Tensor aux_depth;         ///< (B, S/4, S/4) relative depth; only in training mode with the aux head, else undefined
};

/// The ViTA model.
///
/// 1. Image path, exactly SAM2's (`Sam2ImageModel::encode_image`): Hiera trunk + FPN neck
///    (levels of strides 4, 8, 16), conv_s0/conv_s1 on levels 0/1, E = level 2 + no_mem_embed.
/// 2. Cross-Modal Transformer (Sec. III-B, Eq. for Q): the query sequence
///    \f$Q = [\mathbf{q}^{p}_{1..N_p};\ \mathbf{q}^{s}_{1..K_s};\ \mathbf{q}^{g}_{1..K_g}]\f$, learnable
///    (N(0, 1) like `nn.Embedding`), no user prompt; keys/values E + the dense no-mask embedding,
///    with SAM2's random-Fourier dense positional encoding (any resolution). (Q', U₀) = TwoWay(E, PE, Q).
///    `cross_modal` decides how the groups share it (see `vita::nn::vita_model::cross_modal`).
/// 3. Heads (Sec. III-C, III-E): U = SAM2's upscaling of the image tokens with the high-res skips
///    (B, D/8, S/4, S/4); \f$\mathbf{M}_k = \mathrm{MLP}_k(\mathbf{q}'_k)\cdot U\f$ per semantic token
///    and \f$\mathbf{G}_c = \mathrm{MLP}_c(\mathbf{q}'_c)\cdot U\f$ per geometric token
///    (\f$\mathbf{R}_c = \sigma(\mathbf{G}_c)\f$), each MLP SAM2's 3-layer hypernetwork (D → D → D → D/8).
///    No IoU or object-score head.
/// 4. The auxiliary depth head on the FPN levels (training only, `aux_depth`).
///
/// Submodule names follow SAM2 where the piece is SAM2's: `image_encoder.trunk.*`,
/// `image_encoder.neck.*`, `no_mem_embed`, `conv_s0`, `conv_s1`, `pe_layer.*`, `no_mask_embed`,
/// `transformer.*`, `output_upscaling.*`; ViTA's own: `prompt_tokens`, `semantic_tokens`,
/// `geometric_tokens`, `semantic_mlps.{k}`, `geometric_mlps.{c}`, `depth_head.*` (and
/// `dense_embed`, `dense_pe` with the learned dense embedding).
///
/// Shapes: x (B, 3, S, S), normalised as <vita/nn/sam2/transforms.hpp> does. Bad input throws
/// `vita::shape_error` naming the argument.
///
/// @code
/// vita::nn::vita_model::VitaModel model(vita::nn::vita_model::vita_model_options(vita::nn::sam2::model_size::base_plus, 512));
/// auto out = model(x);   // out.semantic_logits (B, 3, 128, 128)
/// @endcode
class VitaModelImpl : public torch::nn::Module
{
public:
    explicit VitaModelImpl(const VitaModelOptions& o)
        : options(checked(o)),
          image_encoder(register_module("image_encoder",
                                        sam2::ImageEncoder(sam2::Hiera(o.trunk()), sam2::FpnNeck(o.neck()), 1))),
          conv_s0(register_module("conv_s0", torch::nn::Conv2d(torch::nn::Conv2dOptions(o.hidden_dim(), o.hidden_dim() / 8, 1)))),
          conv_s1(register_module("conv_s1", torch::nn::Conv2d(torch::nn::Conv2dOptions(o.hidden_dim(), o.hidden_dim() / 4, 1)))),
          pe_layer(register_module("pe_layer", sam2::PositionEmbeddingRandom(o.hidden_dim() / 2))),
          transformer(register_module("transformer", sam2::TwoWayTransformer(o.transformer()))),
          output_upscaling(register_module("output_upscaling", sam2::make_output_upscaling(o.hidden_dim()))),
          semantic_mlps(register_module("semantic_mlps", make_mlps(o, o.semantic_tokens()))),
          geometric_mlps(register_module("geometric_mlps", make_mlps(o, o.geometric_tokens())))
    {
        if (o.aux_depth())
            depth_head = register_module("depth_head",
                                         AuxDepthHead(AuxDepthHeadOptions(o.hidden_dim()).channels(o.aux_depth_channels())));
        reset();
    }

    /// Creates the learned tokens and embeddings: `no_mem_embed` zeros (SAM2's learned value
    /// comes from a checkpoint), tokens and dense embeddings N(0, 1) (as `nn.Embedding` and
    /// GeNIE's randn maps). With `freeze_encoder`, trunk and neck stop requiring gradients.
    void reset()
    {
        const auto d = options.hidden_dim();
        no_mem_embed = register_parameter("no_mem_embed", torch::zeros({1, 1, d}));
        prompt_tokens = register_module("prompt_tokens", torch::nn::Embedding(options.prompt_tokens(), d));
        semantic_tokens = register_module("semantic_tokens", torch::nn::Embedding(options.semantic_tokens(), d));
        if (options.geometric_tokens() > 0)
            geometric_tokens = register_module("geometric_tokens", torch::nn::Embedding(options.geometric_tokens(), d));
        const auto e = embedding_side();
        if (options.dense_embedding() == vita_model::dense_embedding::learned) {
            dense_embed = register_parameter("dense_embed", torch::randn({1, d, e, e}));
            dense_pe = register_parameter("dense_pe", torch::randn({1, d, e, e}));
        } else {
            no_mask_embed = register_module("no_mask_embed", torch::nn::Embedding(1, d));
        }
        if (options.freeze_encoder())
            for (auto& p : image_encoder->parameters())
                p.set_requires_grad(false);
    }

    /// The image path: x (B, 3, S, S) → SAM2's per-image features (identical to
    /// `Sam2ImageModel::encode_image` with the same weights).
    sam2::Sam2ImageFeatures encode_image(const torch::Tensor& x)
    {
        sam2::check_tensor(x, "x", {"B", "3", "S", "S"});
        check_same_shape(sam2::shape_of(x), "x", shape_t{x.size(0), 3, options.image_size(), options.image_size()},
                         "(B, 3, image_size, image_size)");
        auto enc = image_encoder(x);
        sam2::Sam2ImageFeatures f;
        f.high_res_feats = {conv_s0(enc.backbone_fpn[0]), conv_s1(enc.backbone_fpn[1])};
        f.image_embed = enc.backbone_fpn[2] + no_mem_embed.view({1, -1, 1, 1});
        f.backbone_fpn = std::move(enc.backbone_fpn);
        f.vision_pos_enc = std::move(enc.vision_pos_enc);
        return f;
    }

    /// The CMT and the heads on encoded features; `aux_depth` in training mode.
    VitaOutput decode(const sam2::Sam2ImageFeatures& f)
    {
        const auto d = options.hidden_dim();
        const auto e = embedding_side();
        sam2::check_tensor(f.image_embed, "image_embed", {"B", "D", "h", "w"});
        check_same_shape(sam2::shape_of(f.image_embed), "image_embed", shape_t{f.image_embed.size(0), d, e, e},
                         "(B, hidden_dim, image_size/16, image_size/16)");
        const auto b = f.image_embed.size(0);
        const auto src = f.image_embed + dense_input();
        const auto pe = dense_positional_encoding().expand({b, -1, -1, -1});
        const auto batch = [b](const torch::Tensor& w) { return w.unsqueeze(0).expand({b, -1, -1}); };
        const auto prompts = batch(prompt_tokens->weight);
        const auto semantic = batch(semantic_tokens->weight);
        const auto np = options.prompt_tokens(), ks = options.semantic_tokens(), kg = options.geometric_tokens();

        VitaOutput out;
        if (kg == 0 || options.cross_modal() != vita_model::cross_modal::separate) {
            auto tokens = kg == 0 ? torch::cat({prompts, semantic}, 1)
                                  : torch::cat({prompts, semantic, batch(geometric_tokens->weight)}, 1);
            const auto mask = options.cross_modal() == vita_model::cross_modal::masked ? token_mask(tokens.options().device())
                                                                                   : torch::Tensor{};
            auto [hs, keys] = transformer(src, pe, tokens, mask);
            const auto u = upscaled(keys, f, b);
            out.semantic_logits = masks(semantic_mlps, hs.slice(1, np, np + ks), u);
            if (kg > 0)
                out.geometric_logits = masks(geometric_mlps, hs.slice(1, np + ks, np + ks + kg), u);
        } else {
            auto [hs_s, keys_s] = transformer(src, pe, torch::cat({prompts, semantic}, 1));
            out.semantic_logits = masks(semantic_mlps, hs_s.slice(1, np, np + ks), upscaled(keys_s, f, b));
            auto [hs_g, keys_g] = transformer(src, pe, torch::cat({prompts, batch(geometric_tokens->weight)}, 1));
            out.geometric_logits = masks(geometric_mlps, hs_g.slice(1, np, np + kg), upscaled(keys_g, f, b));
        }
        if (depth_head && is_training())
            out.aux_depth = depth_head(f.backbone_fpn);
        return out;
    }

    /// `decode(encode_image(x))`.
    VitaOutput forward(const torch::Tensor& x) { return decode(encode_image(x)); }

    /// The (T, T) boolean self-attention mask of `cross_modal::masked`, T = N_p + K_s + K_g: true
    /// everywhere except between a semantic and a geometric token (both directions).
    torch::Tensor token_mask(torch::Device device = torch::kCPU) const
    {
        const auto np = options.prompt_tokens(), ks = options.semantic_tokens(), kg = options.geometric_tokens();
        auto m = torch::ones({np + ks + kg, np + ks + kg}, torch::TensorOptions().dtype(torch::kBool).device(device));
        m.slice(0, np, np + ks).slice(1, np + ks).fill_(false);
        m.slice(0, np + ks).slice(1, np, np + ks).fill_(false);
        return m;
    }

    /// Side of the image embedding: image_size / 16.
    std::int64_t embedding_side() const { return options.image_size() / 16; }

    VitaModelOptions options;
    sam2::ImageEncoder image_encoder;
    torch::nn::Conv2d conv_s0;
    torch::nn::Conv2d conv_s1;
    sam2::PositionEmbeddingRandom pe_layer;          ///< SAM2's dense PE (buffer, from a checkpoint)
    sam2::TwoWayTransformer transformer;             ///< the Cross-Modal Transformer
    torch::nn::Sequential output_upscaling;
    torch::nn::ModuleList semantic_mlps;             ///< K_s hypernetwork MLPs
    torch::nn::ModuleList geometric_mlps;            ///< K_g hypernetwork MLPs
    AuxDepthHead depth_head{nullptr};                ///< with aux_depth
    torch::Tensor no_mem_embed;
    torch::nn::Embedding prompt_tokens{nullptr};     ///< (N_p, D)
    torch::nn::Embedding semantic_tokens{nullptr};   ///< (K_s, D)
    torch::nn::Embedding geometric_tokens{nullptr};  ///< (K_g, D), with K_g > 0
    torch::nn::Embedding no_mask_embed{nullptr};     ///< with dense_embedding::no_mask
    torch::Tensor dense_embed;                       ///< (1, D, S/16, S/16), with dense_embedding::learned
    torch::Tensor dense_pe;                          ///< (1, D, S/16, S/16), with dense_embedding::learned

private:
    static const VitaModelOptions& checked(const VitaModelOptions& o)
    {
        o.check();
        return o;
    }

    torch::Tensor dense_input() const
    {
        if (options.dense_embedding() == vita_model::dense_embedding::learned)
            return dense_embed;
        return no_mask_embed->weight.view({1, -1, 1, 1});
    }

    torch::Tensor dense_positional_encoding() const
    {
        if (options.dense_embedding() == vita_model::dense_embedding::learned)
            return dense_pe;
        return pe_layer->grid(embedding_side(), embedding_side()).unsqueeze(0);
    }

    torch::Tensor upscaled(const torch::Tensor& keys, const sam2::Sam2ImageFeatures& f, std::int64_t b)
    {
        const auto e = embedding_side();
        return sam2::upscale(output_upscaling, keys.transpose(1, 2).reshape({b, options.hidden_dim(), e, e}),
                             f.high_res_feats);
    }

    /// Token k through its hypernetwork, inner product with U: (B, K, D) × (B, D/8, H, W) → (B, K, H, W).
    static torch::Tensor masks(const torch::nn::ModuleList& mlps, const torch::Tensor& tokens, const torch::Tensor& u)
    {
        std::vector<torch::Tensor> hyper;
        for (std::int64_t k = 0; k < tokens.size(1); ++k)
            hyper.push_back(mlps->ptr<sam2::MlpImpl>(static_cast<std::size_t>(k))->forward(tokens.select(1, k)));
        const auto b = u.size(0), c = u.size(1), h = u.size(2), w = u.size(3);
        return torch::matmul(torch::stack(hyper, 1), u.reshape({b, c, h * w})).view({b, -1, h, w});
    }

    static torch::nn::ModuleList make_mlps(const VitaModelOptions& o, std::int64_t n)
    {
        torch::nn::ModuleList list;
        const auto d = o.hidden_dim();
        for (std::int64_t i = 0; i < n; ++i)
            list->push_back(sam2::Mlp(sam2::MlpOptions(d, d, d / 8, 3)));
        return list;
    }
};
TORCH_MODULE(VitaModel);

}  // namespace vita::nn::vita_model
