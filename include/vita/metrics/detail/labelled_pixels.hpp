#pragma once
/// @file
/// The input handling shared by the metrics (not part of the public API): checks a score map and
/// its label map and visits the pixels whose label is not ignored.

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <vita/backend/backend.hpp>
#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/core/shape.hpp>

namespace vita::metrics::detail {

/// Calls `visit(image, score, positive)` for every pixel whose label is not `ignore_label`, after
/// checking that `score` (finite) and `target` (labels 0, 1 or `ignore_label`) are both (H, W) or
/// both (B, H, W). Returns the number of images.
template <class Score, class Target, class Visit>
std::int64_t for_each_labelled_pixel(const Score& score, const Target& target, int ignore_label, Visit visit)
{
    const shape_t s = backend_for_t<Score>::shape(score);
    if (s.size() == 2)
        check_rank(s, "score", {"H", "W"});
    else if (s.size() == 3)
        check_rank(s, "score", {"B", "H", "W"});
    else
        throw shape_error("argument 'score' has shape " + to_string(s) + " but expected (H, W) or (B, H, W)");
    check_same_shape(backend_for_t<Target>::shape(target), "target", s, "score");

    const std::vector<double> x = backend_for_t<Score>::template to_host<double>(score);
    const std::vector<double> y = backend_for_t<Target>::template to_host<double>(target);
    const std::int64_t images = s.size() == 2 ? 1 : s[0];
    const std::int64_t pixels = numel(s) / images;
    for (std::size_t i = 0; i < x.size(); ++i) {
        if (y[i] == ignore_label)
            continue;
        if (y[i] != 0 && y[i] != 1)
            throw argument_error("argument 'target' has the label " + std::to_string(y[i]) + " at flat index " +
                                 std::to_string(i) + "; expected 0, 1 or the ignore label " +
                                 std::to_string(ignore_label));
        if (!std::isfinite(x[i]))
            throw argument_error("argument 'score' has a NaN or Inf value at flat index " + std::to_string(i) +
                                 "; expected finite values");
        visit(static_cast<std::int64_t>(i) / pixels, x[i], y[i] == 1);
    }
    return images;
}

}  // namespace vita::metrics::detail
