#pragma once
/// @file
/// What every loss shares: the reduction of per-image values, the validity of pixels (a mask and
/// an ignore label) and the checks on logits and targets.
///
/// Layout: logits are (..., H, W) — typically (B, K, H, W) for K hypotheses, or (B, H, W). A target
/// or validity mask is either of the same shape or lacks the hypothesis axis (axis 1), i.e. (B, H, W)
/// for (B, K, H, W) logits; it is then repeated over the K hypotheses. Per-image losses have the
/// leading shape (B, K) (or (B,)): pixel terms are averaged over the valid pixels of an image,
/// region terms are computed per image.

#include <string>
#include <utility>

#include <vita/backend/backend.hpp>
#include <vita/core/check.hpp>
#include <vita/core/error.hpp>

namespace vita::loss {

/// How per-image losses become the returned value.
/// (The per-image values themselves, "no reduction", are what each loss's `per_image` returns.)
enum class reduction
{
    mean,  ///< the mean of the per-image losses: a 0-d value
    sum,   ///< their sum: a 0-d value
};

/// Target value that marks a pixel as unlabelled (GOOSE and Cityscapes use 255).
inline constexpr double ignore_label = 255.0;

/// A per-image loss value with its gradient with respect to the loss's input.
template <class Value, class Grad>
struct value_and_grad_result
{
    Value value;  ///< per-image losses, the logits' shape without (H, W)
    Grad grad;    ///< d value[b, k] / d input[b, k, h, w], the input's shape
};

namespace detail {

/// Sums over the last two axes (H, W).
template <class X>
auto sum_pixels(const X& x)
{
    using B = backend_for_t<X>;
    return B::sum(B::sum(x, -1), -1);
}

/// `y` brought to the shape of `like`: unchanged if equal, repeated over axis 1 if it lacks it.
template <class Y, class L>
auto align_to(const Y& y, const L& like, const char* name)
{
    using B = backend_for_t<L>;
    const auto ys = B::shape(y);
    const auto ls = B::shape(like);
    shape_t without_k = ls;
    if (ls.size() >= 3)
        without_k.erase(without_k.begin() + 1);
    const auto mismatch = [&] {
        return shape_error("argument '" + std::string(name) + "' has shape " + to_string(ys) + " but expected " +
                           to_string(ls) + (ls.size() >= 3 ? " or " + to_string(without_k) : std::string()) +
                           " (the logits' shape, with or without the hypothesis axis)");
    };
    if constexpr (static_rank_v<Y> >= 0 && static_rank_v<Y> == static_rank_v<L>) {
        if (ys != ls)
            throw mismatch();
        return B::eval(y);
    } else if constexpr (static_rank_v<Y> >= 0) {
        if (ls.size() < 3 || ys != without_k)
            throw mismatch();
        return B::expand(y, 1, like);
    } else {
        if (ys == ls)
            return B::eval(y);
        if (ls.size() < 3 || ys != without_k)
            throw mismatch();
        return B::eval(B::expand(y, 1, like));
    }
}

/// The inputs of a loss, checked and aligned: target with ignored pixels zeroed, validity 0/1.
template <class X>
struct prepared
{
    X target;
    X valid;
};

template <class L, class Y>
void check_logits_and_target(const L& logits, const Y& target)
{
    using B = backend_for_t<L>;
    const auto ls = B::shape(logits);
    if (ls.size() < 2)
        throw shape_error("argument 'logits' has shape " + to_string(ls) + " but expected (..., H, W)");
    for (auto e : ls)
        if (e <= 0)
            throw shape_error("argument 'logits' has shape " + to_string(ls) + " with an empty extent");
    check_arg(B::all_finite(logits), "logits", "contains NaN or Inf; expected finite values");
    check_arg(B::all_finite(target), "target", "contains NaN or Inf; expected 0, 1 or the ignore label 255");
}

/// Checks a binary target (0, 1 or the ignore label) and builds the validity mask.
template <class L, class Y, class M>
auto prepare_binary(const L& logits, const Y& target, const M* valid)
{
    using B = backend_for_t<L>;
    check_logits_and_target(logits, target);
    auto y = align_to(target, logits, "target");
    const auto is_ignored = B::equal(y, ignore_label);
    const auto is_binary = B::add(B::add(B::equal(y, 0.0), B::equal(y, 1.0)), is_ignored);
    check_arg(B::item(B::min(is_binary)) > 0, "target", "has values other than 0, 1 and the ignore label 255");
    auto v = B::sub(1.0, is_ignored);
    if (valid) {
        auto m = align_to(*valid, logits, "valid");
        check_arg(B::item(B::min(B::add(B::equal(m, 0.0), B::equal(m, 1.0)))) > 0, "valid", "must hold only 0 and 1");
        v = B::mul(v, m);
    }
    auto y_clean = B::mul(y, v);  // ignored pixels: 255 · 0 = 0
    return prepared<decltype(v)>{std::move(y_clean), std::move(v)};
}

/// Checks a real-valued target (finite) and builds the validity mask (all ones without `valid`).
template <class L, class Y, class M>
auto prepare_real(const L& x, const Y& target, const M* valid)
{
    using B = backend_for_t<L>;
    const auto xs = B::shape(x);
    if (xs.size() < 2)
        throw shape_error("argument 'prediction' has shape " + to_string(xs) + " but expected (..., H, W)");
    check_arg(B::all_finite(x), "prediction", "contains NaN or Inf; expected finite values");
    check_arg(B::all_finite(target), "target", "contains NaN or Inf; mark missing pixels with 'valid' instead");
    auto y = align_to(target, x, "target");
    auto v = B::full_like(y, 1.0);
    if (valid) {
        auto m = align_to(*valid, x, "valid");
        check_arg(B::item(B::min(B::add(B::equal(m, 0.0), B::equal(m, 1.0)))) > 0, "valid", "must hold only 0 and 1");
        v = std::move(m);
    }
    return prepared<decltype(v)>{std::move(y), std::move(v)};
}

/// Σ_valid value / max(1, #valid) per image: an image without a valid pixel contributes 0.
template <class X, class V>
auto mean_over_valid(const X& per_pixel, const V& valid)
{
    using B = backend_for_t<X>;
    return B::div(sum_pixels(B::mul(per_pixel, valid)), B::maximum(sum_pixels(valid), 1.0));
}

/// d mean_over_valid / d per_pixel, times `grad_pixel`: valid / max(1, #valid), broadcast.
template <class G, class V>
auto mean_over_valid_grad(const G& grad_pixel, const V& valid)
{
    using B = backend_for_t<G>;
    const auto count = B::maximum(sum_pixels(valid), 1.0);
    return B::mul(B::mul(grad_pixel, valid), B::expand_trailing(B::div(1.0, count), valid));
}

}  // namespace detail

/// Applies `r` to per-image losses: a 0-d value.
template <class X>
auto reduce(const X& per_image, reduction r)
{
    using B = backend_for_t<X>;
    return r == reduction::sum ? B::sum(per_image) : B::mean(per_image);
}

}  // namespace vita::loss
