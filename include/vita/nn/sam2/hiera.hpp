#pragma once
/// @file
/// The Hiera trunk of SAM2's image encoder (official `sam2/modeling/backbones/hieradet.py` and
/// `backbones/utils.py`): patch embedding, windowed position embedding, and a stack of
/// `MultiScaleBlock`s with windowed or global attention and query pooling at stage transitions.
///
/// Layout: everything between the patch embedding and the outputs runs channels-last
/// (B, H, W, C), as the reference does; the outputs are NCHW views of it.
///
/// Reference: C. Ryali et al., "Hiera: A Hierarchical Vision Transformer without the
/// Bells-and-Whistles", ICML 2023; D. Bolya et al., "Window Attention is Bugged: How not to
/// Interpolate Position Embeddings", ICLR 2024 (the windowed position embedding).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <string>
#include <tuple>
#include <vector>

#include <c10/util/Optional.h>
#include <torch/torch.h>

#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/nn/sam2/mlp.hpp>
#include <vita/nn/sam2/utils.hpp>

namespace vita::nn::sam2 {

namespace detail {

/// Max pooling with kernel = stride = (sh, sw) over the H, W axes of a (..., H, W, C) tensor with
/// `ceil_mode=false` (trailing rows/columns that do not fill a window are dropped), as the official
/// `do_pool` (`nn.MaxPool2d` on the NCHW permutation). LibTorch's max_pool2d on the channels-last
/// view of the (N, H, W, C) memory, with no copy to NCHW: at stage 2 of B+ at 512² (1, 128, 128,
/// 224) it took 0.7 ms against 19 ms for the same pooling as an `amax` over a (h, s, w, s) view
/// (one core, 2026-12-22).
inline torch::Tensor max_pool_hw(const torch::Tensor& x, std::int64_t sh, std::int64_t sw)
{
    const auto d = x.dim();
    const auto h = x.size(d - 3), w = x.size(d - 2), c = x.size(d - 1);
    const auto nchw = x.reshape({-1, h, w, c}).permute({0, 3, 1, 2});
    auto sizes = x.sizes().vec();
    sizes[d - 3] = h / sh;
    sizes[d - 2] = w / sw;
    return torch::max_pool2d(nchw, {sh, sw}, {sh, sw}).permute({0, 2, 3, 1}).reshape(sizes);
}

/// Pads (B, H, W, C) at the bottom/right to multiples of `ws` and splits it into
/// (B·nWin, ws, ws, C) windows, ordered row-major over the window grid, tokens row-major inside a
/// window (official `window_partition`). Padded tokens are zeros, or `pad_value` (C) when given.
inline std::tuple<torch::Tensor, std::int64_t, std::int64_t> window_partition(const torch::Tensor& x, std::int64_t ws,
                                                                              const torch::Tensor& pad_value = {})
{
    const auto b = x.size(0), h = x.size(1), w = x.size(2), c = x.size(3);
    const auto hp = (h + ws - 1) / ws * ws;
    const auto wp = (w + ws - 1) / ws * ws;
    auto padded = x;
    if (hp != h || wp != w) {
        if (pad_value.defined()) {
            padded = pad_value.expand({b, hp, wp, c}).clone(at::MemoryFormat::Contiguous);
            padded.slice(1, 0, h).slice(2, 0, w).copy_(x);
        } else {
            padded = torch::constant_pad_nd(x, {0, 0, 0, wp - w, 0, hp - h});
        }
    }
    auto windows = padded.view({b, hp / ws, ws, wp / ws, ws, c}).permute({0, 1, 3, 2, 4, 5}).reshape({-1, ws, ws, c});
    return {windows, hp, wp};
}

/// Inverse of `window_partition` for windows of side `ws` tiling an (hp, wp) map, cropped to (h, w).
inline torch::Tensor window_unpartition(const torch::Tensor& windows, std::int64_t ws, std::int64_t hp,
                                        std::int64_t wp, std::int64_t h, std::int64_t w)
{
    const auto b = windows.size(0) / (hp / ws * (wp / ws));
    auto x = windows.view({b, hp / ws, wp / ws, ws, ws, -1}).permute({0, 1, 3, 2, 4, 5}).reshape({b, hp, wp, -1});
    if (hp > h || wp > w)
        x = x.slice(1, 0, h).slice(2, 0, w);
    return x;
}

}  // namespace detail

/// Options of `MultiScaleAttention`: `MultiScaleAttentionOptions(112, 224, 4).q_stride(2)`.
struct MultiScaleAttentionOptions
{
    MultiScaleAttentionOptions(std::int64_t dim, std::int64_t dim_out, std::int64_t num_heads)
        : dim_(dim), dim_out_(dim_out), num_heads_(num_heads)
    {
    }
    TORCH_ARG(std::int64_t, dim);        ///< input channels
    TORCH_ARG(std::int64_t, dim_out);    ///< output channels; divisible by num_heads
    TORCH_ARG(std::int64_t, num_heads);  ///< head dim = dim_out / num_heads
    TORCH_ARG(c10::optional<torch::ExpandingArray<2>>, q_stride) = c10::nullopt;  ///< max-pool the queries
};

/// Multi-head self-attention over a (B, H, W, C) map whose queries may be max-pooled
/// (official `MultiScaleAttention`).
///
/// `qkv` = Linear(dim → 3·dim_out), its outputs laid out [3][heads][head_dim]; with `q_stride`
/// the queries are max-pooled over (H, W) (keys and values keep every token); then per head
/// softmax(q kᵀ/√d) v, heads merged head-major, and `proj` = Linear(dim_out → dim_out).
///
/// Shapes: x (B, H, W, dim) → (B, H/s, W/s, dim_out), s the q stride (1 without pooling).
///
/// @code
/// vita::nn::sam2::MultiScaleAttention attn(vita::nn::sam2::MultiScaleAttentionOptions(112, 112, 2));
/// auto y = attn(torch::randn({4, 8, 8, 112}));
/// @endcode
class MultiScaleAttentionImpl : public torch::nn::Module
{
public:
    explicit MultiScaleAttentionImpl(const MultiScaleAttentionOptions& options)
        : options(options),
          qkv(register_module("qkv", torch::nn::Linear(options.dim(), 3 * options.dim_out()))),
          proj(register_module("proj", torch::nn::Linear(options.dim_out(), options.dim_out())))
    {
        check_arg(options.num_heads() > 0 && options.dim_out() % options.num_heads() == 0, "num_heads",
                  "must divide dim_out = " + std::to_string(options.dim_out()));
    }

