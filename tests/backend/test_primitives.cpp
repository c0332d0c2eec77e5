// Every backend's primitives agree with a double-precision host reference on the same inputs.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <numeric>

#include "support/backends.hpp"
#include "support/random.hpp"
#include "support/tolerances.hpp"

using vita::shape_t;
using vita::test::host;
using vita::test::require_all_close;

TEMPLATE_LIST_TEST_CASE("element-wise primitives match the host reference", "[backend][primitives]",
                        vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const shape_t s{2, 3, 4};
    const auto v = vita::test::uniform<T>(24, -5, 5, 1);
    const auto w = vita::test::uniform<T>(24, 0.5, 3, 2);
    const auto x = TestType::template make<3>(v, s);
    const auto y = TestType::template make<3>(w, s);
    using B = vita::backend_for_t<decltype(x)>;
    const double tol = vita::test::tolerance<T>();

    auto ref = [&](auto f, const std::vector<T>& in) {
        std::vector<double> out;
        for (auto e : in)
            out.push_back(f(static_cast<double>(e)));
        return out;
    };
    REQUIRE(B::shape(x) == s);
    require_all_close(host(B::sigmoid(x)), ref([](double a) { return 1 / (1 + std::exp(-a)); }, v), tol, "sigmoid");
    require_all_close(host(B::log_sigmoid(x)), ref([](double a) { return -std::log1p(std::exp(-a)); }, v), tol,
                      "log_sigmoid");
    require_all_close(host(B::exp(x)), ref([](double a) { return std::exp(a); }, v), tol, "exp");
    require_all_close(host(B::log(y)), ref([](double a) { return std::log(a); }, w), tol, "log");
    require_all_close(host(B::log1p(y)), ref([](double a) { return std::log1p(a); }, w), tol, "log1p");
    require_all_close(host(B::abs(x)), ref([](double a) { return std::abs(a); }, v), tol, "abs");
    require_all_close(host(B::pow(y, 0.7)), ref([](double a) { return std::pow(a, 0.7); }, w), tol, "pow");
    require_all_close(host(B::clamp(x, -1, 2)), ref([](double a) { return std::min(std::max(a, -1.0), 2.0); }, v),
                      tol, "clamp");
    require_all_close(host(B::sub(1.0, x)), ref([](double a) { return 1 - a; }, v), tol, "scalar - x");
    require_all_close(host(B::div(x, y)), [&] {
        std::vector<double> r;
        for (std::size_t i = 0; i < v.size(); ++i)
            r.push_back(double(v[i]) / double(w[i]));
        return r;
    }(), tol, "div");
    require_all_close(host(B::where(B::greater(x, 0), x, y)), [&] {
        std::vector<double> r;
        for (std::size_t i = 0; i < v.size(); ++i)
            r.push_back(v[i] > 0 ? v[i] : w[i]);
        return r;
    }(), tol, "where");
}

TEMPLATE_LIST_TEST_CASE("axis reductions, expand, stack and one-hot argmin", "[backend][primitives]",
                        vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const shape_t s{2, 3, 4};
    std::vector<T> v(24);
    for (int i = 0; i < 24; ++i)
        v[i] = static_cast<T>((i * 7) % 11 - 5);
    const auto x = TestType::template make<3>(v, s);
    using B = vita::backend_for_t<decltype(x)>;
    auto at = [&](int a, int b, int c) { return double(v[(a * 3 + b) * 4 + c]); };

    for (int axis = 0; axis < 3; ++axis) {
        std::vector<double> sum, mx, mn;
        const int n = static_cast<int>(s[axis]);
        for (int a = 0; a < (axis == 0 ? 1 : 2); ++a)
            for (int b = 0; b < (axis == 1 ? 1 : 3); ++b)
                for (int c = 0; c < (axis == 2 ? 1 : 4); ++c) {
                    double acc = 0, hi = -1e300, lo = 1e300;
                    for (int k = 0; k < n; ++k) {
                        const double e = axis == 0 ? at(k, b, c) : axis == 1 ? at(a, k, c) : at(a, b, k);
                        acc += e;
                        hi = std::max(hi, e);
                        lo = std::min(lo, e);
                    }
                    sum.push_back(acc);
                    mx.push_back(hi);
                    mn.push_back(lo);
                }
        require_all_close(host(B::sum(x, axis)), sum, 1e-12, "sum");
        std::vector<double> mean = sum;
        for (auto& m : mean)
            m /= n;
        require_all_close(host(B::mean(x, axis)), mean, vita::test::tolerance<T>(), "mean");
        require_all_close(host(B::max(x, axis)), mx, 0, "max");
        require_all_close(host(B::min(x, axis)), mn, 0, "min");
        // expand undoes a reduction's loss of the axis: every slice equals the mean
        const auto e = B::expand(B::mean(x, axis), axis, x);
        REQUIRE(B::shape(e) == s);
        REQUIRE(B::item(B::sum(e)) == Approx(B::item(B::sum(x))).epsilon(1e-5));
    }
    REQUIRE(B::item(B::sum(x)) == Approx(std::accumulate(v.begin(), v.end(), 0.0)));
    REQUIRE(B::item(B::max(x)) == 5);
    REQUIRE(B::item(B::min(x)) == -5);

    const auto st = B::stack(std::vector<std::decay_t<decltype(B::eval(x))>>{B::eval(x), B::mul(x, 2.0)}, 1);
    REQUIRE(B::shape(st) == shape_t{2, 2, 3, 4});
    const auto hs = host(st);
    REQUIRE(hs[(0 * 2 + 1) * 12 + 5] == 2 * at(0, 1, 1));
    REQUIRE(hs[(1 * 2 + 0) * 12 + 7] == at(1, 1, 3));

    const auto oh = host(B::one_hot_argmin(x, 1));
    for (int a = 0; a < 2; ++a)
        for (int c = 0; c < 4; ++c) {
            int best = 0;
            for (int k = 1; k < 3; ++k)
                if (at(a, k, c) < at(a, best, c))
                    best = k;
            for (int k = 0; k < 3; ++k)
                REQUIRE(oh[(a * 3 + k) * 4 + c] == (k == best ? 1.0 : 0.0));
        }
}

TEMPLATE_LIST_TEST_CASE("primitives reject mismatched shapes by name", "[backend][errors]", vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const auto x = TestType::template make<2>(std::vector<T>(6, T(1)), {2, 3});
    const auto y = TestType::template make<2>(std::vector<T>(6, T(1)), {3, 2});
    using B = vita::backend_for_t<decltype(x)>;
    REQUIRE_THROWS_AS(B::add(x, y), vita::shape_error);
    REQUIRE_THROWS_WITH(B::mul(x, y), Catch::Contains("(2, 3)") && Catch::Contains("(3, 2)"));
    REQUIRE_THROWS_AS(B::sum(x, 2), vita::shape_error);
    REQUIRE_THROWS_AS(B::item(x), vita::shape_error);
}

TEMPLATE_LIST_TEST_CASE("sigmoid and log-sigmoid stay finite at ±100", "[backend][stability]", vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const auto x = TestType::template make<1>(std::vector<T>{T(-100), T(-30), T(0), T(30), T(100)}, {5});
    using B = vita::backend_for_t<decltype(x)>;
    REQUIRE(B::all_finite(B::sigmoid(x)));
    REQUIRE(B::all_finite(B::log_sigmoid(x)));
    const auto ls = host(B::log_sigmoid(x));
    REQUIRE(ls[0] == Approx(-100.0).epsilon(1e-6));
    REQUIRE(ls[4] == Approx(0.0).margin(1e-30));
}
