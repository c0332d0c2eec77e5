#pragma once
/// @file
/// Binary confusion counts at a threshold, and IoU, precision and recall from them (ViTA's
/// evaluation protocol), micro- or macro-averaged over images.

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <vita/core/error.hpp>
#include <vita/metrics/detail/labelled_pixels.hpp>

namespace vita::metrics {

/// What a ratio whose denominator is 0 is worth (its numerator is then 0 too), as torchmetrics'
/// `zero_division`. It happens when an image has no positive in the prediction (precision), none
/// in the target (recall), or none in both (IoU: prediction and target agree that there is
/// nothing to find).
///  - `skip`: the ratio is undefined. A macro average leaves the image out of that score (the
///    default: an empty image says nothing about how well positives are found); a single ratio,
///    or a micro ratio of a data set without any positive, has no value and throws.
///  - `zero`: 0 (torchmetrics' and scikit-learn's default; penalises empty images).
///  - `one`: 1 (nothing was to be found, nothing was wrongly predicted; inflates macro scores).
enum class zero_division
{
    skip,
    zero,
    one
};

/// IoU, precision and recall, each in [0, 1], and how many images each one averages.
struct binary_scores
{
    double iou = 0;
    double precision = 0;
    double recall = 0;

    /// The number of images behind each score: for a macro average the images whose ratio is
    /// defined under the zero-division rule; for micro the images with a labelled pixel (pooled
    /// into one ratio); 1 for the scores of one `binary_counts`.
    struct image_counts
    {
        std::int64_t iou = 0;
        std::int64_t precision = 0;
        std::int64_t recall = 0;
    } images;
};

/// The pixel counts of a binary confusion matrix.
///
/// \f[ \text{IoU} = \frac{TP}{TP+FP+FN},\quad \text{Prec.} = \frac{TP}{TP+FP},\quad \text{Rec.} = \frac{TP}{TP+FN} \f]
/// Paper: Section IV-A, "Evaluation Protocol".
///
/// Empty denominators follow the `zero_division` argument, which has no default: `zero` gives 0,
/// `one` gives 1, and `skip` throws `vita::argument_error` for that ratio (a single ratio cannot
/// be left out of anything). No function returns NaN.
///
/// @code
/// vita::metrics::binary_counts c{/*tp=*/8, /*fp=*/2, /*fn=*/2, /*tn=*/88};
/// double iou = c.iou(vita::metrics::zero_division::zero);   // 8 / 12
/// @endcode
struct binary_counts
{
    std::int64_t tp = 0;
    std::int64_t fp = 0;
    std::int64_t fn = 0;
    std::int64_t tn = 0;

    /// num / den, or the value `zd` gives 0/0: nothing for `skip`.
    static std::optional<double> ratio(std::int64_t num, std::int64_t den, zero_division zd)
    {
        if (den != 0)
            return double(num) / double(den);
        if (zd == zero_division::skip)
            return std::nullopt;
        return zd == zero_division::one ? 1.0 : 0.0;
    }

    std::int64_t iou_denominator() const { return tp + fp + fn; }
    std::int64_t precision_denominator() const { return tp + fp; }
    std::int64_t recall_denominator() const { return tp + fn; }

    double iou(zero_division zd) const { return defined(ratio(tp, iou_denominator(), zd), "iou"); }
    double precision(zero_division zd) const { return defined(ratio(tp, precision_denominator(), zd), "precision"); }
    double recall(zero_division zd) const { return defined(ratio(tp, recall_denominator(), zd), "recall"); }
    binary_scores scores(zero_division zd) const { return {iou(zd), precision(zd), recall(zd), {1, 1, 1}}; }
    std::int64_t total() const { return tp + fp + fn + tn; }

