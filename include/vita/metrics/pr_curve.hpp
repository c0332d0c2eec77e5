#pragma once
/// @file
/// The precision–recall curve of a continuous score over a grid of thresholds, and its average
/// precision: the threshold-free view the paper argues for (Section IV-B).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <vita/core/error.hpp>
#include <vita/metrics/confusion.hpp>
#include <vita/metrics/detail/labelled_pixels.hpp>

namespace vita::metrics {

/// One point of a precision–recall curve.
struct pr_point
{
    double threshold = 0;
    double precision = 0;
    double recall = 0;
};

/// Parameters of `pr_curve`, fixed at construction.
struct pr_curve_options
{
    int thresholds = 101;    ///< n >= 2 thresholds t_j = j / (n − 1) in [0, 1] (default: steps of 0.01)
    int ignore_label = 255;  ///< target pixels with this label are not counted
};

/// Accumulates a threshold sweep over a data set: the confusion counts at every threshold of a
/// uniform grid, from one histogram pass per image.
///
/// \f[ TP_j = \#\{s \ge t_j,\ y = 1\},\quad P_j = \frac{TP_j}{TP_j + FP_j},\quad R_j = \frac{TP_j}{\#\{y = 1\}},\qquad
///     \mathrm{AP} = \sum_{j=0}^{n-1} (R_j - R_{j+1})\,P_j,\quad R_n = 0 \f]
/// AP is the step-wise (non-interpolated) area under the curve, the definition of scikit-learn's
/// `average_precision_score`: each recall increment is weighted by the precision at which it is
/// reached. It equals scikit-learn's value whenever the scores lie on the threshold grid;
/// otherwise each score is floored to the grid (resolution 1/(n − 1)), which can only merge
/// neighbouring ranks. A perfect ranking separated by a grid threshold gives AP = 1. Counts are
/// micro (dataset-level); a point's 0/0 is `zero_division::one` (precision 1 where nothing is
/// predicted, as scikit-learn's `precision_recall_curve` ends; AP does not depend on it, since that
/// point is weighted by a zero recall step). A pixel is counted positive at t_j iff score ≥ t_j.
///
/// Paper: the paper evaluates at τ = 0.5 (Section IV-A) and notes that the recall loss is "an
/// artifact of binary thresholding" that planners consuming the continuous score do not see
/// (Section IV-B); this curve measures the continuous score.
///
/// Shapes: `add(score, target)` as `confusion::add`. Throws `vita::argument_error` for fewer than
/// 2 thresholds, and from `average_precision` if no positive pixel was added.
///
/// @code
/// vita::metrics::pr_curve pr;                     // 101 thresholds
/// pr.add(out.traversability, label);
/// double ap = pr.average_precision();
/// @endcode
class pr_curve
{
public:
    explicit pr_curve(pr_curve_options options = {}) : options_(options)
    {
        if (options_.thresholds < 2)
            throw argument_error("argument 'thresholds' is " + std::to_string(options_.thresholds) +
                                 " but must be >= 2");
        const auto n = static_cast<std::size_t>(options_.thresholds);
        grid_.resize(n);
        for (std::size_t j = 0; j < n; ++j)
            grid_[j] = static_cast<double>(j) / static_cast<double>(n - 1);
        positives_.assign(n, 0);
        negatives_.assign(n, 0);
    }

    /// Counts one image (H, W) or a batch (B, H, W).
    template <class Score, class Target>
    void add(const Score& score, const Target& target)
    {
        const auto in = detail::read_labelled(score, target, options_.ignore_label);
        for (std::size_t i = 0; i < in.score.size(); ++i) {
            if (in.target[i] == options_.ignore_label)
                continue;
            const bool positive = in.target[i] == 1;
            const std::int64_t j = bin(in.score[i]);
            if (j < 0)
                (positive ? below_positives_ : below_negatives_) += 1;
            else
                (positive ? positives_ : negatives_)[static_cast<std::size_t>(j)] += 1;
        }
    }

    /// The confusion counts at threshold t_j (a pixel is positive iff its score >= t_j).
    binary_counts counts_at(std::size_t j) const
    {
        binary_counts c;
        for (std::size_t i = j; i < grid_.size(); ++i) {
            c.tp += positives_[i];
            c.fp += negatives_[i];
        }
        c.fn = total_positives() - c.tp;
        c.tn = total_negatives() - c.fp;
        return c;
    }

    /// The curve, one point per threshold in increasing order (recall decreasing).
    std::vector<pr_point> points() const
    {
        std::vector<pr_point> out;
        out.reserve(grid_.size());
        binary_counts c;
        c.fn = total_positives();
        c.tn = total_negatives();
        for (std::size_t j = grid_.size(); j-- > 0;) {  // from the top threshold down: counts grow
            c.tp += positives_[j];
            c.fn -= positives_[j];
            c.fp += negatives_[j];
            c.tn -= negatives_[j];
            // 0/0 is 1: precision where nothing is predicted (scikit-learn's end point; AP weights it
            // by a zero recall step), recall where nothing is to be found (AP then throws)
            out.push_back({grid_[j], c.precision(zero_division::one), c.recall(zero_division::one)});
        }
        std::reverse(out.begin(), out.end());
        return out;
    }

    /// Step-wise average precision; throws `vita::argument_error` if no positive pixel was added.
    double average_precision() const
    {
        if (total_positives() == 0)
            throw argument_error("pr_curve: no positive target pixel has been added, so average precision is "
                                 "undefined");
        const auto curve = points();
        double ap = 0, higher_recall = 0;
        for (std::size_t j = curve.size(); j-- > 0;) {
            ap += (curve[j].recall - higher_recall) * curve[j].precision;
            higher_recall = curve[j].recall;
        }
        return ap;
    }

    const std::vector<double>& thresholds() const { return grid_; }
    const pr_curve_options& options() const { return options_; }

private:
    /// The largest j with t_j <= s, or −1 if s < t_0 (exact at the grid points).
    std::int64_t bin(double s) const
    {
        const auto last = static_cast<std::int64_t>(grid_.size()) - 1;
        std::int64_t j = static_cast<std::int64_t>(std::floor(std::clamp(s * static_cast<double>(last), -1.0,
                                                                          static_cast<double>(last))));
        while (j < last && grid_[static_cast<std::size_t>(j + 1)] <= s)
            ++j;
        while (j >= 0 && grid_[static_cast<std::size_t>(j)] > s)
            --j;
        return j;
    }

    std::int64_t total_positives() const
    {
        std::int64_t n = below_positives_;
        for (auto c : positives_)
            n += c;
        return n;
    }

    std::int64_t total_negatives() const
    {
        std::int64_t n = below_negatives_;
        for (auto c : negatives_)
            n += c;
        return n;
    }

    pr_curve_options options_;
    std::vector<double> grid_;
    std::vector<std::int64_t> positives_, negatives_;  // per threshold bin [t_j, t_{j+1})
    std::int64_t below_positives_ = 0, below_negatives_ = 0;
};

}  // namespace vita::metrics
