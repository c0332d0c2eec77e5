// Multi-hypothesis strategies: their limits and identities on every backend. (PDT, the paper's
// per-hypothesis loss that they reduce, is tested in tests/loss/test_pdt.cpp.)
#include <catch2/catch.hpp>

#include <algorithm>
#include <limits>

#include <vita/loss/bce.hpp>
#include <vita/strategy/amcl.hpp>
#include <vita/strategy/independent.hpp>
#include <vita/strategy/relaxed_wta.hpp>
#include <vita/strategy/schedule/constant.hpp>
#include <vita/strategy/schedule/exponential.hpp>
#include <vita/strategy/schedule/linear.hpp>
#include <vita/strategy/wta.hpp>

#include "support/backends.hpp"
#include "support/random.hpp"
#include "support/tolerances.hpp"

using vita::test::host;

TEMPLATE_LIST_TEST_CASE("WTA, relaxed WTA and aMCL at their limits", "[strategy]", vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const auto lv = vita::test::uniform<T>(4 * 3, 0.1, 2.0, 81);
    const auto l = TestType::template make<2>(lv, {4, 3});
    using B = vita::backend_for_t<decltype(l)>;
    double min_mean = 0, mean = 0;
    for (int b = 0; b < 4; ++b) {
        min_mean += std::min({double(lv[b * 3]), double(lv[b * 3 + 1]), double(lv[b * 3 + 2])}) / 4;
        mean += (double(lv[b * 3]) + lv[b * 3 + 1] + lv[b * 3 + 2]) / 4;
    }
    const double tol = std::is_same_v<T, float> ? 1e-5 : 1e-10;
    REQUIRE(B::item(vita::strategy::wta{}(l)) == Approx(min_mean).epsilon(tol));
    REQUIRE(B::item(vita::strategy::independent{}(l)) == Approx(mean).epsilon(tol));
    REQUIRE(B::item(vita::strategy::relaxed_wta{0.0}(l)) == Approx(min_mean).epsilon(tol));
    REQUIRE(B::item(vita::strategy::relaxed_wta{2.0 / 3}(l)) == Approx(mean / 3).epsilon(tol));
    REQUIRE(B::item(vita::strategy::amcl{1e-4}(l)) == Approx(min_mean).epsilon(1e-4));
    REQUIRE(B::item(vita::strategy::amcl{1e6}(l)) == Approx(mean / 3).epsilon(1e-4));
    REQUIRE(B::item(vita::strategy::amcl{0.5, 1.0}(l)) == Approx(min_mean).epsilon(tol));  // below wta_below
    REQUIRE(B::item(vita::strategy::amcl{0.0}(l)) == Approx(min_mean).epsilon(tol));       // T = 0 is hard WTA
    // the weights of a soft strategy sum to one per image
    for (double s : host(B::sum(vita::strategy::amcl{0.3}.weights(l), 1)))
        REQUIRE(s == Approx(1.0).epsilon(tol));
}

TEMPLATE_LIST_TEST_CASE("WTA over identical hypotheses equals any single one", "[strategy][wta]", vita::test::all_makers)
{
    using T = typename TestType::scalar;
    std::vector<T> lv;
    for (T v : vita::test::uniform<T>(5, 0.1, 1.0, 91))
        lv.insert(lv.end(), {v, v, v});
    const auto l = TestType::template make<2>(lv, {5, 3});
    using B = vita::backend_for_t<decltype(l)>;
    double single = 0;
    for (int b = 0; b < 5; ++b)
        single += lv[b * 3] / 5.0;
    REQUIRE(B::item(vita::strategy::wta{}(l)) == Approx(single).epsilon(1e-5));
    // ties go to the first hypothesis
    const auto w = host(vita::strategy::wta{}.weights(l));
    REQUIRE(w[0] == 1.0);
    REQUIRE(w[1] == 0.0);
}

