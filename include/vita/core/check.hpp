#pragma once
/// @file
/// Runtime argument checks that throw vita errors naming the argument, what was seen and what
/// was expected. They are ordinary functions (not macros) so that braced lists of dimension names
/// can be passed: `check_rank(shape, "logits", {"B", "K", "H", "W"})`.

#include <cmath>
#include <initializer_list>
#include <string>
#include <vector>

#include <vita/core/error.hpp>
#include <vita/core/shape.hpp>

namespace vita {

namespace detail {
inline std::string dims_to_string(std::initializer_list<const char*> names)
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
}  // namespace detail

/// Throws `argument_error` "argument 'name' <requirement>" unless `ok`.
inline void check_arg(bool ok, const char* name, const std::string& requirement)
{
    if (!ok)
        throw argument_error("argument '" + std::string(name) + "' " + requirement);
}

/// Throws `shape_error` unless `shape` has as many extents as `dims` names, each > 0.
inline void check_rank(const shape_t& shape, const char* name, std::initializer_list<const char*> dims)
{
    if (shape.size() != dims.size())
        throw shape_error("argument '" + std::string(name) + "' has shape " + to_string(shape) +
                          " but expected " + detail::dims_to_string(dims));
    for (auto e : shape)
        if (e <= 0)
            throw shape_error("argument '" + std::string(name) + "' has shape " + to_string(shape) +
                              " with an empty extent; expected " + detail::dims_to_string(dims) +
                              " with every extent > 0");
}

/// Throws `shape_error` unless `shape` equals `expected` (named after `expected_of`).
inline void check_same_shape(const shape_t& shape, const char* name, const shape_t& expected,
                             const char* expected_of)
{
    if (shape != expected)
        throw shape_error("argument '" + std::string(name) + "' has shape " + to_string(shape) +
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