    torch::Tensor forward(const torch::Tensor& x) { return detail::linear(proj, attend(detail::linear(qkv, x))); }

    /// The attention between the projections: qkv(x) (B, H, W, 3·dim_out) → (B, H/s, W/s, dim_out),
    /// to which `proj` is still to be applied (it acts per token, so it commutes with cropping).
    torch::Tensor attend(const torch::Tensor& qkv_out) const
    {
        const auto b = qkv_out.size(0);
        auto h = qkv_out.size(1), w = qkv_out.size(2);
        const auto heads = options.num_heads();
        const auto hd = options.dim_out() / heads;
        // (3, B, heads, H, W, hd): one copy; q, k and v are then contiguous slices.
        const auto t = qkv_out.view({b, h, w, 3, heads, hd}).permute({3, 0, 4, 1, 2, 5}).contiguous();
        auto q = t[0];
        if (options.q_stride()) {
            const auto& s = *options.q_stride();
            q = detail::max_pool_hw(q, (*s)[0], (*s)[1]);
            h = q.size(2);
            w = q.size(3);
        }
        const auto out = detail::attention(q.reshape({b, heads, h * w, hd}), t[1].view({b, heads, -1, hd}),
                                           t[2].view({b, heads, -1, hd}));
        return out.view({b, heads, h, w, hd}).permute({0, 2, 3, 1, 4}).reshape({b, h, w, heads * hd});
    }

