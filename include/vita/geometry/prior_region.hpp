#pragma once
/// @file
/// A fallback ground region for images whose traversable mask gives no plane (beyond the paper).

#include <cmath>
#include <cstdint>

#include <vita/core/check.hpp>

namespace vita::geometry {

/// The bottom-centre block of the image, where a forward-looking robot camera sees the ground it
/// stands on: rows r ≥ (1 − height)·H and columns with |c + ½ − W/2| ≤ width·W/2.
///
/// @code
/// vita::geometry::prior_region region{/*height=*/0.25, /*width=*/0.5};
/// @endcode
struct prior_region
{
    double height = 0.25;  ///< fraction of the image height, in (0, 1]
    double width = 0.5;    ///< fraction of the image width, in (0, 1]

    /// Throws `vita::argument_error` unless both fractions lie in (0, 1].
    void check() const
    {
        check_arg(height > 0 && height <= 1, "prior_region.height", "must lie in (0, 1], got " + std::to_string(height));
        check_arg(width > 0 && width <= 1, "prior_region.width", "must lie in (0, 1], got " + std::to_string(width));
    }

    bool contains(std::int64_t r, std::int64_t c, std::int64_t rows, std::int64_t cols) const
    {
        return static_cast<double>(r) >= (1.0 - height) * static_cast<double>(rows) &&
               std::abs(static_cast<double>(c) + 0.5 - 0.5 * static_cast<double>(cols)) <=
                   0.5 * width * static_cast<double>(cols);
    }
};

}  // namespace vita::geometry
