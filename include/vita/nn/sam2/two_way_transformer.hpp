#pragma once
/// @file
/// The two-way transformer of SAM's mask decoder (official `sam2/modeling/sam/transformer.py`):
/// `Attention` (with an internal downsampling of the embedding), `TwoWayAttentionBlock` and
/// `TwoWayTransformer`. LayerNorms use torch's default eps 1e-5 and the MLPs ReLU.

#include <cstdint>
#include <string>

#include <torch/torch.h>

#include <vita/core/check.hpp>
#include <vita/nn/sam2/mlp.hpp>
#include <vita/nn/sam2/utils.hpp>

namespace vita::nn::sam2 {

/// Options of `Attention`: `AttentionOptions(256, 8).downsample_rate(2)`.
struct AttentionOptions
{
    AttentionOptions(std::int64_t embedding_dim, std::int64_t num_heads)
        : embedding_dim_(embedding_dim), num_heads_(num_heads)
    {
    }
    TORCH_ARG(std::int64_t, embedding_dim);
    TORCH_ARG(std::int64_t, num_heads);         ///< must divide embedding_dim / downsample_rate
    TORCH_ARG(std::int64_t, downsample_rate) = 1;
    TORCH_ARG(std::int64_t, kv_in_dim) = 0;     ///< input channels of k and v; 0 = embedding_dim
};

/// Multi-head attention with projections to an internal dim D' = embedding_dim / downsample_rate:
/// \f[ \mathrm{out} = W_o\,\mathrm{merge}_h\big(\mathrm{softmax}(q_h k_h^\top/\sqrt{D'/h})\,v_h\big), \f]
/// q = W_q q_in, k = W_k k_in, v = W_v v_in (all with bias). No dropout (inference).
///
/// Shapes: q (B, Nq, embedding_dim), k and v (B, Nk, kv_in_dim) → (B, Nq, embedding_dim).
///
/// @code
/// vita::nn::sam2::Attention attn(vita::nn::sam2::AttentionOptions(256, 8).downsample_rate(2));
/// auto y = attn(tokens, image, image);
/// @endcode
class AttentionImpl : public torch::nn::Module
{
public:
    explicit AttentionImpl(const AttentionOptions& options)
        : options(options),
          q_proj(register_module("q_proj", torch::nn::Linear(options.embedding_dim(), internal_dim(options)))),
          k_proj(register_module("k_proj", torch::nn::Linear(kv_dim(options), internal_dim(options)))),
          v_proj(register_module("v_proj", torch::nn::Linear(kv_dim(options), internal_dim(options)))),
          out_proj(register_module("out_proj", torch::nn::Linear(internal_dim(options), options.embedding_dim())))
    {
        check_arg(options.num_heads() > 0 && internal_dim(options) % options.num_heads() == 0, "num_heads",
                  "must divide embedding_dim / downsample_rate = " + std::to_string(internal_dim(options)));
    }

    /// `allowed` (optional, boolean (Nq, Nk)): which keys each query may attend to (see
    /// `detail::attention`); undefined = all, the official computation.
    torch::Tensor forward(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v,
                          const torch::Tensor& allowed = {})
    {
        const auto heads = options.num_heads();
        const auto split = [heads](const torch::Tensor& x) {
            return x.view({x.size(0), x.size(1), heads, -1}).transpose(1, 2);  // (B, heads, N, hd)
        };
        const auto out = detail::attention(split(q_proj(q)), split(k_proj(k)), split(v_proj(v)), allowed);
        return out_proj(out.transpose(1, 2).reshape({q.size(0), q.size(1), -1}));
    }

