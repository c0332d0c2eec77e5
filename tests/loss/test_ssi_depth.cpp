// The SSI depth loss at the edges of its degeneracy test: the same prediction scaled over twelve
// decades, a constant one, one that varies only by rounding, and one that varies just above it.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <vector>

#include <vita/loss/ssi_depth.hpp>

#include "support/backends.hpp"
#include "support/random.hpp"
#include "support/tolerances.hpp"

using vita::test::host;
using vita::test::require_all_close;

namespace {

// mean |d − mean d| per image: the loss of a prediction whose scale is not identifiable
std::vector<double> mean_absolute_deviation(const std::vector<double>& d, int images)
{
    const std::size_t n = d.size() / images;
    std::vector<double> out;
    for (int b = 0; b < images; ++b) {
        double mean = 0, mad = 0;
        for (std::size_t i = 0; i < n; ++i)
            mean += d[b * n + i];
        mean /= n;
        for (std::size_t i = 0; i < n; ++i)
            mad += std::abs(d[b * n + i] - mean);
        out.push_back(mad / n);
    }
    return out;
}

}  // namespace

TEMPLATE_LIST_TEST_CASE("the SSI loss and its gradient are scale-free from 1e-6 to 1e6", "[loss][ssi]",
                        vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const auto gv = vita::test::uniform<T>(2 * 16, 0.1, 1, 51);
    const auto nv = vita::test::uniform<T>(gv.size(), -0.3, 0.3, 52);
    std::vector<T> qv(gv.size());
    for (std::size_t i = 0; i < gv.size(); ++i)
        qv[i] = gv[i] * gv[i] + nv[i];  // related to the target, but not affinely
    const auto g = TestType::template make<3>(gv, {2, 4, 4});
    const auto q = TestType::template make<3>(qv, {2, 4, 4});
    using B = vita::backend_for_t<decltype(g)>;
    const vita::loss::ssi_depth ssi{};
    const auto base = ssi.value_and_grad(q, g);
    const auto loss = host(base.value), grad = host(base.grad);
    const auto scale = host(ssi.scale_and_shift(q, g, B::full_like(g, 1.0)).first);
    // the fitted loss is far from the constant prediction's, so falling into that branch shows
    const auto mad = mean_absolute_deviation(std::vector<double>(gv.begin(), gv.end()), 2);
    for (std::size_t b = 0; b < 2; ++b)
        REQUIRE(loss[b] < 0.8 * mad[b]);
    const double tol = std::is_same_v<T, float> ? 2e-5 : 1e-11;
    for (double a : {1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 0.1, 10.0, 1e3, 1e4, 1e6}) {
        INFO("prediction scaled by " << a);
        const auto scaled = B::mul(q, a);
        const auto r = ssi.value_and_grad(scaled, g);
        require_all_close(host(r.value), loss, tol, "loss");
        auto grad_times_a = host(r.grad);
        for (double& v : grad_times_a)
            v *= a;
        require_all_close(grad_times_a, grad, tol, "gradient · scale");
        auto s_times_a = host(ssi.scale_and_shift(scaled, g, B::full_like(g, 1.0)).first);
        for (double& v : s_times_a)
            v *= a;
        require_all_close(s_times_a, scale, tol, "fitted scale · prediction scale");
        require_all_close(host(ssi.per_image(scaled, g)), loss, tol, "per_image");
    }
}

TEMPLATE_LIST_TEST_CASE("the SSI loss treats a prediction as constant only within its dtype's rounding",
                        "[loss][ssi]", vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const auto gv = vita::test::uniform<T>(16, 0.1, 1, 53);
    const auto g = TestType::template make<3>(gv, {1, 4, 4});
    using B = vita::backend_for_t<decltype(g)>;
    const vita::loss::ssi_depth ssi{};
    const auto mad = mean_absolute_deviation(std::vector<double>(gv.begin(), gv.end()), 1)[0];
    const double eps = std::numeric_limits<T>::epsilon();
    const auto constant = [&](const std::vector<T>& xv, const char* what) {
        INFO(what);
        const auto r = ssi.value_and_grad(TestType::template make<3>(xv, {1, 4, 4}), g);
        REQUIRE(B::all_finite(r.grad));
        REQUIRE(B::item(B::max(B::abs(r.grad))) == 0.0);
        REQUIRE(host(r.value)[0] == Approx(mad).epsilon(1e-5));
    };
    // exactly constant, at any magnitude, and all zero (0 ≤ 0 counts as constant)
    for (double c : {0.0, 1e-6, 0.3, 1e6})
        constant(std::vector<T>(16, T(c)), "constant");
    // varying by 0, 1 or 2 roundings of 1: rounding noise, not a depth map
    std::vector<T> noise(16), above(16);
    const auto u = vita::test::uniform<T>(16, 0, 1, 54);
    for (std::size_t i = 0; i < 16; ++i) {
        noise[i] = T(1 + (i % 3) * eps);
        above[i] = T(1 + 1000 * eps * u[i]);  // 1000 roundings: a spread above the 16-ulp margin
    }
    constant(noise, "rounding noise");
    // a spread of ~1000 roundings is fitted: a nonzero scale and gradient, the same loss as the
    // unshifted spread (the alignment is shift-invariant)
    const auto x_above = TestType::template make<3>(above, {1, 4, 4});
    const auto r = ssi.value_and_grad(x_above, g);
    REQUIRE(B::item(B::max(B::abs(r.grad))) > 0.0);
    REQUIRE(host(ssi.scale_and_shift(x_above, g, B::full_like(g, 1.0)).first)[0] != 0.0);
    std::vector<T> spread(16);
    for (std::size_t i = 0; i < 16; ++i)
        spread[i] = above[i] - T(1);
    const auto expect = host(ssi.per_image(TestType::template make<3>(spread, {1, 4, 4}), g));
    // x − 1 is exact (Sterbenz), so both fits see the same spread, but the mean of x is rounded to
    // a multiple of ε: an offset of up to ε/2 against a spread of ~300ε shifts every residual by
    // ŝ·ε/2, about 2e-3 of the residuals' size, in float and double alike
    require_all_close(host(r.value), expect, 1e-3, "shifted spread");
    REQUIRE_THROWS_WITH((vita::loss::ssi_depth{-1.0}.per_image(x_above, g)), Catch::Contains("'constant_ulps'"));
}
