#pragma once
/// @file
/// Shape checks for the SAM2 modules: thin adaptors from `torch::Tensor` to the vita checks, so
/// that every module reports bad input as a `vita::shape_error` naming the argument.

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <string>
#include <utility>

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

/// softmax(q kᵀ / sqrt(d)) v over (N, L, d) batches: the math of `F.scaled_dot_product_attention`
/// without dropout, as two batched matmuls. `allowed` (optional, boolean (Lq, Lk), broadcast over
/// the batch dimensions) keeps the scores where it is true and sets the others to −∞ before the
/// softmax (a boolean `attn_mask` of SDPA); every query row must allow at least one key. Without
/// it (the default) the computation is exactly the unmasked one.
inline torch::Tensor attention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v,
                               const torch::Tensor& allowed = {})
{
    const double scale = 1.0 / std::sqrt(static_cast<double>(q.size(-1)));
    auto scores = torch::matmul(q * scale, k.transpose(-2, -1));
    if (allowed.defined())
        scores = scores.masked_fill(allowed.logical_not(), -std::numeric_limits<double>::infinity());
    return torch::matmul(torch::softmax(scores, -1), v);
}

}  // namespace detail

}  // namespace vita::nn::sam2