    AttentionOptions options;
    torch::nn::Linear q_proj;
    torch::nn::Linear k_proj;
    torch::nn::Linear v_proj;
    torch::nn::Linear out_proj;

private:
    static std::int64_t internal_dim(const AttentionOptions& o)
    {
        check_arg(o.downsample_rate() > 0 && o.embedding_dim() % o.downsample_rate() == 0, "downsample_rate",
                  "must be positive and divide embedding_dim");
        return o.embedding_dim() / o.downsample_rate();
    }
    static std::int64_t kv_dim(const AttentionOptions& o) { return o.kv_in_dim() > 0 ? o.kv_in_dim() : o.embedding_dim(); }
};
TORCH_MODULE(Attention);

/// Options of `TwoWayAttentionBlock`: `TwoWayAttentionBlockOptions(256, 8).skip_first_layer_pe(true)`.
struct TwoWayAttentionBlockOptions
{
    TwoWayAttentionBlockOptions(std::int64_t embedding_dim, std::int64_t num_heads)
        : embedding_dim_(embedding_dim), num_heads_(num_heads)
    {
    }
    TORCH_ARG(std::int64_t, embedding_dim);
    TORCH_ARG(std::int64_t, num_heads);
    TORCH_ARG(std::int64_t, mlp_dim) = 2048;
    TORCH_ARG(std::int64_t, attention_downsample_rate) = 2;  ///< of both cross attentions
    TORCH_ARG(bool, skip_first_layer_pe) = false;           ///< layer 0: self-attention replaces the queries
};

/// Queries and keys after a two-way block or the whole transformer.
struct TwoWayOutput
{
    torch::Tensor queries;  ///< (B, T, D) tokens
    torch::Tensor keys;     ///< (B, h·w, D) image tokens
};

/// One two-way block (official `TwoWayAttentionBlock`), with P the query PE and K the key PE:
/// 1. q ← LN₁(q + SA(q+P, q+P, q)); with `skip_first_layer_pe`: q ← LN₁(SA(q, q, q)) (no residual);
/// 2. q ← LN₂(q + CA_{t→i}(q+P, k+K, k));
/// 3. q ← LN₃(q + MLP(q)) (ReLU);
/// 4. k ← LN₄(k + CA_{i→t}(k+K, q+P, q)).
///
/// Shapes: queries (B, T, D), keys (B, N, D), query_pe like queries, key_pe like keys.
/// `token_mask` (optional, boolean (T, T)) restricts the token self-attention of step 1 (row =
/// query token, column = key token, true = may attend); undefined = the official block.
///
/// @code
/// vita::nn::sam2::TwoWayAttentionBlock blk(vita::nn::sam2::TwoWayAttentionBlockOptions(256, 8));
/// auto [q, k] = blk(queries, keys, query_pe, key_pe);
/// @endcode
class TwoWayAttentionBlockImpl : public torch::nn::Module
{
public:
    explicit TwoWayAttentionBlockImpl(const TwoWayAttentionBlockOptions& o)
        : options(o),
          self_attn(register_module("self_attn", Attention(AttentionOptions(o.embedding_dim(), o.num_heads())))),
          norm1(register_module("norm1", torch::nn::LayerNorm(torch::nn::LayerNormOptions({o.embedding_dim()})))),
          cross_attn_token_to_image(register_module(
              "cross_attn_token_to_image",
              Attention(AttentionOptions(o.embedding_dim(), o.num_heads()).downsample_rate(o.attention_downsample_rate())))),
          norm2(register_module("norm2", torch::nn::LayerNorm(torch::nn::LayerNormOptions({o.embedding_dim()})))),
          mlp(register_module("mlp", Mlp(MlpOptions(o.embedding_dim(), o.mlp_dim(), o.embedding_dim(), 2)))),
          norm3(register_module("norm3", torch::nn::LayerNorm(torch::nn::LayerNormOptions({o.embedding_dim()})))),
          norm4(register_module("norm4", torch::nn::LayerNorm(torch::nn::LayerNormOptions({o.embedding_dim()})))),
          cross_attn_image_to_token(register_module(
              "cross_attn_image_to_token",
              Attention(AttentionOptions(o.embedding_dim(), o.num_heads()).downsample_rate(o.attention_downsample_rate()))))
    {
    }

    TwoWayOutput forward(torch::Tensor queries, torch::Tensor keys, const torch::Tensor& query_pe,
                         const torch::Tensor& key_pe, const torch::Tensor& token_mask = {})
    {
        if (options.skip_first_layer_pe()) {
            queries = self_attn(queries, queries, queries, token_mask);
        } else {
            const auto q = queries + query_pe;
            queries = queries + self_attn(q, q, queries, token_mask);
        }
        queries = norm1(queries);
        auto q = queries + query_pe;
        auto k = keys + key_pe;
        queries = norm2(queries + cross_attn_token_to_image(q, k, keys));
        queries = norm3(queries + mlp(queries));
        q = queries + query_pe;
        keys = norm4(keys + cross_attn_image_to_token(k, q, queries));
        return {queries, keys};
    }