    MultiScaleAttentionOptions options;
    torch::nn::Linear qkv;
    torch::nn::Linear proj;
};
TORCH_MODULE(MultiScaleAttention);

/// Options of `MultiScaleBlock`: `MultiScaleBlockOptions(112, 224, 4).window_size(8).q_stride(2)`.
struct MultiScaleBlockOptions
{
    MultiScaleBlockOptions(std::int64_t dim, std::int64_t dim_out, std::int64_t num_heads)
        : dim_(dim), dim_out_(dim_out), num_heads_(num_heads)
    {
    }
    TORCH_ARG(std::int64_t, dim);
    TORCH_ARG(std::int64_t, dim_out);
    TORCH_ARG(std::int64_t, num_heads);
    TORCH_ARG(double, mlp_ratio) = 4.0;  ///< MLP hidden = int(dim_out * mlp_ratio)
    TORCH_ARG(c10::optional<torch::ExpandingArray<2>>, q_stride) = c10::nullopt;  ///< query pooling
    TORCH_ARG(std::int64_t, window_size) = 0;  ///< attention window side; 0 = global attention
};

/// One Hiera block (official `MultiScaleBlock`), x (B, H, W, dim) → (B, H/s, W/s, dim_out):
/// \f[ \hat x = \mathrm{LN}_1(x),\quad
///     y = r(x) + \mathrm{unwin}(\mathrm{attn}(\mathrm{win}(\hat x))),\quad
///     \mathrm{out} = y + \mathrm{MLP}(\mathrm{LN}_2(y)), \f]
/// with r(x) = x, or maxpool(proj(\f$\hat x\f$)) when the channels change (the residual starts
/// from the *normalised* input). Windows are zero-padded after norm1 and the padded tokens take
/// part in attention unmasked; with query pooling the output windows have side ws / s and the
/// un-partition targets the pooled shortcut's size. LayerNorm eps 1e-6, exact GELU.
///
/// @code
/// vita::nn::sam2::MultiScaleBlock blk(vita::nn::sam2::MultiScaleBlockOptions(112, 112, 2).window_size(8));
/// auto y = blk(torch::randn({1, 128, 128, 112}));
/// @endcode
class MultiScaleBlockImpl : public torch::nn::Module
{
public:
    explicit MultiScaleBlockImpl(const MultiScaleBlockOptions& options)
        : options(options),
          norm1(register_module("norm1", make_norm(options.dim()))),
          attn(register_module("attn", MultiScaleAttention(MultiScaleAttentionOptions(options.dim(), options.dim_out(),
                                                                                      options.num_heads())
                                                               .q_stride(options.q_stride())))),
          norm2(register_module("norm2", make_norm(options.dim_out()))),
          mlp(register_module("mlp", Mlp(MlpOptions(options.dim_out(),
                                                    static_cast<std::int64_t>(options.dim_out() * options.mlp_ratio()),
                                                    options.dim_out(), 2)
                                             .act(activation::gelu))))
    {
        if (options.dim() != options.dim_out())
            proj = register_module("proj", torch::nn::Linear(options.dim(), options.dim_out()));
        if (const auto& s = options.q_stride()) {
            check_arg((**s)[0] > 0 && (**s)[0] == (**s)[1], "q_stride",
                      "must be square and positive (the reference un-partitions with q_stride[0] on both axes)");
            check_arg(options.window_size() > 0 && options.window_size() % (**s)[0] == 0, "window_size",
                      "of a query-pooling block must be a positive multiple of q_stride, got " +
                          std::to_string(options.window_size()));
            check_arg(options.dim() != options.dim_out(), "dim_out",
                      "of a query-pooling block must differ from dim (the pooled residual needs proj)");
        }
        check_arg(options.window_size() >= 0, "window_size", "must be >= 0");
    }