TEMPLATE_LIST_TEST_CASE("per-pixel WTA keeps the best hypothesis at every valid pixel", "[strategy][wta]",
                        vita::test::all_makers)
{
    using T = typename TestType::scalar;
    // (1, 2, 1, 3): pixel losses of two hypotheses
    const auto l = TestType::template make<4>(std::vector<T>{T(1), T(5), T(2), T(3), T(4), T(9)}, {1, 2, 1, 3});
    const auto valid = TestType::template make<3>(std::vector<T>{T(1), T(1), T(0)}, {1, 1, 3});
    using B = vita::backend_for_t<decltype(l)>;
    REQUIRE(B::item(vita::strategy::wta_per_pixel{}(l)) == Approx((1.0 + 4.0 + 2.0) / 3));
    REQUIRE(B::item(vita::strategy::wta_per_pixel{}(l, valid)) == Approx((1.0 + 4.0) / 2));
}

TEMPLATE_LIST_TEST_CASE("a strategy's breakdown gives per-image values and the weights of every hypothesis",
                        "[strategy]", vita::test::all_makers)
{
    using T = typename TestType::scalar;
    // distinct losses per row; image 0's winner is hypothesis 2, image 1's hypothesis 0
    const std::vector<T> lv{T(0.9), T(0.5), T(0.2), T(0.1), T(0.7), T(0.4)};
    const auto l = TestType::template make<2>(lv, {2, 3});
    using B = vita::backend_for_t<decltype(l)>;
    const auto r = vita::strategy::wta{}.breakdown(l);
    REQUIRE(host(r.weights) == std::vector<double>{0, 0, 1, 1, 0, 0});
    vita::test::require_all_close(host(r.per_image), {0.2, 0.1}, 1e-6, "wta per image");
    REQUIRE(B::item(r.value) == Approx(0.15).epsilon(1e-6));
    const auto s = vita::strategy::relaxed_wta{0.2}.breakdown(l);
    vita::test::require_all_close(host(s.weights), {0.1, 0.1, 0.8, 0.8, 0.1, 0.1}, 1e-6, "relaxed weights");
    vita::test::require_all_close(host(s.per_image), {0.8 * 0.2 + 0.1 * 1.4, 0.8 * 0.1 + 0.1 * 1.1}, 1e-6,
                                  "relaxed per image");
    REQUIRE(B::item(s.value) == Approx(B::item(vita::strategy::relaxed_wta{0.2}(l))).epsilon(1e-6));
}

TEST_CASE("temperature schedules", "[strategy][schedule]")
{
    using namespace vita::strategy::schedule;
    REQUIRE(constant{0.3}(17) == 0.3);
    REQUIRE(exponential{1.0, 0.5, 0.1}(1) == Approx(0.5));
    REQUIRE(exponential{1.0, 0.5, 0.1}(10) == Approx(0.1));
    REQUIRE(linear{1.0, 0.0, 4}(2) == Approx(0.5));
    REQUIRE(linear{1.0, 0.0, 4}(8) == Approx(0.0));
    REQUIRE(linear{1.0, 0.0, 4, 0.1}(3) == Approx(0.25));
    REQUIRE(linear{1.0, 0.0, 4, 0.1}(8) == Approx(0.1));  // the floor
    REQUIRE_THROWS_WITH((linear{1.0, 0.0, 4, -1.0}(1)), Catch::Contains("'floor'"));
    REQUIRE_THROWS_WITH((exponential{1.0, 1.5, 0.1}(1)), Catch::Contains("'rate'"));
    REQUIRE_THROWS_WITH((linear{1.0, 0.0, 0}(1)), Catch::Contains("'steps'"));
}

TEMPLATE_LIST_TEST_CASE("strategies reject bad losses and parameters", "[strategy][errors]", vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const auto l1 = TestType::template make<1>(std::vector<T>{T(1), T(2)}, {2});
    const auto l = TestType::template make<2>(std::vector<T>{T(1), T(2)}, {1, 2});
    auto nan = std::vector<T>{T(1), std::numeric_limits<T>::quiet_NaN()};
    const auto ln = TestType::template make<2>(nan, {1, 2});
    REQUIRE_THROWS_WITH(vita::strategy::wta{}(l1), Catch::Contains("'per_hypothesis'") && Catch::Contains("(B, K)"));
    REQUIRE_THROWS_WITH(vita::strategy::amcl{}(ln), Catch::Contains("NaN"));
    REQUIRE_THROWS_WITH((vita::strategy::amcl{-1.0}(l)), Catch::Contains("'temperature'"));
    REQUIRE_THROWS_WITH((vita::strategy::relaxed_wta{1.5}(l)), Catch::Contains("'epsilon'"));
}
