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
    REQUIRE((macro.images.iou == 2 && macro.images.precision == 2 && macro.images.recall == 2));
}

TEST_CASE("empty denominators follow zero_division, never NaN", "[metrics][confusion]")
{
    using vita::metrics::zero_division;
    const vita::metrics::binary_counts none{0, 0, 0, 10};  // no positive predicted, none to find
    REQUIRE(none.iou(zero_division::one) == 1.0);
    REQUIRE(none.precision(zero_division::one) == 1.0);
    REQUIRE(none.recall(zero_division::one) == 1.0);
    REQUIRE(none.iou(zero_division::zero) == 0.0);
    REQUIRE(none.precision(zero_division::zero) == 0.0);
    REQUIRE(none.recall(zero_division::zero) == 0.0);
    REQUIRE_THROWS_WITH(none.iou(zero_division::skip),
                        Catch::Contains("'zero_division'") && Catch::Contains("iou is 0/0"));
    const vita::metrics::binary_counts missed{0, 0, 4, 6};  // nothing predicted, four missed
    REQUIRE(missed.precision(zero_division::one) == 1.0);
    REQUIRE(missed.precision(zero_division::zero) == 0.0);
    REQUIRE_THROWS_WITH(missed.precision(zero_division::skip), Catch::Contains("precision is 0/0"));
    for (auto zd : {zero_division::skip, zero_division::zero, zero_division::one}) {
        REQUIRE(missed.recall(zd) == 0.0);  // defined ratios ignore the rule
        REQUIRE(missed.iou(zd) == 0.0);
    }
}

TEST_CASE("macro averages skip images without positives by default and report how many they average",
          "[metrics][confusion]")
{
    using vita::metrics::zero_division;
    // Four images of 8 pixels (score 0.9 = predicted, 0.1 = not, 0.5 = predicted: score >= τ):
    //   image 0: TP 3, FP 1, FN 1, TN 3 → IoU 3/5, precision 3/4, recall 3/4
    //   image 1: TP 1, FP 2, FN 2, TN 3 → IoU 1/5, precision 1/3, recall 1/3
    //   image 2: TP 2, FP 0, FN 2, TN 4 → IoU 2/4, precision 2/2, recall 2/4
    //   image 3: TP 0, FP 0, FN 0, TN 8 → every ratio 0/0 (no traversable pixel, none predicted)
    const vita::test::vec_tensor<double> score{
        {4, 2, 4},
        {0.9, 0.9, 0.5, 0.9, 0.1, 0.1, 0.1, 0.1, /**/ 0.9, 0.9, 0.5, 0.1, 0.1, 0.1, 0.1, 0.1,
         0.9, 0.5, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, /**/ 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1}};
    const vita::test::vec_tensor<double> target{
        {4, 2, 4},
        {1, 1, 1, 0, 1, 0, 0, 0, /**/ 1, 0, 0, 1, 1, 0, 0, 0,
         1, 1, 1, 1, 0, 0, 0, 0, /**/ 0, 0, 0, 0, 0, 0, 0, 0}};
    confusion m;
    m.add(score, target);
    const auto& c = m.per_image();
    REQUIRE(c.size() == 4);
    REQUIRE((c[0].tp == 3 && c[0].fp == 1 && c[0].fn == 1 && c[0].tn == 3));
    REQUIRE((c[1].tp == 1 && c[1].fp == 2 && c[1].fn == 2 && c[1].tn == 3));
    REQUIRE((c[2].tp == 2 && c[2].fp == 0 && c[2].fn == 2 && c[2].tn == 4));
    REQUIRE((c[3].tp == 0 && c[3].fp == 0 && c[3].fn == 0 && c[3].tn == 8));

    const auto skip = m.scores(average::macro);  // the default rule
    REQUIRE(skip.iou == Approx((0.6 + 0.2 + 0.5) / 3));
    REQUIRE(skip.precision == Approx((0.75 + 1.0 / 3 + 1.0) / 3));
    REQUIRE(skip.recall == Approx((0.75 + 1.0 / 3 + 0.5) / 3));
    REQUIRE((skip.images.iou == 3 && skip.images.precision == 3 && skip.images.recall == 3));
    const auto one = m.scores(average::macro, zero_division::one);  // the empty image scores 1
    REQUIRE(one.iou == Approx((0.6 + 0.2 + 0.5 + 1) / 4));
    REQUIRE(one.precision == Approx((0.75 + 1.0 / 3 + 1.0 + 1) / 4));
    REQUIRE((one.images.iou == 4 && one.images.precision == 4 && one.images.recall == 4));
    const auto zero = m.scores(average::macro, zero_division::zero);  // the empty image scores 0
    REQUIRE(zero.iou == Approx((0.6 + 0.2 + 0.5) / 4));
    REQUIRE(zero.recall == Approx((0.75 + 1.0 / 3 + 0.5) / 4));
    REQUIRE(zero.images.iou == 4);
    // micro pools TP 6, FP 3, FN 5 over the data set: the same under every rule
    for (auto zd : {zero_division::skip, zero_division::zero, zero_division::one}) {
        const auto micro = m.scores(average::micro, zd);
        REQUIRE(micro.iou == Approx(6.0 / 14));
        REQUIRE(micro.precision == Approx(6.0 / 9));
        REQUIRE(micro.recall == Approx(6.0 / 11));
        REQUIRE(micro.images.iou == 4);
    }
}