    torch::Tensor forward(const torch::Tensor& x)
    {
        const auto xn = norm1(x);
        auto shortcut = x;
        if (proj) {
            shortcut = detail::linear(proj, xn);
            if (const auto& s = options.q_stride())
                shortcut = detail::max_pool_hw(shortcut, (**s)[0], (**s)[1]);
        }
        torch::Tensor y;
        if (const auto ws = options.window_size(); ws > 0) {
            // qkv runs on the real tokens only; a zero-padded token's qkv is exactly the bias, so
            // the windows are padded with it: the same keys and values as the reference, with
            // no GEMM rows spent on padding. proj runs after the crop for the same reason.
            auto [windows, hp, wp] = detail::window_partition(detail::linear(attn->qkv, xn), ws, attn->qkv->bias);
            auto out_ws = ws;
            auto h = xn.size(1), w = xn.size(2);
            if (const auto& s = options.q_stride()) {
                out_ws = ws / (**s)[0];
                h = shortcut.size(1);
                w = shortcut.size(2);
                hp = (h + out_ws - 1) / out_ws * out_ws;
                wp = (w + out_ws - 1) / out_ws * out_ws;
            }
            y = shortcut + detail::linear(attn->proj, detail::window_unpartition(attn->attend(windows), out_ws, hp, wp, h, w));
        } else {
            y = shortcut + attn(xn);
        }
        return y + mlp(norm2(y));
    }

    MultiScaleBlockOptions options;
    torch::nn::LayerNorm norm1;
    MultiScaleAttention attn;
    torch::nn::LayerNorm norm2;
    Mlp mlp;
    torch::nn::Linear proj{nullptr};  ///< only when dim != dim_out

private:
    static torch::nn::LayerNorm make_norm(std::int64_t dim)
    {
        return torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim}).eps(1e-6));
    }
};
TORCH_MODULE(MultiScaleBlock);

/// Options of the `Hiera` trunk. The defaults are the official class defaults (= base+); the
/// named sizes are in `<vita/nn/sam2/config.hpp>`.
///
/// `HieraOptions().embed_dim(96).num_heads(1).stages({1, 2, 7, 2}).global_att_blocks({5, 7, 9}).window_pos_embed_bkg_spatial_size({7, 7})`
/// is Hiera-tiny. All values are read at construction only. Not ported: `drop_path_rate`
/// (stochastic depth, training only), `weights_path`, and `return_interm_layers=false`.
struct HieraOptions
{
    TORCH_ARG(std::int64_t, embed_dim) = 96;  ///< channels of stage 1
    TORCH_ARG(std::int64_t, num_heads) = 1;   ///< heads of stage 1
    TORCH_ARG(std::int64_t, q_pool) = 3;      ///< how many stage transitions pool the queries, 0..stages-1
    TORCH_ARG(torch::ExpandingArray<2>, q_stride) = 2;  ///< pooling kernel = stride
    TORCH_ARG(std::vector<std::int64_t>, stages) = std::vector<std::int64_t>{2, 3, 16, 3};  ///< blocks per stage
    TORCH_ARG(double, dim_mul) = 2.0;   ///< channel multiplier at each stage transition
    TORCH_ARG(double, head_mul) = 2.0;  ///< head multiplier at each stage transition
    TORCH_ARG(torch::ExpandingArray<2>, window_pos_embed_bkg_spatial_size) = 14;  ///< `pos_embed` (h, w)
    TORCH_ARG(std::vector<std::int64_t>, window_spec) = std::vector<std::int64_t>{8, 4, 14, 7};  ///< window per stage
    TORCH_ARG(std::vector<std::int64_t>, global_att_blocks) = std::vector<std::int64_t>{12, 16, 20};  ///< block indices
    TORCH_ARG(double, mlp_ratio) = 4.0;
    TORCH_ARG(std::int64_t, in_chans) = 3;
};

/// How `Hiera` configures block i (derived from `HieraOptions` exactly as the official constructor).
struct HieraBlockSpec
{
    std::int64_t dim;
    std::int64_t dim_out;
    std::int64_t num_heads;
    std::int64_t window_size;  ///< 0 = global
    bool q_pool;
};

/// The side multiple that a trunk with options `o` needs of its input (`HieraImpl::input_multiple`):
/// 4 · lcm(window_spec[0], q_stride^q_pool), 32 for every official size.
inline std::int64_t hiera_input_multiple(const HieraOptions& o)
{
    std::int64_t pool = 1;
    for (std::int64_t k = 0; k < o.q_pool(); ++k)
        pool *= (*o.q_stride())[0];
    return 4 * std::lcm(o.window_spec()[0], pool);
}

