// Confusion counts and IoU/precision/recall on hand-computed cases, micro vs macro averaging,
// the ignore label, empty denominators, mixed backends and the errors.
#include <catch2/catch.hpp>

#include <cstdint>
#include <limits>
#include <vector>

#include <vita/metrics/confusion.hpp>

#include "support/backends.hpp"

using vita::metrics::average;
using vita::metrics::confusion;

TEMPLATE_LIST_TEST_CASE("confusion counts a hand-computed image at tau = 0.5", "[metrics][confusion]",
                        vita::test::all_makers)
{
    using T = typename TestType::scalar;
    // score : 0.9 0.6 0.5 0.4 | 0.2 0.7 0.1 0.8
    // target:   1   0   1   1 |   0   1 255   0
    // → TP: 0.9, 0.5, 0.7 = 3; FP: 0.6, 0.8 = 2; FN: 0.4 = 1; TN: 0.2 = 1; one pixel ignored.
    const auto score = TestType::template make<2>(
        std::vector<T>{T(0.9), T(0.6), T(0.5), T(0.4), T(0.2), T(0.7), T(0.1), T(0.8)}, {2, 4});
    const auto target =
        TestType::template make<2>(std::vector<T>{T(1), T(0), T(1), T(1), T(0), T(1), T(255), T(0)}, {2, 4});
    confusion m;
    m.add(score, target);
    const auto c = m.counts();
    REQUIRE(c.tp == 3);
    REQUIRE(c.fp == 2);
    REQUIRE(c.fn == 1);
    REQUIRE(c.tn == 1);
    const auto s = m.scores();
    REQUIRE(s.iou == Approx(3.0 / 6.0));
    REQUIRE(s.precision == Approx(3.0 / 5.0));
    REQUIRE(s.recall == Approx(3.0 / 4.0));

    confusion strict({/*threshold=*/0.75});
    strict.add(score, target);
    REQUIRE(strict.counts().tp == 1);
    REQUIRE(strict.counts().fp == 1);
    REQUIRE(strict.scores().precision == Approx(0.5));
}

TEST_CASE("micro averaging sums pixels, macro averages images", "[metrics][confusion]")
{
    // Image 0: TP 1, FP 1 (precision 1/2, recall 1, IoU 1/2). Image 1: TP 3, FN 1 (precision 1,
    // recall 3/4, IoU 3/4). Image 2: every pixel ignored, counted by neither average.
    const vita::test::vec_tensor<double> score{{3, 2, 2}, {0.9, 0.8, 0.1, 0.2, 0.9, 0.9, 0.9, 0.1, 0.7, 0.7, 0.7, 0.7}};
    const vita::test::vec_tensor<double> target{{3, 2, 2}, {1, 0, 0, 0, 1, 1, 1, 1, 255, 255, 255, 255}};
    confusion m;
    m.add(score, target);
    REQUIRE(m.per_image().size() == 3);
    REQUIRE(m.per_image()[2].total() == 0);
    const auto micro = m.scores(average::micro);
    REQUIRE(micro.precision == Approx(4.0 / 5.0));
    REQUIRE(micro.recall == Approx(4.0 / 5.0));
    REQUIRE(micro.iou == Approx(4.0 / 6.0));
    const auto macro = m.scores(average::macro);
    REQUIRE(macro.precision == Approx((0.5 + 1.0) / 2));
    REQUIRE(macro.recall == Approx((1.0 + 0.75) / 2));
    REQUIRE(macro.iou == Approx((0.5 + 0.75) / 2));
}

TEST_CASE("empty denominators give 1, never NaN", "[metrics][confusion]")
{
    const vita::metrics::binary_counts none{0, 0, 0, 10};  // no positive predicted, none to find
    REQUIRE(none.iou() == 1.0);
    REQUIRE(none.precision() == 1.0);
    REQUIRE(none.recall() == 1.0);
    const vita::metrics::binary_counts missed{0, 0, 4, 6};  // nothing predicted, four missed
    REQUIRE(missed.precision() == 1.0);
    REQUIRE(missed.recall() == 0.0);
    REQUIRE(missed.iou() == 0.0);
}

TEST_CASE("score and target may come from different backends and element types", "[metrics][confusion]")
{
    Eigen::Tensor<float, 2, Eigen::RowMajor> score(1, 3);
    score.setValues({{0.2f, 0.6f, 0.9f}});
    Eigen::Tensor<std::uint8_t, 2, Eigen::RowMajor> label(1, 3);
    label.setValues({{0, 1, 255}});
    confusion m;
    m.add(score, label);
    REQUIRE(m.counts().tp == 1);
    REQUIRE(m.counts().tn == 1);
    REQUIRE(m.counts().total() == 2);
}

TEMPLATE_LIST_TEST_CASE("confusion rejects bad input naming the argument", "[metrics][errors]", vita::test::all_makers)
{
    using T = typename TestType::scalar;
    confusion m;
    const auto s4 = TestType::template make<2>(std::vector<T>(4, T(0.5)), {2, 2});
    REQUIRE_THROWS_WITH(m.add(s4, TestType::template make<2>(std::vector<T>(4, T(0)), {1, 4})),
                        Catch::Contains("'target'") && Catch::Contains("(1, 4)") && Catch::Contains("(2, 2)"));
    REQUIRE_THROWS_WITH(m.add(s4, TestType::template make<2>(std::vector<T>{T(0), T(1), T(2), T(0)}, {2, 2})),
                        Catch::Contains("'target'") && Catch::Contains("ignore label 255"));
    REQUIRE_THROWS_WITH(m.add(TestType::template make<2>(std::vector<T>{T(0), std::numeric_limits<T>::quiet_NaN(), T(0), T(0)}, {2, 2}),
                              TestType::template make<2>(std::vector<T>(4, T(1)), {2, 2})),
                        Catch::Contains("'score'") && Catch::Contains("NaN"));
    REQUIRE_THROWS_WITH(m.add(TestType::template make<1>(std::vector<T>(4, T(0)), {4}),
                              TestType::template make<1>(std::vector<T>(4, T(0)), {4})),
                        Catch::Contains("'score'") && Catch::Contains("(H, W) or (B, H, W)"));
    REQUIRE_THROWS_AS(m.scores(), vita::argument_error);  // nothing valid was added
    REQUIRE_THROWS_WITH(confusion({std::numeric_limits<double>::infinity()}), Catch::Contains("'threshold'"));
}
