#pragma once
/// @file
/// The inputs of a loss, checked and brought to the prediction's shape: the target, the pixels
/// that count (the validity mask and the ignore label), and the two kinds of target —
/// `binary_target` (0, 1 or the ignore label 255) and `real_target` (any finite value).
///
/// Layout: predictions are (..., H, W) — typically (B, K, H, W) for K hypotheses, or (B, H, W). A
/// target or validity mask is either of the same shape or lacks the hypothesis axis (axis 1), i.e.
/// (B, H, W) for (B, K, H, W) predictions; it is then repeated over the K hypotheses.
///
/// Where `valid` is 0 the target is not read: a depth teacher's NaN or Inf in its invalid region is
/// accepted there (and replaced by 0), while a non-finite target on a valid pixel is an error.

#include <string>
#include <utility>

#include <vita/backend/backend.hpp>
#include <vita/backend/check.hpp>
#include <vita/core/check.hpp>
#include <vita/core/error.hpp>

namespace vita::loss {

/// Target value that marks a pixel as unlabelled (GOOSE and Cityscapes use 255).
inline constexpr double ignore_label = 255.0;

/// A loss's inputs after checking, of the prediction's shape (or of the shape they were prepared
/// against): `target` with unlabelled and invalid pixels set to 0, `valid` 1 where a pixel counts.
template <class X>
struct prepared_input
{
    X target;
    X valid;
};

namespace detail {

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

/// A prediction `x` (logits or a regressed map) is (..., H, W), non-empty and finite.
template <class X>
void check_prediction(const X& x, const char* name)
{
    using B = backend_for_t<X>;
    const auto s = B::shape(x);
    if (s.size() < 2)
        vita::detail::throw_shape(name, s, "(..., H, W)");
    for (auto e : s)
        if (e <= 0)
            throw shape_error("argument '" + std::string(name) + "' has shape " + to_string(s) +
                              " with an empty extent");
    check_finite(x, name);
}

/// The target aligned to `like`; with a validity mask (checked 0/1) its invalid pixels are set to
/// 0 first, so only valid pixels must be finite. Returns the target and the aligned mask (or
/// nothing: `valid` is null).
template <class L, class Y, class M>
auto aligned_target(const L& like, const Y& target, const M* valid, const std::string& values)
{
    using B = backend_for_t<L>;
    using X = decltype(align_to(target, like, "target"));
    if (!valid) {
        X y = align_to(target, like, "target");
        check_finite(y, "target", values);
        return std::make_pair(std::move(y), X{});
    }
    X m = align_to(*valid, like, "valid");
    check_binary_mask(m, "valid");
    X y = B::where(m, align_to(target, like, "target"), B::full_like(m, 0.0));  // NaN/Inf where invalid stay out
    check_finite(y, "target", values + " where 'valid' is 1");
    return std::make_pair(std::move(y), std::move(m));
}

/// A binary target (0, 1 or the ignore label) prepared against `like` (whose values are not read).
template <class L, class Y, class M>
auto binary_input(const L& like, const Y& target, const M* valid)
{
    using B = backend_for_t<L>;
    auto [y, m] = aligned_target(like, target, valid, "0, 1 or the ignore label 255");
    const auto is_ignored = B::equal(y, ignore_label);
    const auto is_binary = B::add(B::add(B::equal(y, 0.0), B::equal(y, 1.0)), is_ignored);
    check_arg(B::item(B::min(is_binary)) > 0, "target", "has values other than 0, 1 and the ignore label 255");
    auto v = B::sub(1.0, is_ignored);
    if (valid)
        v = B::mul(v, m);
    auto y_clean = B::mul(y, v);  // ignored pixels: 255 · 0 = 0
    return prepared_input<decltype(v)>{std::move(y_clean), std::move(v)};
}

/// A real-valued target prepared against `like` (whose values are not read); the validity mask is
/// all ones without `valid`.
template <class L, class Y, class M>
auto real_input(const L& like, const Y& target, const M* valid)
{
    using B = backend_for_t<L>;
    auto [y, m] = aligned_target(like, target, valid, "finite values (mark missing pixels with 'valid')");
    auto v = valid ? std::move(m) : B::full_like(y, 1.0);
    return prepared_input<decltype(v)>{std::move(y), std::move(v)};
}

/// Checks the logits and a binary target and builds the validity mask.
template <class L, class Y, class M>
auto prepare_binary(const L& logits, const Y& target, const M* valid)
{
    check_prediction(logits, "logits");
    return binary_input(logits, target, valid);
}

/// Checks a prediction and a real-valued target and builds the validity mask.
template <class L, class Y, class M>
auto prepare_real(const L& prediction, const Y& target, const M* valid)
{
    check_prediction(prediction, "prediction");
    return real_input(prediction, target, valid);
}

}  // namespace detail

/// Targets in {0, 1}; 255 marks a pixel as ignored. `prepare` also checks the logits.
struct binary_target
{
    template <class L, class Y, class M>
    static auto prepare(const L& logits, const Y& target, const M* valid)
    {
        return detail::prepare_binary(logits, target, valid);
    }
};

/// Any finite target (regression: risk maps, depth). `prepare` also checks the prediction.
struct real_target
{
    template <class L, class Y, class M>
    static auto prepare(const L& prediction, const Y& target, const M* valid)
    {
        return detail::prepare_real(prediction, target, valid);
    }
};

}  // namespace vita::loss
