#pragma once
/// @file
/// Shapes as plain vectors of extents, and their printing.

#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

namespace vita {

/// The extents of an array, outermost first (row-major, as torch and xtensor).
using shape_t = std::vector<std::int64_t>;

/// "(2, 3, 64, 64)".
inline std::string to_string(const shape_t& shape)
{
    std::ostringstream out;
    out << '(';
    for (std::size_t i = 0; i < shape.size(); ++i)
        out << (i ? ", " : "") << shape[i];
    out << ')';
    return out.str();
}

/// Product of the extents (1 for rank 0).
inline std::int64_t numel(const shape_t& shape)
{
    std::int64_t n = 1;
    for (auto e : shape)
        n *= e;
    return n;
}

}  // namespace vita
