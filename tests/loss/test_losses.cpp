// Every loss on every backend against the double-precision reference loops, analytic identities,
// stability at extreme logits, the ignore label, and errors.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <utility>

#include <vita/loss/bce.hpp>
#include <vita/loss/focal.hpp>
#include <vita/loss/smooth_l1.hpp>
#include <vita/loss/ssi_depth.hpp>
#include <vita/loss/tversky.hpp>

#include "loss/inputs.hpp"
#include "loss/reference.hpp"
#include "support/backends.hpp"
#include "support/random.hpp"
#include "support/tolerances.hpp"

using vita::test::as_double;
using vita::test::host;
using vita::test::labels_with_ignored;
using vita::test::require_all_close;
namespace ref = vita::test::ref;

namespace {

const auto& d = vita::test::loss_dims;

}  // namespace

TEMPLATE_LIST_TEST_CASE("pixel losses match the reference on every backend", "[loss]", vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const auto xv = vita::test::uniform<T>(d.b * d.k * d.pixels(), -6, 6, 11);
    const auto yv = labels_with_ignored<T>(12);
    const auto x = TestType::template make<4>(xv, {d.b, d.k, d.h, d.w});
    const auto y = TestType::template make<3>(yv, {d.b, d.h, d.w});
    const double tol = vita::test::tolerance<T>();
    const auto xd = as_double(xv), yd = as_double(yv);

    require_all_close(host(vita::loss::bce{}.per_image(x, y)), ref::per_image_mean(d, xd, yd, ref::bce), tol, "bce");
    for (double alpha : {-1.0, 0.25, 0.8})
        for (double gamma : {0.0, 0.5, 2.0}) {
            const vita::loss::focal f{alpha, gamma};
            require_all_close(host(f.per_image(x, y)),
                              ref::per_image_mean(d, xd, yd, [&](double a, double b) { return ref::focal(a, b, alpha, gamma); }),
                              tol, "focal");
        }
    for (auto [afp, afn] : {std::pair{0.5, 0.5}, std::pair{3.0, 0.3}, std::pair{0.3, 3.0}})
        require_all_close(host(vita::loss::tversky{afp, afn, 1e-6}.per_image(x, y)),
                          ref::tversky(d, xd, yd, afp, afn, 1e-6), tol, "tversky");
}

TEMPLATE_LIST_TEST_CASE("Smooth-L1 and the SSI depth loss match the reference", "[loss][regression]",
                        vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const auto pv = vita::test::uniform<T>(d.b * d.k * d.pixels(), 0, 1, 21);
    const auto gv = vita::test::uniform<T>(d.b * d.pixels(), 0, 1, 22);
    const auto p = TestType::template make<4>(pv, {d.b, d.k, d.h, d.w});
    const auto g = TestType::template make<3>(gv, {d.b, d.h, d.w});
    const double tol = vita::test::tolerance<T>();
    for (double beta : {0.0, 0.2, 1.0}) {
        const auto expect = ref::per_image_mean(d, as_double(pv), as_double(gv), [&](double a, double b) {
            const double e = std::abs(a - b);
            return beta > 0 && e < beta ? 0.5 * e * e / beta : e - 0.5 * beta;
        });
        require_all_close(host(vita::loss::smooth_l1{beta}.per_image(p, g)), expect, tol, "smooth_l1");
    }
    // float: the normal-equation reference itself loses digits; the centred form is the accurate one
    require_all_close(host(vita::loss::ssi_depth{}.per_image(p, g)), ref::ssi(d, as_double(pv), as_double(gv)),
                      std::is_same_v<T, float> ? 1e-4 : 1e-10, "ssi_depth");
}

