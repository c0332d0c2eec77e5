#pragma once
/// @file
/// Shape checks for the SAM2 modules: thin adaptors from `torch::Tensor` to the vita checks, so
/// that every module reports bad input as a `vita::shape_error` naming the argument; and the
/// attention of the SAM2 modules, with its oneDNN form for inference.

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <torch/types.h>

#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/core/shape.hpp>

namespace vita::nn::sam2 {

/// An (H, W) extent pair.
using size_hw = std::pair<std::int64_t, std::int64_t>;

/// The extents of `x` as a `vita::shape_t`.
inline shape_t shape_of(const torch::Tensor& x)
{
    return shape_t(x.sizes().begin(), x.sizes().end());
}

/// Throws `shape_error` unless `x` is defined and has one non-empty extent per name in `dims`.
inline void check_tensor(const torch::Tensor& x, const char* name, std::initializer_list<const char*> dims)
{
    if (!x.defined())
        throw shape_error("argument '" + std::string(name) + "' is an undefined tensor; expected " +
                          vita::detail::dims_to_string(dims));
    check_rank(shape_of(x), name, dims);
}

/// Throws `shape_error` unless extent `dim` (named `dim_name`) of `x` equals `expected`.
inline void check_extent(const torch::Tensor& x, const char* name, std::int64_t dim, const char* dim_name,
                         std::int64_t expected)
{
    if (x.size(dim) != expected)
        throw shape_error("argument '" + std::string(name) + "' has shape " + vita::to_string(shape_of(x)) + " but its " +
                          dim_name + " extent must be " + std::to_string(expected));
}

namespace detail {

/// Whether the inference kernels of vita/nn/sam2 run `x` on oneDNN: float32 on the CPU, autograd
/// off (NoGradGuard / InferenceMode), a LibTorch with oneDNN that the user has not switched off
/// (`at::globalContext().setUserEnabledMkldnn(false)`). Otherwise they use the plain LibTorch ops.
inline bool use_onednn(const torch::Tensor& x)
{
    return at::hasMKLDNN() && at::globalContext().userEnabledMkldnn() && !c10::GradMode::is_enabled() &&
           x.device().is_cpu() && x.scalar_type() == torch::kFloat32;
}

/// softmax(q kᵀ / sqrt(d)) v on oneDNN, for `attention`: the G batched products become grouped 1x1
/// convolutions (`mkldnn_convolution`, G groups) over channels-last images whose pixels are the Lq
/// queries: the scores (Lq, G, Lk) = conv(q·scale laid out (Lq, G, d), k as G groups of Lk filters),
/// the softmax runs over their contiguous Lk, and out (Lq, G, d) = conv(scores, vᵀ as G groups of d
/// filters). Returns (..., Lq, d) as q, a view of that (Lq, G, d) memory.
inline torch::Tensor attention_onednn(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v, double scale)
{
    const auto lq = q.size(-2), lk = k.size(-2), d = q.size(-1);
    const auto q3 = q.reshape({-1, lq, d});
    const auto g = q3.size(0);
    auto scaled = at::empty({lq, g, d}, q.options());
    at::mul_out(scaled, q3.transpose(0, 1), at::scalar_tensor(scale, q.options()));
    const auto image = [&](const torch::Tensor& t, std::int64_t channels) {  // (Lq, G, c) → (1, G·c, Lq, 1)
        return t.view({1, lq, 1, g * channels}).permute({0, 3, 1, 2});
    };
    const std::vector<std::int64_t> zero{0, 0}, one{1, 1};
    const auto scores =
        at::mkldnn_convolution(image(scaled, d), k.reshape({g * lk, d, 1, 1}), {}, zero, one, one, g);
    const auto p = at::softmax(scores.permute({0, 2, 3, 1}).reshape({lq, g, lk}), -1);
    const auto vt = v.reshape({g, lk, d}).transpose(1, 2).reshape({g * d, lk, 1, 1});
    const auto out = at::mkldnn_convolution(image(p, lk), vt, {}, zero, one, one, g);
    return out.permute({0, 2, 3, 1}).reshape({lq, g, d}).transpose(0, 1).view(q.sizes());
}

/// softmax(q kᵀ / sqrt(d)) v over (N, L, d) batches: the math of `F.scaled_dot_product_attention`
/// without dropout, as two batched matmuls. `allowed` (optional, boolean (Lq, Lk), broadcast over
/// the batch dimensions) keeps the scores where it is true and sets the others to −∞ before the
/// softmax (a boolean `attn_mask` of SDPA); every query row must allow at least one key. Without
/// it (the default) the computation is exactly the unmasked one.
/// For inference (`use_onednn`) without a mask and with at least 64 queries and 64 keys, the same
/// maths runs as `attention_onednn` (only the summation order differs): on one core (2026-12-22)
/// the attention of Hiera-B+ at 512² took 205 ms that way against 270 ms with OpenBLAS's batched
/// matmuls (global attention, 8 x 1024² scores: 18.6 against 30.6 ms); below 64 queries or keys
/// (the pooled and the stage-4 windows, the two-way transformer's tokens) it was not faster.
inline torch::Tensor attention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v,
                               const torch::Tensor& allowed = {})
{
    constexpr std::int64_t min_tokens = 64;
    const double scale = 1.0 / std::sqrt(static_cast<double>(q.size(-1)));
    if (!allowed.defined() && q.size(-2) >= min_tokens && k.size(-2) >= min_tokens && use_onednn(q))
        return attention_onednn(q, k, v, scale);
    auto scores = torch::matmul(q * scale, k.transpose(-2, -1));
    if (allowed.defined())
        scores = scores.masked_fill(allowed.logical_not(), -std::numeric_limits<double>::infinity());
    return torch::matmul(torch::softmax(scores, -1), v);
}

}  // namespace detail

}  // namespace vita::nn::sam2