/// The per-block schedule of a Hiera trunk. The window size lags one block behind each stage
/// change (the first block of a stage still uses the previous stage's window), global blocks
/// are absolute indices, and channels/heads change at the first block of stages 2, 3, ...
inline std::vector<HieraBlockSpec> hiera_block_specs(const HieraOptions& o)
{
    const auto& stages = o.stages();
    check_arg(!stages.empty() && stages.size() == o.window_spec().size(), "window_spec",
              "must have one entry per stage (" + std::to_string(stages.size()) + ")");
    check_arg(o.q_pool() >= 0 && o.q_pool() < static_cast<std::int64_t>(stages.size()), "q_pool",
              "must be in [0, number of stages - 1]");
    std::vector<std::int64_t> stage_ends;
    std::int64_t depth = 0;
    for (auto n : stages) {
        check_arg(n > 0, "stages", "must all be positive");
        depth += n;
        stage_ends.push_back(depth - 1);
    }
    const auto is_in = [](const std::vector<std::int64_t>& v, std::int64_t i) {
        return std::find(v.begin(), v.end(), i) != v.end();
    };
    std::vector<HieraBlockSpec> specs;
    std::int64_t dim = o.embed_dim(), heads = o.num_heads();
    std::size_t cur_stage = 1;
    for (std::int64_t i = 0; i < depth; ++i) {
        auto dim_out = dim;
        auto window = o.window_spec()[cur_stage - 1];
        if (is_in(o.global_att_blocks(), i))
            window = 0;
        if (is_in(stage_ends, i - 1)) {
            dim_out = static_cast<std::int64_t>(static_cast<double>(dim) * o.dim_mul());
            heads = static_cast<std::int64_t>(static_cast<double>(heads) * o.head_mul());
            ++cur_stage;
        }
        bool pool = false;
        for (std::int64_t k = 0; k < o.q_pool(); ++k)
            pool = pool || stage_ends[k] + 1 == i;
        specs.push_back({dim, dim_out, heads, window, pool});
        dim = dim_out;
    }
    return specs;
}

/// Output of `Hiera`: one feature map per stage, high to low resolution (strides 4, 8, 16, 32).
struct HieraOutput
{
    std::vector<torch::Tensor> levels;  ///< level s: (B, C_s, H/2^{s+2}, W/2^{s+2}), an NCHW view of NHWC memory
};

/// The patch embedding: Conv2d(in_chans → embed_dim, kernel 7, stride 4, padding 3), then NHWC
/// (official `backbones/utils.py: PatchEmbed`). Shapes: (B, 3, H, W) → (B, H/4, W/4, C).
class PatchEmbedImpl : public torch::nn::Module
{
public:
    PatchEmbedImpl(std::int64_t in_chans, std::int64_t embed_dim)
        : proj(register_module("proj", torch::nn::Conv2d(torch::nn::Conv2dOptions(in_chans, embed_dim, 7)
                                                             .stride(4)
                                                             .padding(3))))
    {
    }

    torch::Tensor forward(const torch::Tensor& x) { return proj(x).permute({0, 2, 3, 1}); }

    torch::nn::Conv2d proj;
};
TORCH_MODULE(PatchEmbed);

/// The Hiera trunk (official `Hiera`):
/// \f[ x_0 = \mathrm{patch}(I) + \mathrm{bicubic}(P_{bkg}, h\times w) + \mathrm{tile}(P_{win}),\qquad
///     x_{i+1} = \mathrm{block}_i(x_i), \f]
/// returning the NCHW view of x after the last block of each stage. `pos_embed` (1, C, bh, bw)
/// is resized bicubically (A = −0.75, align_corners=false, no antialias) to the token grid and
/// `pos_embed_window` (1, C, w0, w0), w0 = window_spec[0], is tiled over it.
///
/// Shapes: x (B, in_chans, H, W) with H and W multiples of `input_multiple()` (32 for every
/// official size) → `HieraOutput`. Bad input throws `vita::shape_error` naming 'x'.
///
/// @code
/// vita::nn::sam2::Hiera trunk(vita::nn::sam2::HieraOptions().embed_dim(112).num_heads(2));
/// auto levels = trunk(torch::randn({1, 3, 512, 512})).levels;  // 4 maps, strides 4..32
/// @endcode
class HieraImpl : public torch::nn::Module
{
public:
    explicit HieraImpl(const HieraOptions& options)
        : options(options),
          patch_embed(register_module("patch_embed", PatchEmbed(options.in_chans(), options.embed_dim()))),
          blocks(register_module("blocks", make_blocks(options)))
    {
        std::int64_t end = -1;
        for (auto n : options.stages())
            stage_ends_.push_back(end += n);
        reset();
    }