TEMPLATE_LIST_TEST_CASE("Tversky with alpha_fp = alpha_fn = 0.5 is the soft Dice loss", "[loss][tversky]",
                        vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const auto xv = vita::test::uniform<T>(d.b * d.k * d.pixels(), -4, 4, 31);
    const auto yv = vita::test::bernoulli<T>(d.b * d.pixels(), 0.5, 32);
    const auto x = TestType::template make<4>(xv, {d.b, d.k, d.h, d.w});
    const auto y = TestType::template make<3>(yv, {d.b, d.h, d.w});
    std::vector<double> dice;
    for (int b = 0; b < d.b; ++b)
        for (int k = 0; k < d.k; ++k) {
            double inter = 0, sp = 0, sy = 0;
            for (int i = 0; i < d.pixels(); ++i) {
                const double p = ref::sigmoid(xv[(b * d.k + k) * d.pixels() + i]), t = yv[b * d.pixels() + i];
                inter += p * t, sp += p, sy += t;
            }
            dice.push_back(1 - (2 * inter + 2e-6) / (sp + sy + 2e-6));
        }
    require_all_close(host(vita::loss::tversky{0.5, 0.5, 1e-6}.per_image(x, y)), dice, vita::test::tolerance<T>(),
                      "dice");
}

TEMPLATE_LIST_TEST_CASE("losses and gradients stay finite at logits of ±100", "[loss][stability]",
                        vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const std::vector<T> xv{T(-100), T(100), T(-100), T(100), T(0), T(17), T(-17), T(40)};
    const std::vector<T> yv{T(0), T(1), T(1), T(0), T(1), T(1), T(0), T(1)};
    const auto x = TestType::template make<4>(xv, {1, 1, 2, 4});
    const auto y = TestType::template make<3>(yv, {1, 2, 4});
    using B = vita::backend_for_t<decltype(x)>;
    for (double gamma : {0.0, 0.2, 0.5, 2.0}) {
        auto r = vita::loss::focal{0.25, gamma}.value_and_grad(x, y);
        REQUIRE(B::all_finite(r.value));
        REQUIRE(B::all_finite(r.grad));
    }
    auto b = vita::loss::bce{}.value_and_grad(x, y);
    REQUIRE(B::all_finite(b.value));
    REQUIRE(B::all_finite(b.grad));
    // per pixel log(1 + e^−z), z = (2y − 1)x: 100 for each of the two wrong ±100, log 2 at 0,
    // log1p(e^−17) twice, and below 1e-17 for the three right ones
    const double expect = (200 + std::log(2.0) + 2 * std::log1p(std::exp(-17.0))) / 8;
    REQUIRE(host(b.value)[0] == Approx(expect).epsilon(vita::test::tolerance<T>()));
    auto t = vita::loss::tversky{3.0, 0.3}.value_and_grad(x, y);
    REQUIRE(B::all_finite(t.value));
    REQUIRE(B::all_finite(t.grad));
}

TEMPLATE_LIST_TEST_CASE("the ignore label and the validity mask remove pixels", "[loss][mask]", vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const std::vector<T> xv{T(2), T(-3), T(50), T(-50)};
    const auto x = TestType::template make<3>(xv, {1, 2, 2});
    const auto y_ignored = TestType::template make<3>(std::vector<T>{T(1), T(0), T(255), T(255)}, {1, 2, 2});
    const auto y_any = TestType::template make<3>(std::vector<T>{T(1), T(0), T(0), T(1)}, {1, 2, 2});
    const auto valid = TestType::template make<3>(std::vector<T>{T(1), T(1), T(0), T(0)}, {1, 2, 2});
    const auto x_two = TestType::template make<3>(std::vector<T>{T(2), T(-3)}, {1, 1, 2});
    const auto y_two = TestType::template make<3>(std::vector<T>{T(1), T(0)}, {1, 1, 2});
    const double expect = host(vita::loss::bce{}.per_image(x_two, y_two))[0];
    REQUIRE(host(vita::loss::bce{}.per_image(x, y_ignored))[0] == Approx(expect).epsilon(1e-6));
    REQUIRE(host(vita::loss::bce{}.per_image(x, y_any, valid))[0] == Approx(expect).epsilon(1e-6));
    // an image with no valid pixel contributes 0, not NaN
    const auto all_ignored = TestType::template make<3>(std::vector<T>(4, T(255)), {1, 2, 2});
    REQUIRE(host(vita::loss::focal{}.per_image(x, all_ignored))[0] == 0.0);
}

