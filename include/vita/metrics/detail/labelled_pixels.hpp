#pragma once
/// @file
/// The input handling shared by the metrics (not part of the public API): checks a score map and
/// its label map and copies both to the host.

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <vita/backend/backend.hpp>
#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/core/shape.hpp>

namespace vita::metrics::detail {

/// A score map and its labels on the host, checked: `images` maps of `pixels` values each.
struct labelled_pixels
{
    std::int64_t images = 0, pixels = 0;
    std::vector<double> score, target;
};

/// Copies `score` and `target` to the host after checking that both are (H, W) or both
/// (B, H, W), that the labels are 0, 1 or `ignore_label` and that the labelled scores are finite.
template <class Score, class Target>
labelled_pixels read_labelled(const Score& score, const Target& target, int ignore_label)
{
    const shape_t s = backend_for_t<Score>::shape(score);
    if (s.size() == 2)
        check_rank(s, "score", {"H", "W"});
    else if (s.size() == 3)
        check_rank(s, "score", {"B", "H", "W"});
    else
        throw shape_error("argument 'score' has shape " + to_string(s) + " but expected (H, W) or (B, H, W)");
    check_same_shape(backend_for_t<Target>::shape(target), "target", s, "score");

    labelled_pixels in;
    in.images = s.size() == 2 ? 1 : s[0];
    in.pixels = numel(s) / in.images;
    in.score = backend_for_t<Score>::template to_host<double>(score);
    in.target = backend_for_t<Target>::template to_host<double>(target);
    for (std::size_t i = 0; i < in.score.size(); ++i) {
        const double y = in.target[i];
        if (y == ignore_label)
            continue;
        if (y != 0 && y != 1)
            throw argument_error("argument 'target' has the label " + std::to_string(y) + " at flat index " +
                                 std::to_string(i) + "; expected 0, 1 or the ignore label " +
                                 std::to_string(ignore_label));
        if (!std::isfinite(in.score[i]))
            throw argument_error("argument 'score' has a NaN or Inf value at flat index " + std::to_string(i) +
                                 "; expected finite values");
    }
    return in;
}

}  // namespace vita::metrics::detail