TEST_CASE("under skip each macro score averages the images where it is defined", "[metrics][confusion]")
{
    using vita::metrics::zero_division;
    // image 0: TP 0, FP 2, FN 0 → IoU 0, precision 0, recall 0/0 (nothing to find)
    // image 1: TP 0, FP 0, FN 3 → IoU 0, precision 0/0 (nothing predicted), recall 0
    // image 2: TP 2, FP 1, FN 1 → IoU 1/2, precision 2/3, recall 2/3
    // image 3: every pixel ignored → not evaluated under any rule
    const vita::test::vec_tensor<double> score{
        {4, 1, 6},
        {0.9, 0.9, 0.1, 0.1, 0.1, 0.1, /**/ 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, /**/ 0.9, 0.9, 0.9, 0.1, 0.1, 0.1,
         /**/ 0.9, 0.9, 0.9, 0.9, 0.9, 0.9}};
    const vita::test::vec_tensor<double> target{
        {4, 1, 6},
        {0, 0, 0, 0, 0, 0, /**/ 1, 1, 1, 0, 0, 0, /**/ 1, 1, 0, 1, 0, 0, /**/ 255, 255, 255, 255, 255, 255}};
    confusion m;
    m.add(score, target);
    const auto skip = m.scores(average::macro, zero_division::skip);
    REQUIRE(skip.images.iou == 3);
    REQUIRE(skip.images.precision == 2);
    REQUIRE(skip.images.recall == 2);
    REQUIRE(skip.iou == Approx(0.5 / 3));
    REQUIRE(skip.precision == Approx((0 + 2.0 / 3) / 2));
    REQUIRE(skip.recall == Approx((0 + 2.0 / 3) / 2));
    const auto one = m.scores(average::macro, zero_division::one);
    REQUIRE((one.images.precision == 3 && one.images.recall == 3));
    REQUIRE(one.precision == Approx((0 + 1 + 2.0 / 3) / 3));
    REQUIRE(one.recall == Approx((1 + 0 + 2.0 / 3) / 3));
    REQUIRE(m.scores(average::micro).images.iou == 3);

    // a data set without any positive: skip leaves no value, zero and one give theirs
    confusion empty;
    empty.add(vita::test::vec_tensor<double>{{1, 4}, {0.1, 0.2, 0.3, 0.4}},
              vita::test::vec_tensor<double>{{1, 4}, {0, 0, 0, 0}});
    REQUIRE_THROWS_WITH(empty.scores(average::micro), Catch::Contains("'zero_division'") && Catch::Contains("micro iou"));
    REQUIRE_THROWS_WITH(empty.scores(average::macro), Catch::Contains("'zero_division'") && Catch::Contains("macro iou"));
    REQUIRE(empty.scores(average::micro, zero_division::one).iou == 1.0);
    REQUIRE(empty.scores(average::macro, zero_division::zero).recall == 0.0);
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
