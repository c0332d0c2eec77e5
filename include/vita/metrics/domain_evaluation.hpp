#pragma once
/// @file
/// The paper's evaluation of one domain (Sec. IV-A, "Evaluation Protocol"): micro IoU, precision
/// and recall of the fused score T at τ = 0.5, the precision–recall curve of T and its AP, and
/// the same for the semantic probability P alone, so that what C and the geometric risks change
/// is visible.

#include <cstdint>
#include <vector>

#include <vita/metrics/confusion.hpp>
#include <vita/metrics/pr_curve.hpp>

namespace vita::metrics {

/// The scores of one map over a domain.
struct map_scores
{
    double iou = 0, precision = 0, recall = 0;  ///< micro, at the threshold
    double ap = 0;                              ///< average precision of the threshold sweep
    std::vector<pr_point> curve;                ///< the sweep, thresholds increasing
    binary_counts counts;                       ///< the pixel counts at the threshold
};

/// Scores of T and P over one domain (a dataset split).
struct domain_scores
{
    map_scores traversability;  ///< T
    map_scores semantic;        ///< P
    std::int64_t images = 0;
};

/// Accumulates T and P against the labels of a domain, image by image or batch by batch.
///
/// Micro averages (pixel counts pooled over the domain, the paper's tables) at `threshold`
/// (paper: τ = 0.5) with `zero_division::zero` for a domain without any predicted or labelled
/// positive (its IoU and precision are then 0, not undefined: a report must give a number);
/// AP as `pr_curve`. Label 255 is ignored. Shapes and errors as `confusion::add`.
///
/// @code
/// vita::metrics::domain_evaluation e;
/// e.add(maps.traversability, maps.probability, label);   // per batch
/// auto s = e.scores();                                     // s.traversability.iou, s.semantic.ap
/// @endcode
class domain_evaluation
{
public:
    explicit domain_evaluation(double threshold = 0.5, int thresholds = 101)
        : t_confusion_(confusion_options{threshold}), p_confusion_(confusion_options{threshold}),
          t_curve_(pr_curve_options{thresholds}), p_curve_(pr_curve_options{thresholds})
    {
    }

    /// Adds one image (H, W) or a batch (B, H, W) of T, P and labels.
    template <class T, class P, class Label>
    void add(const T& traversability, const P& probability, const Label& label)
    {
        t_confusion_.add(traversability, label);
        p_confusion_.add(probability, label);
        t_curve_.add(traversability, label);
        p_curve_.add(probability, label);
    }

    domain_scores scores() const
    {
        domain_scores s;
        s.traversability = of(t_confusion_, t_curve_);
        s.semantic = of(p_confusion_, p_curve_);
        s.images = static_cast<std::int64_t>(t_confusion_.per_image().size());
        return s;
    }

private:
    static map_scores of(const confusion& c, const pr_curve& pr)
    {
        map_scores m;
        m.counts = c.counts();
        m.iou = m.counts.iou(zero_division::zero);
        m.precision = m.counts.precision(zero_division::zero);
        m.recall = m.counts.recall(zero_division::zero);
        m.curve = pr.points();
        m.ap = m.counts.tp + m.counts.fn > 0 ? pr.average_precision() : 0.0;
        return m;
    }

    confusion t_confusion_, p_confusion_;
    pr_curve t_curve_, p_curve_;
};

}  // namespace vita::metrics
