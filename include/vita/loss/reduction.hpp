#pragma once
/// @file
/// Reductions of per-pixel losses: the mean over an image's valid pixels, and how per-image
/// losses become the returned value.

#include <vita/backend/backend.hpp>

namespace vita::loss {

/// How per-image losses become the returned value.
/// (The per-image values themselves, "no reduction", are what each loss's `per_image` returns.)
enum class reduction
{
    mean,  ///< the mean of the per-image losses: a 0-d value
    sum,   ///< their sum: a 0-d value
};

/// Applies `r` to per-image losses: a 0-d value.
template <class X>
auto reduce(const X& per_image, reduction r)
{
    using B = backend_for_t<X>;
    return r == reduction::sum ? B::sum(per_image) : B::mean(per_image);
}

namespace detail {

/// Sums over the last two axes (H, W).
template <class X>
auto sum_pixels(const X& x)
{
    using B = backend_for_t<X>;
    return B::sum(B::sum(x, -1), -1);
}

}  // namespace detail

/// The per-image mean of a per-pixel value over the valid pixels.
///
/// \f[ m_{b\ldots} = \frac{\sum_{hw} v_{b\ldots hw}\,\ell_{b\ldots hw}}{\max(1, \sum_{hw} v_{b\ldots hw})}, \f]
/// so an image without a valid pixel contributes 0. Shapes: `per_pixel` and `valid` (0/1) of one
/// shape (..., H, W) → (...). Sums accumulate in double (the backends' reductions).
///
/// @code
/// auto per_image = vita::loss::mean_over_valid(pixel_losses, valid);   // (B, K, H, W) → (B, K)
/// @endcode
template <class X, class V>
auto mean_over_valid(const X& per_pixel, const V& valid)
{
    using B = backend_for_t<X>;
    return B::div(detail::sum_pixels(B::mul(per_pixel, valid)), B::maximum(detail::sum_pixels(valid), 1.0));
}

/// The gradient of `mean_over_valid` with respect to `per_pixel`, times `grad_pixel`:
/// \f$ g_{b\ldots hw}\, v_{b\ldots hw} / \max(1, \sum_{hw} v_{b\ldots hw}) \f$ (the input's shape).
template <class G, class V>
auto mean_over_valid_grad(const G& grad_pixel, const V& valid)
{
    using B = backend_for_t<G>;
    const auto count = B::maximum(detail::sum_pixels(valid), 1.0);
    return B::mul(B::mul(grad_pixel, valid), B::expand_trailing(B::div(1.0, count), valid));
}

}  // namespace vita::loss