    /// Creates `pos_embed` and `pos_embed_window` (zeros, as the reference; load them from a checkpoint).
    void reset()
    {
        const auto& bkg = options.window_pos_embed_bkg_spatial_size();
        const auto w0 = options.window_spec()[0];
        pos_embed = register_parameter("pos_embed", torch::zeros({1, options.embed_dim(), (*bkg)[0], (*bkg)[1]}));
        pos_embed_window = register_parameter("pos_embed_window", torch::zeros({1, options.embed_dim(), w0, w0}));
    }

    HieraOutput forward(const torch::Tensor& x)
    {
        check_tensor(x, "x", {"B", "C", "H", "W"});
        check_extent(x, "x", 1, "channel", options.in_chans());
        const auto m = input_multiple();
        if (x.size(2) % m != 0 || x.size(3) % m != 0)
            throw shape_error("argument 'x' has shape " + vita::to_string(shape_of(x)) + " but H and W must be multiples of " +
                              std::to_string(m) + " (patch stride 4 x window " + std::to_string(options.window_spec()[0]) +
                              " and the query-pooling strides)");
        auto t = patch_embed(x);
        t = t + position_embedding(t.size(1), t.size(2));
        HieraOutput out;
        std::size_t next_end = 0;
        for (std::size_t i = 0; i < blocks->size(); ++i) {
            t = blocks[i]->as<MultiScaleBlock>()->forward(t);
            if (static_cast<std::int64_t>(i) == stage_ends_[next_end]) {
                out.levels.push_back(t.permute({0, 3, 1, 2}));
                ++next_end;
            }
        }
        return out;
    }

    /// The (1, h, w, C) position embedding added to an h x w token grid.
    torch::Tensor position_embedding(std::int64_t h, std::int64_t w) const
    {
        namespace F = torch::nn::functional;
        const auto w0 = pos_embed_window.size(2);
        auto pe = F::interpolate(pos_embed, F::InterpolateFuncOptions()
                                                .size(std::vector<std::int64_t>{h, w})
                                                .mode(torch::kBicubic)
                                                .align_corners(false));
        pe = pe + pos_embed_window.tile({1, 1, h / w0, w / w0});
        return pe.permute({0, 2, 3, 1});
    }

    /// Channels of each stage output, low to high resolution (the official `channel_list`, which
    /// the neck's `backbone_channel_list` must equal).
    std::vector<std::int64_t> channel_list() const
    {
        std::vector<std::int64_t> c;
        for (auto it = stage_ends_.rbegin(); it != stage_ends_.rend(); ++it)
            c.push_back(blocks->ptr(*it)->as<MultiScaleBlock>()->options.dim_out());
        return c;
    }

    /// H and W of the input must be multiples of this: 4 · lcm(window_spec[0], q_stride^q_pool).
    std::int64_t input_multiple() const { return hiera_input_multiple(options); }

    HieraOptions options;
    PatchEmbed patch_embed;
    torch::nn::ModuleList blocks;
    torch::Tensor pos_embed;
    torch::Tensor pos_embed_window;

private:
    static torch::nn::ModuleList make_blocks(const HieraOptions& o)
    {
        check_arg((*o.q_stride())[0] == (*o.q_stride())[1], "q_stride", "must be square");
        torch::nn::ModuleList list;
        for (const auto& s : hiera_block_specs(o)) {
            auto bo = MultiScaleBlockOptions(s.dim, s.dim_out, s.num_heads).mlp_ratio(o.mlp_ratio()).window_size(s.window_size);
            if (s.q_pool)
                bo.q_stride(o.q_stride());
            list->push_back(MultiScaleBlock(bo));
        }
        return list;
    }

    std::vector<std::int64_t> stage_ends_;
};
TORCH_MODULE(Hiera);

}  // namespace vita::nn::sam2