    binary_counts& operator+=(const binary_counts& o)
    {
        tp += o.tp;
        fp += o.fp;
        fn += o.fn;
        tn += o.tn;
        return *this;
    }

private:
    static double defined(std::optional<double> r, const char* what)
    {
        if (!r)
            throw argument_error("argument 'zero_division' is skip, but " + std::string(what) +
                                 " is 0/0 here (no positive pixel in the prediction or the target it counts); "
                                 "pass zero_division::zero or zero_division::one to give it a value");
        return *r;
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
///     \qquad \text{macro: } \tfrac{1}{|B'|}\textstyle\sum_{b \in B'} \mathrm{IoU}(TP_b, FP_b, FN_b) \f]
/// (likewise for precision and recall). Paper: Section IV-A, "Evaluation Protocol" (τ = 0.5); a
/// pixel is predicted positive iff its score is ≥ τ.
///
/// Only images with at least one labelled pixel are evaluated; an image whose pixels are all
/// ignored counts for neither average. B' is those images, less — under `zero_division::skip`,
/// the default — the images where that score is 0/0 (no positive in prediction or target for
/// IoU, nothing predicted for precision, nothing to find for recall), so B' may differ per score
/// and `binary_scores::images` reports its size. With `zero` or `one` every evaluated image
/// counts. The micro ratios pool the pixels of the whole data set: their denominators are 0 only
/// if the data set has no positive at all, so the paper's micro numbers do not depend on the
/// zero-division rule (`skip` then throws rather than inventing a value).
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

    /// IoU, precision and recall averaged as `how` says, 0/0 resolved by `zd` (see the class
    /// comment). Throws `vita::argument_error` if no labelled pixel was added, or if a score has
    /// no image with a defined value under `zero_division::skip`.
    binary_scores scores(average how = average::micro, zero_division zd = zero_division::skip) const
    {
        binary_scores out;
        if (how == average::micro) {
            const binary_counts total = counts();
            const std::int64_t evaluated = evaluated_images();
            require_pixels(evaluated);
            out.iou = pooled(binary_counts::ratio(total.tp, total.iou_denominator(), zd), "iou");
            out.precision = pooled(binary_counts::ratio(total.tp, total.precision_denominator(), zd), "precision");
            out.recall = pooled(binary_counts::ratio(total.tp, total.recall_denominator(), zd), "recall");
            out.images = {evaluated, evaluated, evaluated};
            return out;
        }
        require_pixels(evaluated_images());
        double iou = 0, precision = 0, recall = 0;  // sums over the images where each is defined
        for (const auto& c : images_) {
            if (c.total() == 0)
                continue;
            add_if_defined(binary_counts::ratio(c.tp, c.iou_denominator(), zd), iou, out.images.iou);
            add_if_defined(binary_counts::ratio(c.tp, c.precision_denominator(), zd), precision, out.images.precision);
            add_if_defined(binary_counts::ratio(c.tp, c.recall_denominator(), zd), recall, out.images.recall);
        }
        out.iou = macro_mean(iou, out.images.iou, "iou");
        out.precision = macro_mean(precision, out.images.precision, "precision");
        out.recall = macro_mean(recall, out.images.recall, "recall");
        return out;
    }

    const confusion_options& options() const { return options_; }

private:
    std::int64_t evaluated_images() const
    {
        std::int64_t n = 0;
        for (const auto& c : images_)
            n += c.total() > 0;
        return n;
    }

    static void add_if_defined(std::optional<double> r, double& sum, std::int64_t& images)
    {
        if (r) {
            sum += *r;
            ++images;
        }
    }

    static double pooled(std::optional<double> r, const char* what)
    {
        if (!r)
            throw argument_error("argument 'zero_division' is skip, but the micro " + std::string(what) +
                                 " is 0/0: the data set has no positive pixel in the prediction or the target "
                                 "it counts; pass zero_division::zero or zero_division::one to give it a value");
        return *r;
    }

    static double macro_mean(double sum, std::int64_t images, const char* what)
    {
        if (images == 0)
            throw argument_error("argument 'zero_division' is skip, but the macro " + std::string(what) +
                                 " is 0/0 on every image; pass zero_division::zero or zero_division::one to "
                                 "give it a value");
        return sum / static_cast<double>(images);
    }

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
