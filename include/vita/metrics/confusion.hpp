#pragma once
/// @file
/// Binary confusion counts at a threshold, and IoU, precision and recall from them (ViTA's
/// evaluation protocol), micro- or macro-averaged over images.

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <vita/core/error.hpp>
#include <vita/metrics/detail/labelled_pixels.hpp>

namespace vita::metrics {

/// IoU, precision and recall, each in [0, 1].
struct binary_scores
{
    double iou = 0;
    double precision = 0;
    double recall = 0;
};

/// The pixel counts of a binary confusion matrix.
///
/// \f[ \text{IoU} = \frac{TP}{TP+FP+FN},\quad \text{Prec.} = \frac{TP}{TP+FP},\quad \text{Rec.} = \frac{TP}{TP+FN} \f]
/// Paper: Section IV-A, "Evaluation Protocol".
///
/// Empty denominators: a ratio whose denominator is 0 has a numerator of 0 too, and is defined as
/// 1 — nothing was to be found (recall), nothing was wrongly predicted (precision), prediction
/// and target agree that there is no positive (IoU). No function returns NaN.
///
/// @code
/// vita::metrics::binary_counts c{/*tp=*/8, /*fp=*/2, /*fn=*/2, /*tn=*/88};
/// double iou = c.iou();   // 8 / 12
/// @endcode
struct binary_counts
{
    std::int64_t tp = 0;
    std::int64_t fp = 0;
    std::int64_t fn = 0;
    std::int64_t tn = 0;

    static double ratio(std::int64_t num, std::int64_t den) { return den == 0 ? 1.0 : double(num) / double(den); }

    double iou() const { return ratio(tp, tp + fp + fn); }
    double precision() const { return ratio(tp, tp + fp); }
    double recall() const { return ratio(tp, tp + fn); }
    binary_scores scores() const { return {iou(), precision(), recall()}; }
    std::int64_t total() const { return tp + fp + fn + tn; }

    binary_counts& operator+=(const binary_counts& o)
    {
        tp += o.tp;
        fp += o.fp;
        fn += o.fn;
        tn += o.tn;
        return *this;
    }
};

/// How scores are averaged over images: `micro` from the dataset-level pixel counts (the
/// default, as the paper's tables), `macro` as the mean of the per-image scores.
enum class average
{
    micro,
    macro
};

/// Parameters of `confusion`, fixed at construction (they decide how pixels are counted).
struct confusion_options
{
    double threshold = 0.5;  ///< τ: a pixel is predicted positive iff score >= τ (paper: τ = 0.5)
    int ignore_label = 255;  ///< target pixels with this label are not counted
};

/// Accumulates binary confusion counts per image over a data set.
///
/// \f[ \hat y = [\,s \ge \tau\,],\qquad \text{micro: } \mathrm{IoU}\Bigl(\textstyle\sum_b TP_b, \sum_b FP_b, \sum_b FN_b\Bigr),
///     \qquad \text{macro: } \tfrac{1}{B'}\textstyle\sum_b \mathrm{IoU}(TP_b, FP_b, FN_b) \f]
/// (likewise for precision and recall). Paper: Section IV-A, "Evaluation Protocol" (τ = 0.5).
/// Macro averaging runs over the B' images with at least one labelled pixel; an image whose pixels
/// are all ignored counts for neither average.
///
/// Shapes: `add(score, target)` takes (H, W) (one image) or (B, H, W) maps of any backend, not
/// necessarily the same one; `score` is continuous (e.g. T or P), `target` holds 0, 1 or the
/// ignore label. Throws `vita::shape_error` for other or mismatched shapes and
/// `vita::argument_error` for NaN/Inf scores or other labels, naming the argument.
///
/// @code
/// vita::metrics::confusion m;                 // τ = 0.5, ignore 255
/// m.add(out.traversability, label);           // once per image or batch
/// auto s = m.scores();                        // micro; m.scores(vita::metrics::average::macro)
/// @endcode
class confusion
{
public:
    explicit confusion(confusion_options options = {}) : options_(options)
    {
        if (!std::isfinite(options_.threshold))
            throw argument_error("argument 'threshold' is " + std::to_string(options_.threshold) +
                                 " but must be finite");
    }

    /// Counts one image (H, W) or a batch (B, H, W).
    template <class Score, class Target>
    void add(const Score& score, const Target& target)
    {
        const auto in = detail::read_labelled(score, target, options_.ignore_label);
        for (std::int64_t b = 0; b < in.images; ++b) {
            binary_counts c;
            for (std::int64_t i = b * in.pixels; i < (b + 1) * in.pixels; ++i) {
                if (in.target[i] == options_.ignore_label)
                    continue;
                const bool positive = in.target[i] == 1, predicted = in.score[i] >= options_.threshold;
                (predicted ? (positive ? c.tp : c.fp) : (positive ? c.fn : c.tn)) += 1;
            }
            images_.push_back(c);
        }
    }

    /// The dataset-level counts (the sum over images).
    binary_counts counts() const
    {
        binary_counts total;
        for (const auto& c : images_)
            total += c;
        return total;
    }

    /// The counts of each image added so far, in order.
    const std::vector<binary_counts>& per_image() const { return images_; }

    /// IoU, precision and recall; throws `vita::argument_error` if no labelled pixel was added.
    binary_scores scores(average how = average::micro) const
    {
        if (how == average::micro) {
            const binary_counts total = counts();
            require_pixels(total.total());
            return total.scores();
        }
        binary_scores mean;
        std::int64_t n = 0;
        for (const auto& c : images_) {
            if (c.total() == 0)
                continue;
            const binary_scores s = c.scores();
            mean.iou += s.iou;
            mean.precision += s.precision;
            mean.recall += s.recall;
            ++n;
        }
        require_pixels(n);
        return {mean.iou / n, mean.precision / n, mean.recall / n};
    }

    const confusion_options& options() const { return options_; }

private:
    static void require_pixels(std::int64_t n)
    {
        if (n == 0)
            throw argument_error("confusion: no labelled pixel has been added (every target pixel is ignored "
                                 "or nothing was added)");
    }

    confusion_options options_;
    std::vector<binary_counts> images_;
};

}  // namespace vita::metrics
