// The threshold sweep: counts at each threshold agree with `confusion`, AP of a perfect ranking is
// 1, AP equals the step-wise (scikit-learn) definition computed by sorting, and the errors.
#include <catch2/catch.hpp>

#include <algorithm>
#include <vector>

#include <vita/metrics/confusion.hpp>
#include <vita/metrics/pr_curve.hpp>

#include "support/backends.hpp"
#include "support/random.hpp"

using vita::metrics::pr_curve;

namespace {

/// scikit-learn's average_precision_score: sort by decreasing score, one step per distinct score.
double sorted_average_precision(const std::vector<double>& score, const std::vector<double>& label)
{
    std::vector<std::size_t> order(score.size());
    for (std::size_t i = 0; i < order.size(); ++i)
        order[i] = i;
    std::sort(order.begin(), order.end(), [&](auto a, auto b) { return score[a] > score[b]; });
    const double positives = static_cast<double>(std::count(label.begin(), label.end(), 1.0));
    double tp = 0, fp = 0, ap = 0, recall = 0;
    for (std::size_t r = 0; r < order.size(); ++r) {
        (label[order[r]] == 1 ? tp : fp) += 1;
        if (r + 1 == order.size() || score[order[r + 1]] != score[order[r]]) {
            ap += (tp / positives - recall) * (tp / (tp + fp));
            recall = tp / positives;
        }
    }
    return ap;
}

}  // namespace

TEMPLATE_LIST_TEST_CASE("a perfect ranking has average precision 1", "[metrics][pr_curve]", vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const auto score = TestType::template make<2>(std::vector<T>{T(0.95), T(0.7), T(0.3), T(0.05), T(0.6), T(0.2)}, {2, 3});
    const auto target = TestType::template make<2>(std::vector<T>{T(1), T(1), T(0), T(0), T(1), T(0)}, {2, 3});
    pr_curve pr;
    pr.add(score, target);
    REQUIRE(pr.average_precision() == Approx(1.0));
    const auto pts = pr.points();
    REQUIRE(pts.size() == 101);
    REQUIRE(pts.front().threshold == 0.0);
    REQUIRE(pts.front().recall == 1.0);
    REQUIRE(pts.front().precision == Approx(0.5));  // everything predicted positive
    REQUIRE(pts.back().threshold == 1.0);
    REQUIRE(pts.back().precision == 1.0);           // nothing predicted: precision 1 by convention
    REQUIRE(pts.back().recall == 0.0);
}

TEST_CASE("average precision equals the sorted step-wise definition for scores on the grid", "[metrics][pr_curve]")
{
    // Scores on the grid of 21 thresholds (multiples of 0.05), labels correlated with them, ties included.
    const std::size_t n = 400;
    const auto u = vita::test::uniform<double>(n, 0, 1, 51);
    const auto noise = vita::test::uniform<double>(n, 0, 1, 52);
    std::vector<double> score(n), label(n);
    for (std::size_t i = 0; i < n; ++i) {
        score[i] = std::round(u[i] * 20) / 20;
        label[i] = noise[i] < 0.2 + 0.6 * u[i] ? 1 : 0;
    }
    pr_curve pr({/*thresholds=*/21});
    pr.add(vita::test::vec_tensor<double>{{20, 20}, score}, vita::test::vec_tensor<double>{{20, 20}, label});
    REQUIRE(pr.average_precision() == Approx(sorted_average_precision(score, label)).epsilon(1e-12));
    REQUIRE(pr.average_precision() < 1.0);
}

TEST_CASE("the counts at each threshold are those of a confusion at that threshold", "[metrics][pr_curve]")
{
    const auto s = vita::test::uniform<double>(300, -0.2, 1.2, 53);  // scores beyond [0, 1] too
    auto y = vita::test::bernoulli<double>(300, 0.4, 54);
    y[5] = 255;
    const vita::test::vec_tensor<double> score{{3, 10, 10}, s}, target{{3, 10, 10}, y};
    pr_curve pr({/*thresholds=*/11});
    pr.add(score, target);
    const auto pts = pr.points();
    for (std::size_t j = 0; j < pr.thresholds().size(); ++j) {
        vita::metrics::confusion at({pr.thresholds()[j]});
        at.add(score, target);
        const auto a = at.counts(), b = pr.counts_at(j);
        INFO("threshold " << pr.thresholds()[j]);
        REQUIRE(a.tp == b.tp);
        REQUIRE(a.fp == b.fp);
        REQUIRE(a.fn == b.fn);
        REQUIRE(a.tn == b.tn);
        REQUIRE(pts[j].precision == Approx(a.precision(vita::metrics::zero_division::one)));
        REQUIRE(pts[j].recall == Approx(a.recall(vita::metrics::zero_division::one)));
    }
}

TEST_CASE("pr_curve rejects too few thresholds and an undefined average precision", "[metrics][errors]")
{
    REQUIRE_THROWS_WITH(pr_curve({/*thresholds=*/1}), Catch::Contains("'thresholds'") && Catch::Contains(">= 2"));
    pr_curve pr;
    pr.add(vita::test::vec_tensor<double>{{1, 2}, {0.3, 0.8}}, vita::test::vec_tensor<double>{{1, 2}, {0, 0}});
    REQUIRE_THROWS_WITH(pr.average_precision(), Catch::Contains("no positive"));
}