TEMPLATE_LIST_TEST_CASE("the SSI loss is zero for an affine prediction and invariant to its scale and shift",
                        "[loss][ssi]", vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const auto gv = vita::test::uniform<T>(2 * 16, 0.1, 1, 41);
    std::vector<T> pv(gv.size()), qv(gv.size());
    const auto nv = vita::test::uniform<T>(gv.size(), -0.05, 0.05, 42);
    for (std::size_t i = 0; i < gv.size(); ++i) {
        pv[i] = T(3) * gv[i] - T(0.5);
        qv[i] = gv[i] + nv[i];
    }
    const auto g = TestType::template make<3>(gv, {2, 4, 4});
    const auto p = TestType::template make<3>(pv, {2, 4, 4});
    const auto q = TestType::template make<3>(qv, {2, 4, 4});
    using B = vita::backend_for_t<decltype(g)>;
    const double tol = std::is_same_v<T, float> ? 1e-5 : 1e-12;
    for (double v : host(vita::loss::ssi_depth{}.per_image(p, g)))
        REQUIRE(std::abs(v) < tol);
    const auto l1 = host(vita::loss::ssi_depth{}.per_image(q, g));
    const auto l2 = host(vita::loss::ssi_depth{}.per_image(B::add(B::mul(q, -7.0), 2.0), g));
    require_all_close(l2, l1, std::is_same_v<T, float> ? 1e-4 : 1e-10, "scale/shift invariance");
    const auto [s, t] = vita::loss::ssi_depth{}.scale_and_shift(p, g, B::full_like(g, 1.0));
    REQUIRE(host(s)[0] == Approx(1.0 / 3).epsilon(1e-4));
    REQUIRE(host(t)[0] == Approx(0.5 / 3).epsilon(1e-4));
    // a constant prediction: no scale, loss = mean |d - mean d|, gradient 0
    const auto c = B::full_like(g, 0.3);
    auto r = vita::loss::ssi_depth{}.value_and_grad(c, g);
    REQUIRE(B::all_finite(r.value));
    REQUIRE(B::item(B::max(B::abs(r.grad))) == 0.0);
}

TEMPLATE_LIST_TEST_CASE("losses reject bad input with messages naming the argument", "[loss][errors]",
                        vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const auto x = TestType::template make<4>(std::vector<T>(2 * 3 * 4, T(0.5)), {1, 2, 3, 4});
    const auto y = TestType::template make<3>(std::vector<T>(12, T(1)), {1, 3, 4});
    const auto y_bad_shape = TestType::template make<3>(std::vector<T>(12, T(1)), {1, 4, 3});
    const auto y_bad_value = TestType::template make<3>(std::vector<T>(12, T(2)), {1, 3, 4});
    auto nan = std::vector<T>(24, T(0));
    nan[5] = std::numeric_limits<T>::quiet_NaN();
    const auto x_nan = TestType::template make<4>(nan, {1, 2, 3, 4});
    REQUIRE_THROWS_WITH(vita::loss::bce{}.per_image(x, y_bad_shape),
                        Catch::Contains("'target'") && Catch::Contains("(1, 4, 3)") && Catch::Contains("(1, 3, 4)"));
    REQUIRE_THROWS_WITH(vita::loss::focal{}.per_image(x, y_bad_value), Catch::Contains("'target'"));
    REQUIRE_THROWS_WITH(vita::loss::tversky{}.per_image(x_nan, y), Catch::Contains("'logits'") && Catch::Contains("NaN"));
    REQUIRE_THROWS_WITH((vita::loss::focal{0.25, -1.0}.per_image(x, y)), Catch::Contains("'gamma'"));
    REQUIRE_THROWS_WITH((vita::loss::tversky{-1.0, 0.5}.per_image(x, y)), Catch::Contains("'alpha_fp'"));
    REQUIRE_THROWS_WITH((vita::loss::smooth_l1{-0.1}.per_image(x, y)), Catch::Contains("'beta'"));
    REQUIRE_THROWS_AS(vita::loss::ssi_depth{}.per_image(x_nan, y), vita::argument_error);
}
