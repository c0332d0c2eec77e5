// vita/metrics/domain_evaluation.hpp: T and P of a known prediction against hand-computed counts,
// on every backend.
#include <catch2/catch.hpp>

#include <vector>

#include <vita/metrics/domain_evaluation.hpp>

#include "support/backends.hpp"

TEMPLATE_LIST_TEST_CASE("domain evaluation: T and P against hand-computed counts, ignore excluded, AP of a perfect ranking",
                        "[metrics][domain]", vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const auto make = [](std::vector<T> v) { return TestType::template make<2>(v, {2, 4}); };
    const auto label = make({T(1), T(1), T(0), T(255), T(0), T(1), T(0), T(0)});
    // T at 0.5: TP 1 (0.9), FN 2 (0.4, 0.2), FP 1 (0.6), TN 3; the 0.99 is ignored
    const auto t = make({T(0.9), T(0.4), T(0.6), T(0.99), T(0.1), T(0.2), T(0.3), T(0)});
    // P ranks every positive above every negative: TP 2, FN 1 (0.45), FP 0
    const auto p = make({T(0.9), T(0.8), T(0.3), T(0), T(0.2), T(0.45), T(0.1), T(0.05)});
    vita::metrics::domain_evaluation e;
    e.add(t, p, label);
    const auto s = e.scores();
    CHECK(s.images == 1);
    CHECK(s.traversability.counts.tp == 1);
    CHECK(s.traversability.counts.fp == 1);
    CHECK(s.traversability.counts.fn == 2);
    CHECK(s.traversability.counts.tn == 3);
    CHECK(s.traversability.iou == Approx(1.0 / 4));
    CHECK(s.traversability.precision == Approx(1.0 / 2));
    CHECK(s.traversability.recall == Approx(1.0 / 3));
    CHECK(s.semantic.iou == Approx(2.0 / 3));
    CHECK(s.semantic.precision == Approx(1.0));
    CHECK(s.semantic.recall == Approx(2.0 / 3));
    CHECK(s.semantic.ap == Approx(1.0));
    CHECK(s.traversability.ap < 1.0);
    CHECK(s.traversability.curve.size() == 101);
}

TEMPLATE_LIST_TEST_CASE("domain evaluation: a domain without positives scores 0, not NaN", "[metrics][domain]",
                        vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const auto label = TestType::template make<2>(std::vector<T>{T(0), T(0), T(255)}, {1, 3});
    const auto score = TestType::template make<2>(std::vector<T>{T(0.1), T(0.2), T(0.9)}, {1, 3});
    vita::metrics::domain_evaluation e;
    e.add(score, score, label);
    const auto s = e.scores();
    CHECK(s.traversability.iou == 0.0);
    CHECK(s.traversability.precision == 0.0);
    CHECK(s.traversability.ap == 0.0);
}
