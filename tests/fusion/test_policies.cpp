// The fusion policies: a double reference on every backend, the same policy object on scalars,
// analytic limits, and errors naming the argument.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include <vita/backend/scalar.hpp>
#include <vita/fusion/conservative_product.hpp>
#include <vita/fusion/min_of_factors.hpp>
#include <vita/fusion/semantic_only.hpp>
#include <vita/fusion/weighted_geometric_mean.hpp>

#include "support/backends.hpp"
#include "support/random.hpp"
#include "support/tolerances.hpp"

using vita::test::host;
using vita::test::require_all_close;

namespace {

struct reference
{
    static double conservative_product(double c, double p, double s, double e) { return c * p * (1 - (s + e) / 2); }
    static double min_of_factors(double c, double p, double s, double e) { return std::min({c, p, 1 - s, 1 - e}); }
    static double semantic_only(double c, double p, double, double) { return c * p; }
    static double geometric_mean(double c, double p, double s, double e)
    {
        return std::pow(c, 1 / 3.0) * std::pow(p, 1 / 3.0) * std::pow(1 - s, 1 / 6.0) * std::pow(1 - e, 1 / 6.0);
    }
};

/// Runs `policy` on the four maps and pixel by pixel on scalars; both must match `ref`.
template <class Maker, class Policy, class Ref>
void check_policy(const Policy& policy, Ref ref, const char* name)
{
    using T = typename Maker::scalar;
    const double tol = vita::test::tolerance<T>();
    const std::size_t n = 2 * 4 * 5;
    const auto c = vita::test::uniform<T>(n, 0.3, 1, 41), p = vita::test::uniform<T>(n, 0, 1, 42),
               s = vita::test::uniform<T>(n, 0, 1, 43), e = vita::test::uniform<T>(n, 0, 1, 44);
    const vita::shape_t shape{2, 4, 5};
    auto make = [&](const std::vector<T>& v) { return Maker::template make<3>(v, shape); };
    std::vector<double> expected, on_scalars;
    for (std::size_t i = 0; i < n; ++i) {
        expected.push_back(ref(c[i], p[i], s[i], e[i]));
        on_scalars.push_back(policy(c[i], p[i], s[i], e[i]));
    }
    const auto t = policy(make(c), make(p), make(s), make(e));
    REQUIRE(vita::backend_for_t<decltype(t)>::shape(t) == shape);
    require_all_close(host(t), expected, tol, name);
    require_all_close(on_scalars, expected, tol, name);
}

}  // namespace

TEMPLATE_LIST_TEST_CASE("fusion policies match a double reference on tensors and on scalars", "[fusion][policies]",
                        vita::test::all_makers)
{
    check_policy<TestType>(vita::fusion::conservative_product{}, reference::conservative_product, "conservative_product");
    check_policy<TestType>(vita::fusion::min_of_factors{}, reference::min_of_factors, "min_of_factors");
    check_policy<TestType>(vita::fusion::semantic_only{}, reference::semantic_only, "semantic_only");
    check_policy<TestType>(vita::fusion::weighted_geometric_mean{}, reference::geometric_mean, "weighted_geometric_mean");
}

TEMPLATE_LIST_TEST_CASE("fusion policies reject maps of different shapes naming the argument", "[fusion][errors]",
                        vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const auto a = TestType::template make<2>(std::vector<T>(6, T(0.5)), {2, 3});
    const auto b = TestType::template make<2>(std::vector<T>(6, T(0.5)), {3, 2});
    REQUIRE_THROWS_AS(vita::fusion::conservative_product{}(a, a, a, b), vita::shape_error);
    REQUIRE_THROWS_WITH(vita::fusion::min_of_factors{}(a, a, a, b),
                        Catch::Contains("'r_elev'") && Catch::Contains("(3, 2)") && Catch::Contains("(2, 3)"));
    REQUIRE_THROWS_WITH(vita::fusion::semantic_only{}(a, b, a, a), Catch::Contains("'p'"));
    REQUIRE_THROWS_WITH(vita::fusion::weighted_geometric_mean{}(a, a, b, a), Catch::Contains("'r_slope'"));
}

TEST_CASE("the paper's fusion: no risk keeps C*P, one full risk halves it", "[fusion][conservative_product]")
{
    const vita::fusion::conservative_product f{};
    REQUIRE(f(0.9, 0.8, 0.0, 0.0) == Approx(0.72));
    REQUIRE(f(0.9, 0.8, 1.0, 0.0) == Approx(0.36));
    REQUIRE(f(0.9, 0.8, 1.0, 1.0) == 0.0);
    REQUIRE(f(0.9f, 0.8f, 0.2f, 0.0f) == Approx(0.648f));
}

TEST_CASE("min of factors: a single full hazard vetoes, agreeing factors do not compound", "[fusion][min_of_factors]")
{
    const vita::fusion::min_of_factors f{};
    REQUIRE(f(0.9, 0.9, 0.1, 0.1) == Approx(0.9));
    REQUIRE(f(1.0, 1.0, 0.0, 1.0) == 0.0);
    REQUIRE(f(0.9f, 0.8f, 0.3f, 0.0f) == Approx(0.7f));
}

TEST_CASE("weighted geometric mean: equal factors give the factor, a zero weight drops its factor",
          "[fusion][weighted_geometric_mean]")
{
    const vita::fusion::weighted_geometric_mean f{};
    REQUIRE(f(0.8, 0.8, 0.2, 0.2) == Approx(0.8));
    REQUIRE(f(0.5, 0.5, 0.5, 1.0) == 0.0);  // a full elevation risk still vetoes
    const vita::fusion::weighted_geometric_mean semantic_only{1, 1, 0, 0};
    REQUIRE(semantic_only(0.25, 1.0, 1.0, 1.0) == Approx(0.5));
    REQUIRE_THROWS_WITH((vita::fusion::weighted_geometric_mean{-1, 1, 1, 1}(0.5, 0.5, 0.5, 0.5)),
                        Catch::Contains("'confidence_weight'") && Catch::Contains(">= 0"));
    REQUIRE_THROWS_AS((vita::fusion::weighted_geometric_mean{0, 0, 0, 0}(0.5, 0.5, 0.5, 0.5)), vita::argument_error);
}

TEST_CASE("semantic only ignores the geometric risks", "[fusion][semantic_only]")
{
    REQUIRE(vita::fusion::semantic_only{}(0.9f, 0.8f, 1.0f, 1.0f) == Approx(0.72f));
    REQUIRE(vita::fusion::semantic_only{}(0.5, 0.5, 0.0, 0.7) == 0.25);
}
