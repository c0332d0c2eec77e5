#pragma once
/// @file
/// Runtime argument checks that throw vita errors naming the argument, what was seen and what
/// was expected. They are ordinary functions (not macros) so that braced lists of dimension names
/// can be passed: `check_rank(shape, "logits", {"B", "K", "H", "W"})`. Every "argument '…' has
/// shape … but expected …" message of the library is worded here, once.
///
/// These checks read shapes (`shape_t`) and plain values only, so the core needs no backend; the
/// checks of a tensor's values (`check_finite`, `check_binary_mask`) are in
/// `<vita/backend/check.hpp>`, beside the backend dispatch they use.

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

#include <vita/core/error.hpp>
#include <vita/core/shape.hpp>

namespace vita {

/// Named dimensions of an expected shape: `{"B", "K", "H", "W"}`.
using dims_t = std::initializer_list<const char*>;

namespace detail {

/// "(B, K, H, W)".
inline std::string dims_to_string(dims_t names)
{
    std::string s = "(";
    bool first = true;
    for (const char* n : names) {
        s += (first ? "" : ", ");
        s += n;
        first = false;
    }
    return s + ")";
}

/// "argument 'name' has shape (…)<seen> but expected <expected>".
[[noreturn]] inline void throw_shape(const char* name, const shape_t& shape, const std::string& expected,
                                     const std::string& seen = "")
{
    throw shape_error("argument '" + std::string(name) + "' has shape " + to_string(shape) + seen +
                      " but expected " + expected);
}

/// " with K = 2", the extent at `axis` named after `dims`.
inline std::string seen_extent(const shape_t& shape, dims_t dims, int axis)
{
    return std::string(" with ") + *(dims.begin() + axis) + " = " + std::to_string(shape[axis]);
}

inline const char* dim_name(dims_t dims, int axis) { return *(dims.begin() + axis); }

}  // namespace detail

/// Throws `argument_error` "argument 'name' <requirement>" unless `ok`.
inline void check_arg(bool ok, const char* name, const std::string& requirement)
{
    if (!ok)
        throw argument_error("argument '" + std::string(name) + "' " + requirement);
}

/// Throws `shape_error` unless `shape` has as many extents as `dims` names, each > 0.
inline void check_rank(const shape_t& shape, const char* name, dims_t dims)
{
    if (shape.size() != dims.size())
        detail::throw_shape(name, shape, detail::dims_to_string(dims));
    for (auto e : shape)
        if (e <= 0)
            throw shape_error("argument '" + std::string(name) + "' has shape " + to_string(shape) +
                              " with an empty extent; expected " + detail::dims_to_string(dims) +
                              " with every extent > 0");
}

/// `check_rank` against one of several layouts, told apart by their rank; returns the index of the
/// layout that matched: `check_rank_one_of(s, "u", {{"H", "W"}, {"B", "H", "W"}})`.
inline int check_rank_one_of(const shape_t& shape, const char* name, std::initializer_list<dims_t> layouts)
{
    int i = 0;
    for (const auto& dims : layouts) {
        if (dims.size() == shape.size()) {
            check_rank(shape, name, dims);
            return i;
        }
        ++i;
    }
    std::string expected;
    i = 0;
    for (const auto& dims : layouts)
        expected += (i++ ? " or " : "") + detail::dims_to_string(dims);
    detail::throw_shape(name, shape, expected);
}

/// Throws `shape_error` unless `shape` is `dims` with exactly `expected` at `axis`:
/// "argument 'logits' has shape (1, 2, 4, 4) with K = 2 but expected (B, K, H, W) with K = 3 (<why>)".
inline void check_extent(const shape_t& shape, const char* name, dims_t dims, int axis, std::int64_t expected,
                         const std::string& why)
{
    check_rank(shape, name, dims);
    if (shape[axis] != expected)
        detail::throw_shape(name, shape,
                            detail::dims_to_string(dims) + " with " + detail::dim_name(dims, axis) + " = " +
                                std::to_string(expected) + " (" + why + ")",
                            detail::seen_extent(shape, dims, axis));
}

/// Throws `shape_error` unless `shape` is `dims` with at least `lo` at `axis`:
/// "argument 'per_hypothesis' has shape (4, 1) with K = 1 but expected (B, K) with K >= 2 (<why>)".
inline void check_extent_at_least(const shape_t& shape, const char* name, dims_t dims, int axis, std::int64_t lo,
                                  const std::string& why)
{
    check_rank(shape, name, dims);
    if (shape[axis] < lo)
        detail::throw_shape(name, shape,
                            detail::dims_to_string(dims) + " with " + detail::dim_name(dims, axis) +
                                " >= " + std::to_string(lo) + " (" + why + ")",
                            detail::seen_extent(shape, dims, axis));
}

/// Throws `shape_mismatch_error` (a `shape_error`) unless `shape` equals `expected` (named after
/// `expected_of`).
inline void check_same_shape(const shape_t& shape, const char* name, const shape_t& expected,
                             const char* expected_of)
{
    if (shape != expected)
        throw shape_mismatch_error("argument '" + std::string(name) + "' has shape " + to_string(shape) +
                                   " but expected " + to_string(expected) + " (the shape of '" + expected_of + "')");
}

/// Throws `argument_error` unless `value` is finite and `lo <= value`.
inline void check_at_least(double value, double lo, const char* name)
{
    if (!(std::isfinite(value) && value >= lo))
        throw argument_error("argument '" + std::string(name) + "' is " + std::to_string(value) +
                             " but must be finite and >= " + std::to_string(lo));
}

/// Throws `argument_error` unless `value` is finite and `value > lo`.
inline void check_greater(double value, double lo, const char* name)
{
    if (!(std::isfinite(value) && value > lo))
        throw argument_error("argument '" + std::string(name) + "' is " + std::to_string(value) +
                             " but must be finite and > " + std::to_string(lo));
}

}  // namespace vita
