#pragma once
/// @file
/// Accuracy of a map against a true traversability grid: per-cell IoU, precision and recall of
/// the traversable class over the *observed* cells, as a function of the distance to the robot's
/// path.
///
/// A known cell is predicted traversable when T ≥ τ; a true cell is traversable when its label is
/// 1 (0 untraversable, any other value unlabelled and left out). The distance of a cell is that of
/// its centre to the nearest path position (the robot was there: for one frame, the distance to
/// the robot). Counts are `metrics::binary_counts`, whose IoU = TP/(TP+FP+FN) etc. they share.
///
/// @code
/// auto rows = vita::bev::evaluate(map.snapshot(), truth, positions, {0, 5, 10, 20});  // three bins and the total
/// double iou = rows.back().counts.iou(vita::metrics::zero_division::zero);
/// @endcode

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <vita/bev/layers.hpp>
#include <vita/bev/pose.hpp>
#include <vita/core/check.hpp>
#include <vita/metrics/confusion.hpp>

namespace vita::bev {

/// The counts of one distance bin [near, far) (the last row: all cells, near = 0, far = ∞).
struct range_counts
{
    double near = 0, far = 0;
    metrics::binary_counts counts;
};

/// Per-bin counts for the bin edges `edges` (increasing, ≥ 2 values), then one row over every
/// observed cell. Throws `vita::shape_error` when `truth` has not one label per cell,
/// `vita::argument_error` for bad edges, threshold or an empty path.
inline std::vector<range_counts> evaluate(const layers& map, const std::vector<std::uint8_t>& truth,
                                          const std::vector<vec3>& path, const std::vector<double>& edges,
                                          double threshold = 0.5)
{
    const grid_spec& g = map.grid;
    check_same_shape({static_cast<std::int64_t>(truth.size())}, "truth", {g.cells()}, "map");
    check_arg(!path.empty(), "path", "is empty but needs at least one robot position");
    check_arg(edges.size() >= 2, "edges", "needs at least two bin edges");
    for (std::size_t k = 1; k < edges.size(); ++k)
        check_arg(edges[k] > edges[k - 1], "edges", "must increase");
    check_arg(threshold >= 0 && threshold <= 1, "threshold", "is " + std::to_string(threshold) + " but must be in [0, 1]");
    std::vector<range_counts> rows(edges.size());
    for (std::size_t k = 0; k + 1 < edges.size(); ++k)
        rows[k] = {edges[k], edges[k + 1], {}};
    rows.back() = {0, std::numeric_limits<double>::infinity(), {}};
    for (std::int64_t r = 0; r < g.rows; ++r)
        for (std::int64_t c = 0; c < g.cols; ++c) {
            const auto i = static_cast<std::size_t>(r * g.cols + c);
            if (!map.known(i) || truth[i] > 1)
                continue;
            const bool predicted = map.traversability[i] >= threshold, actual = truth[i] == 1;
            double d2 = std::numeric_limits<double>::infinity();
            for (const vec3& p : path)
                d2 = std::min(d2, (g.x_of(c) - p.x) * (g.x_of(c) - p.x) + (g.y_of(r) - p.y) * (g.y_of(r) - p.y));
            const double d = std::sqrt(d2);
            for (auto& row : rows) {
                if (d < row.near || d >= row.far)
                    continue;
                auto& m = row.counts;
                (predicted ? (actual ? m.tp : m.fp) : (actual ? m.fn : m.tn)) += 1;
            }
        }
    return rows;
}

}  // namespace vita::bev