    TwoWayAttentionBlockOptions options;
    Attention self_attn;
    torch::nn::LayerNorm norm1;
    Attention cross_attn_token_to_image;
    torch::nn::LayerNorm norm2;
    Mlp mlp;
    torch::nn::LayerNorm norm3;
    torch::nn::LayerNorm norm4;
    Attention cross_attn_image_to_token;
};
TORCH_MODULE(TwoWayAttentionBlock);

/// Options of `TwoWayTransformer`; the defaults are SAM2's (depth 2, 256, 8 heads, MLP 2048, rate 2).
struct TwoWayTransformerOptions
{
    TORCH_ARG(std::int64_t, depth) = 2;
    TORCH_ARG(std::int64_t, embedding_dim) = 256;
    TORCH_ARG(std::int64_t, num_heads) = 8;
    TORCH_ARG(std::int64_t, mlp_dim) = 2048;
    TORCH_ARG(std::int64_t, attention_downsample_rate) = 2;
};

/// The two-way transformer (official `TwoWayTransformer`): `depth` blocks (the first with
/// `skip_first_layer_pe`), the query PE being the original tokens at every layer, then
/// q ← LN(q + CA_{t→i}(q+P, k+K, k)).
///
/// Shapes: image_embedding (B, D, h, w), image_pe (B, D, h, w), point_embedding (B, T, D) →
/// queries (B, T, D), keys (B, h·w, D) (image tokens row-major, y outer). `token_mask` (optional,
/// boolean (T, T)) is passed to every block's token self-attention (ViTA's "without CMT"
/// ablation, <vita/nn/vita_model/vita_model.hpp>); undefined (the default) is the official transformer.
///
/// @code
/// vita::nn::sam2::TwoWayTransformer tr(vita::nn::sam2::TwoWayTransformerOptions{});
/// auto [hs, src] = tr(image_embedding, image_pe, tokens);
/// @endcode
class TwoWayTransformerImpl : public torch::nn::Module
{
public:
    explicit TwoWayTransformerImpl(const TwoWayTransformerOptions& o)
        : options(o),
          layers(register_module("layers", make_layers(o))),
          final_attn_token_to_image(register_module(
              "final_attn_token_to_image",
              Attention(AttentionOptions(o.embedding_dim(), o.num_heads()).downsample_rate(o.attention_downsample_rate())))),
          norm_final_attn(register_module("norm_final_attn",
                                          torch::nn::LayerNorm(torch::nn::LayerNormOptions({o.embedding_dim()}))))
    {
    }

    TwoWayOutput forward(const torch::Tensor& image_embedding, const torch::Tensor& image_pe,
                         const torch::Tensor& point_embedding, const torch::Tensor& token_mask = {})
    {
        check_tensor(image_embedding, "image_embedding", {"B", "D", "h", "w"});
        check_extent(image_embedding, "image_embedding", 1, "channel", options.embedding_dim());
        check_same_shape(shape_of(image_pe), "image_pe", shape_of(image_embedding), "image_embedding");
        check_tensor(point_embedding, "point_embedding", {"B", "T", "D"});
        check_extent(point_embedding, "point_embedding", 2, "last", options.embedding_dim());
        if (token_mask.defined())
            check_same_shape(shape_of(token_mask), "token_mask", shape_t{point_embedding.size(1), point_embedding.size(1)},
                             "(T, T) for T tokens");
        auto keys = image_embedding.flatten(2).permute({0, 2, 1});
        const auto key_pe = image_pe.flatten(2).permute({0, 2, 1});
        auto queries = point_embedding;
        for (const auto& layer : *layers) {
            auto out = layer->as<TwoWayAttentionBlock>()->forward(queries, keys, point_embedding, key_pe, token_mask);
            queries = std::move(out.queries);
            keys = std::move(out.keys);
        }
        const auto attn = final_attn_token_to_image(queries + point_embedding, keys + key_pe, keys);
        return {norm_final_attn(queries + attn), keys};
    }

    TwoWayTransformerOptions options;
    torch::nn::ModuleList layers;
    Attention final_attn_token_to_image;
    torch::nn::LayerNorm norm_final_attn;

private:
    static torch::nn::ModuleList make_layers(const TwoWayTransformerOptions& o)
    {
        torch::nn::ModuleList list;
        for (std::int64_t i = 0; i < o.depth(); ++i)
            list->push_back(TwoWayAttentionBlock(TwoWayAttentionBlockOptions(o.embedding_dim(), o.num_heads())
                                                     .mlp_dim(o.mlp_dim())
                                                     .attention_downsample_rate(o.attention_downsample_rate())
                                                     .skip_first_layer_pe(i == 0)));
        return list;
    }
};
TORCH_MODULE(TwoWayTransformer);

}  // namespace vita::nn::sam2
