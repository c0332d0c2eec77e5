// P and p_var over the hypothesis axis: analytic cases, a double host reference on every backend,
// and the errors for bad shapes and values.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <vector>

#include <vita/uncertainty/moments.hpp>

#include "support/backends.hpp"
#include "support/random.hpp"
#include "support/tolerances.hpp"

using vita::shape_t;
using vita::test::host;
using vita::test::require_all_close;

namespace {

double sigmoid(double x) { return 1 / (1 + std::exp(-x)); }

/// Mean and population variance over axis `axis` (0 or 1) of row-major values with shape s.
std::pair<std::vector<double>, std::vector<double>> reference(const std::vector<double>& p, const shape_t& s, int axis)
{
    const std::int64_t outer = axis == 0 ? 1 : s[0], k_count = s[axis], inner = s[axis + 1] * s[axis + 2];
    std::vector<double> mean, var;
    for (std::int64_t o = 0; o < outer; ++o)
        for (std::int64_t i = 0; i < inner; ++i) {
            double m = 0, v = 0;
            for (std::int64_t k = 0; k < k_count; ++k)
                m += p[(o * k_count + k) * inner + i] / k_count;
            for (std::int64_t k = 0; k < k_count; ++k)
                v += std::pow(p[(o * k_count + k) * inner + i] - m, 2) / k_count;
            mean.push_back(m);
            var.push_back(v);
        }
    return {mean, var};
}

}  // namespace

TEMPLATE_LIST_TEST_CASE("the variance of identical hypotheses is zero", "[uncertainty][moments]",
                        vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const auto one = vita::test::uniform<T>(20, -8, 8, 11);
    std::vector<T> same;
    for (int k = 0; k < 3; ++k)
        same.insert(same.end(), one.begin(), one.end());
    const auto logits = TestType::template make<3>(same, {3, 4, 5});
    const auto m = vita::uncertainty::moments_of_logits(logits);
    for (double v : host(m.variance))
        REQUIRE(std::abs(v) <= 1e-30);
    std::vector<double> expected;
    for (T x : one)
        expected.push_back(sigmoid(x));
    require_all_close(host(m.mean), expected, vita::test::tolerance<T>(), "mean");
}

TEMPLATE_LIST_TEST_CASE("moments of logits match a double reference for one image and a batch",
                        "[uncertainty][moments]", vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const double tol = vita::test::tolerance<T>();
    for (const shape_t& s : {shape_t{3, 6, 7}, shape_t{2, 4, 5, 3}}) {
        const auto v = vita::test::uniform<T>(static_cast<std::size_t>(vita::numel(s)), -6, 6, 12);
        std::vector<double> p;
        for (T x : v)
            p.push_back(sigmoid(x));
        const int axis = static_cast<int>(s.size()) - 3;
        const auto [mean, var] = reference(p, s, axis);

        auto check = [&](const auto& m) {
            using B = vita::backend_for_t<decltype(m.mean)>;
            shape_t expect = s;
            expect.erase(expect.begin() + axis);
            REQUIRE(B::shape(m.mean) == expect);
            REQUIRE(B::shape(m.variance) == expect);
            require_all_close(host(m.mean), mean, tol, "mean");
            require_all_close(host(m.variance), var, tol, "variance");
        };
        if (s.size() == 3) {
            check(vita::uncertainty::moments_of_logits(TestType::template make<3>(v, s)));
            std::vector<T> pt(p.begin(), p.end());
            check(vita::uncertainty::moments_of_probabilities(TestType::template make<3>(pt, s)));
        } else {
            check(vita::uncertainty::moments_of_logits(TestType::template make<4>(v, s)));
        }
    }
}

TEMPLATE_LIST_TEST_CASE("moments reject bad shapes and values naming the argument", "[uncertainty][errors]",
                        vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const auto single = TestType::template make<3>(std::vector<T>(12, T(0)), {1, 3, 4});
    REQUIRE_THROWS_AS(vita::uncertainty::moments_of_logits(single), vita::shape_error);
    REQUIRE_THROWS_WITH(vita::uncertainty::moments_of_logits(single),
                        Catch::Contains("'logits'") && Catch::Contains("K = 1") && Catch::Contains("K >= 2"));

    const auto flat = TestType::template make<2>(std::vector<T>(12, T(0)), {3, 4});
    REQUIRE_THROWS_WITH(vita::uncertainty::moments_of_logits(flat),
                        Catch::Contains("(3, 4)") && Catch::Contains("expected (K, H, W) or (B, K, H, W)"));

    std::vector<T> v(24, T(0.5));
    v[7] = std::numeric_limits<T>::quiet_NaN();
    REQUIRE_THROWS_AS(vita::uncertainty::moments_of_logits(TestType::template make<3>(v, {2, 3, 4})),
                      vita::argument_error);
    v[7] = std::numeric_limits<T>::infinity();
    REQUIRE_THROWS_WITH(vita::uncertainty::moments_of_probabilities(TestType::template make<3>(v, {2, 3, 4})),
                        Catch::Contains("'probabilities'") && Catch::Contains("NaN or Inf"));
    v[7] = T(1.5);
    REQUIRE_THROWS_WITH(vita::uncertainty::moments_of_probabilities(TestType::template make<3>(v, {2, 3, 4})),
                        Catch::Contains("'probabilities'") && Catch::Contains("expected values in [0, 1]"));
}
