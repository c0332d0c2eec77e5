#pragma once
/// @file
/// The argument checks of the backend primitives, worded once for every backend (Eigen, xtensor,
/// LibTorch and any backend of your own): operand shapes, the axis and shape of `expand` and
/// `expand_trailing`, the single value of `item`, the size of `from_host`. Each throws
/// `vita::shape_error` naming the primitive. Not part of the public API.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include <vita/core/error.hpp>
#include <vita/core/shape.hpp>

namespace vita::backend::detail {

/// Normalises a possibly negative axis (−1 is the last) against `rank`.
inline int normalize_axis(int axis, std::size_t rank)
{
    const int r = static_cast<int>(rank);
    const int a = axis < 0 ? axis + r : axis;
    if (a < 0 || a >= r)
        throw shape_error("axis " + std::to_string(axis) + " is out of range for rank " + std::to_string(r));
    return a;
}

/// The operands of an element-wise primitive `what` have one shape.
/// The normalised axis of a reduction of a tensor of shape `s` along `axis`; a maximum or minimum
/// (`needs_values`) needs the axis to be non-empty.
inline int check_reduction_axis(const shape_t& s, int axis, bool needs_values)
{
    const int a = normalize_axis(axis, s.size());
    if (needs_values && s[static_cast<std::size_t>(a)] == 0)
        throw shape_error("reduction: axis " + std::to_string(a) + " of shape " + to_string(s) + " is empty");
    return a;
}

inline void check_operands(const shape_t& a, const shape_t& b, const char* what)
{
    if (a != b)
        throw shape_error(std::string(what) + ": operands have shapes " + to_string(a) + " and " + to_string(b));
}

/// A reduction `what` (max, min) over no element has no value.
inline void check_nonempty(std::int64_t numel, const char* what)
{
    if (numel == 0)
        throw shape_error(std::string(what) + ": the tensor is empty");
}

/// `item` reads exactly one value.
inline void check_single(const shape_t& shape)
{
    if (vita::numel(shape) != 1)
        throw shape_error("item: expected a single value but got shape " + to_string(shape));
}

/// `from_host` fills `shape` with exactly `count` values.
inline void check_fill(std::size_t count, const shape_t& shape)
{
    if (vita::numel(shape) != static_cast<std::int64_t>(count))
        throw shape_error("from_host: " + std::to_string(count) + " values do not fill shape " + to_string(shape));
}

/// `expand(x, axis, like)`: x has like's shape without `axis`; returns the normalised axis.
inline int check_expand(const shape_t& x, int axis, const shape_t& like)
{
    const int a = normalize_axis(axis, like.size());
    shape_t expect = like;
    expect.erase(expect.begin() + a);
    if (x != expect)
        throw shape_error("expand: x has shape " + to_string(x) + " but expected " + to_string(expect) +
                          " to expand along axis " + std::to_string(a) + " to " + to_string(like));
    return a;
}

/// `expand_trailing(x, like)`: x's shape is a prefix of like's.
inline void check_trailing(const shape_t& x, const shape_t& like)
{
    if (x.size() > like.size() || x != shape_t(like.begin(), like.begin() + static_cast<std::ptrdiff_t>(x.size())))
        throw shape_error("expand_trailing: x has shape " + to_string(x) + " which is not a prefix of " +
                          to_string(like));
}

/// `all_finite` over a contiguous host buffer.
template <class T>
bool all_finite(const T* data, std::size_t n)
{
    bool ok = true;
    for (std::size_t i = 0; i < n; ++i)
        ok &= std::isfinite(data[i]);
    return ok;
}

}  // namespace vita::backend::detail
