// The lazy adaptor (<vita/backend/lazy.hpp>): deferred chains on Eigen give the values of the
// eager primitives — element-wise, through expand / select / expand_trailing and reductions, on
// shapes whose runs cross the evaluation's chunks — and the façade's operators are the
// primitives. xtensor containers defer as well; on a backend that does not defer (the test
// suite's vector backend) the same source gives the same values eagerly.
#include <catch2/catch.hpp>

#include <memory>
#include <type_traits>

#include <vita/backend/contract.hpp>
#include <vita/backend/lazy.hpp>
#include <vita/loss/focal.hpp>

#include "support/backends.hpp"
#include "support/random.hpp"
#include "support/tolerances.hpp"

using vita::shape_t;
using vita::test::host;
using vita::test::require_all_close;

namespace {

template <class T, int N>
using tensor = Eigen::Tensor<T, N, Eigen::RowMajor>;
using E = vita::backend::eigen;
using LE = vita::backend::lazy<E>;

static_assert(LE::deferred, "Eigen values are host memory: lazy<eigen> defers");
static_assert(vita::backend::lazy<vita::backend::xtensor>::deferred, "xtensor's row-major containers too");
static_assert(!vita::backend::lazy<vita::test::vector_backend>::deferred);
static_assert(vita::backend::check_backend<LE, decltype(vita::lazy(std::declval<const tensor<float, 3>&>()))>());
static_assert(vita::backend::check_backend<LE, decltype(vita::lazy(std::declval<const tensor<double, 2>&>()) * 2.0)>());
static_assert(vita::backend::check_backend<vita::backend::lazy<vita::backend::xtensor>,
                                           decltype(vita::lazy(std::declval<const xt::xarray<float>&>()))>());
static_assert(vita::backend::check_backend<vita::backend::lazy<vita::test::vector_backend>,
                                           decltype(vita::lazy(std::declval<const vita::test::vec_tensor<double>&>()))>());

template <class T, int N>
tensor<T, N> make(const shape_t& s, double lo, double hi, unsigned salt)
{
    return vita::test::eigen_maker<T>::template make<N>(vita::test::uniform<T>(vita::numel(s), lo, hi, salt), s);
}

}  // namespace

TEMPLATE_TEST_CASE("lazy<eigen>: every element-wise primitive equals the eager one", "[backend][lazy]", float, double)
{
    using T = TestType;
    const shape_t s{3, 5, 37};
    const auto xe = make<T, 3>(s, -8, 8, 1);
    const auto ye = make<T, 3>(s, 0.5, 3, 2);
    const auto x = vita::lazy(xe);
    const auto y = vita::lazy(ye);
    const double tol = vita::test::tolerance<T>();
    // the lanes formulas (vita's own exp) against Eigen's: equal to rounding
    require_all_close(host(LE::sigmoid(x)), host(E::sigmoid(xe)), tol, "sigmoid");
    require_all_close(host(LE::log_sigmoid(x)), host(E::log_sigmoid(xe)), tol, "log_sigmoid");
    require_all_close(host(LE::exp(x)), host(E::exp(xe)), tol, "exp");
    require_all_close(host(LE::log(y)), host(E::log(ye)), tol, "log");
    require_all_close(host(LE::log1p(y)), host(E::log1p(ye)), tol, "log1p");
    require_all_close(host(LE::sqrt(y)), host(E::sqrt(ye)), tol, "sqrt");
    require_all_close(host(LE::pow(y, 0.7)), host(E::pow(ye, 0.7)), tol, "pow");
    // exact operations are exact
    require_all_close(host(LE::neg(x)), host(E::neg(xe)), 0, "neg");
    require_all_close(host(LE::abs(x)), host(E::abs(xe)), 0, "abs");
    require_all_close(host(LE::square(x)), host(E::square(xe)), 0, "square");
    require_all_close(host(LE::sign(x)), host(E::sign(xe)), 0, "sign");
    require_all_close(host(LE::clamp(x, -1, 2)), host(E::clamp(xe, -1, 2)), 0, "clamp");
    require_all_close(host(LE::greater(x, 0.5)), host(E::greater(xe, 0.5)), 0, "greater");
    require_all_close(host(LE::equal(LE::greater(x, 0.5), 1.0)), host(E::greater(xe, 0.5)), 0, "equal");
    require_all_close(host(LE::add(x, y)), host(E::add(xe, ye)), 0, "add");
    require_all_close(host(LE::sub(x, y)), host(E::sub(xe, ye)), 0, "sub");
    require_all_close(host(LE::mul(x, y)), host(E::mul(xe, ye)), 0, "mul");
    require_all_close(host(LE::div(x, y)), host(E::div(xe, ye)), 0, "div");
    require_all_close(host(LE::maximum(x, y)), host(E::maximum(xe, ye)), 0, "maximum");
    require_all_close(host(LE::minimum(x, y)), host(E::minimum(xe, ye)), 0, "minimum");
    require_all_close(host(LE::sub(1.0, x)), host(E::sub(1.0, xe)), 0, "scalar - x");
    require_all_close(host(LE::div(2.0, y)), host(E::div(2.0, ye)), 0, "scalar / x");
    require_all_close(host(LE::sub(x, 1.5)), host(E::sub(xe, 1.5)), 0, "x - scalar");
    require_all_close(host(LE::maximum(x, 0.25)), host(E::maximum(xe, 0.25)), 0, "maximum with a scalar");
    require_all_close(host(LE::where(LE::greater(x, 0), x, y)), host(E::where(E::greater(xe, 0), xe, ye)), 0, "where");
    REQUIRE(LE::all_finite(x));
    REQUIRE(LE::item(LE::sum(x)) == Approx(E::item(E::sum(xe))).epsilon(1e-6));
}

TEMPLATE_TEST_CASE("lazy<eigen>: chains through expand, select and expand_trailing cross the chunks", "[backend][lazy]",
                   float, double)
{
    using T = TestType;
    const double tol = vita::test::tolerance<T>();
    // (B, K, H, W) with runs of 3·37 = 111 and 2·700 = 1400 values: inside and across the
    // evaluation's chunks of 512
    for (const shape_t& s : {shape_t{2, 3, 3, 37}, shape_t{2, 3, 2, 700}}) {
        const auto xe = make<T, 4>(s, -6, 6, 3);
        const auto x = vita::lazy(xe);
        for (int axis = 0; axis < 4; ++axis) {
            INFO("shape " << vita::to_string(s) << ", axis " << axis);
            const auto pe = E::sigmoid(xe);
            const auto me = E::mean(pe, axis);
            const auto eager = E::mean(E::square(E::sub(pe, E::expand(me, axis, pe))), axis);
            const auto p = sigmoid(x);
            const auto lazy = LE::mean(square(p - LE::expand(LE::mean(p, axis), axis, p)), axis);
            require_all_close(host(lazy), host(eager), tol, "variance along the axis");
            require_all_close(host(LE::sum(x * 2.0, axis)), host(E::sum(E::mul(xe, 2.0), axis)), tol, "sum");
            require_all_close(host(LE::max(-x, axis)), host(E::max(E::neg(xe), axis)), 0, "max");
            require_all_close(host(LE::min(x + 1.0, axis)), host(E::min(E::add(xe, 1.0), axis)), 0, "min");
            for (std::int64_t index : {std::int64_t{0}, s[static_cast<std::size_t>(axis)] - 1}) {
                require_all_close(host(LE::select(x * x, axis, index)), host(E::select(E::square(xe), axis, index)), 0,
                                  "select");
            }
        }
        // per-image maxima broadcast back: (B) → (B, K, H, W)
        const auto be = E::max(E::max(E::max(xe, 3), 2), 1);
        const auto lazy = x / LE::expand_trailing(LE::max(LE::max(LE::max(x, 3), 2), 1) + 1.0, x);
        require_all_close(host(lazy), host(E::div(xe, E::expand_trailing(E::add(be, 1.0), xe))), 0, "expand_trailing");
        require_all_close(host(LE::mean(sigmoid(x))), host(E::mean(E::sigmoid(xe))), tol, "mean of all");
    }
}

TEST_CASE("lazy<eigen>: a chain is deferred, owns what it computed and is evaluated once", "[backend][lazy]")
{
    const auto xe = make<float, 3>({2, 4, 5}, -3, 3, 4);
    const auto x = vita::lazy(xe);
    const auto chain = 1.0 - 0.7 * x / LE::expand_trailing(max(x) + 1e-6, x);
    STATIC_REQUIRE(vita::is_lazy_v<decltype(chain)>);
    STATIC_REQUIRE(vita::backend::lazy_detail::is_node<std::decay_t<decltype(chain.tree)>>::value);
    // the maximum is a value the chain shares: it outlives the temporaries it came from
    const auto evaluated = vita::evaluate(chain);
    STATIC_REQUIRE(std::is_same_v<std::decay_t<decltype(evaluated)>, tensor<float, 3>>);
    const double m = E::item(E::max(xe));
    const auto hx = host(xe);
    const auto he = host(evaluated);
    for (std::size_t i = 0; i < hx.size(); ++i)
        REQUIRE(he[i] == Approx(1.0 - 0.7 * hx[i] / (m + 1e-6)).epsilon(1e-6));
    // eval keeps the value: a leaf, read without recomputation
    const auto kept = LE::eval(chain);
    STATIC_REQUIRE(!vita::backend::lazy_detail::is_node<std::decay_t<decltype(kept.tree)>>::value);
    require_all_close(host(kept), he, 0, "eval");
    // like_input: plain in, plain out; lazy in, lazy out
    STATIC_REQUIRE(std::is_same_v<decltype(vita::like_input<tensor<float, 3>>(chain)), tensor<float, 3>>);
    STATIC_REQUIRE(vita::is_lazy_v<decltype(vita::like_input<decltype(x)>(chain))>);
}

TEST_CASE("lazy<eigen>: shapes are checked where the chain is built, by name", "[backend][lazy][errors]")
{
    const auto a = make<float, 2>({2, 3}, 0, 1, 5);
    const auto b = make<float, 2>({3, 2}, 0, 1, 6);
    const auto empty = tensor<float, 2>(0, 3);
    REQUIRE_THROWS_WITH(vita::lazy(a) + vita::lazy(b), Catch::Contains("add") && Catch::Contains("(2, 3)") &&
                                                           Catch::Contains("(3, 2)"));
    REQUIRE_THROWS_AS(LE::sum(vita::lazy(a), 2), vita::shape_error);
    REQUIRE_THROWS_AS(LE::select(vita::lazy(a), 1, 3), vita::shape_error);
    REQUIRE_THROWS_AS(LE::max(vita::lazy(empty)), vita::shape_error);
    REQUIRE_THROWS_AS(LE::max(vita::lazy(empty), 0), vita::shape_error);
    REQUIRE_THROWS_AS(LE::item(vita::lazy(a)), vita::shape_error);
    REQUIRE_THROWS_AS(LE::expand(vita::lazy(a), 0, vita::lazy(a)), vita::shape_error);
}

TEST_CASE("the façade gives the same values on every backend, deferred or not", "[backend][lazy]")
{
    const shape_t s{2, 3, 4};
    const auto v = vita::test::uniform<double>(24, -4, 4, 7);
    const auto t = vita::test::uniform<double>(24, 0, 1, 8);
    const auto xe = vita::test::eigen_maker<double>::make<3>(v, s);
    const auto xx = vita::test::xtensor_maker<double>::make<3>(v, s);
    std::vector<double> y(t.size());
    for (std::size_t i = 0; i < t.size(); ++i)
        y[i] = t[i] > 0.5 ? 1 : 0;
    const auto ye = vita::test::eigen_maker<double>::make<3>(y, s);
    const auto yx = vita::test::xtensor_maker<double>::make<3>(y, s);
    const auto xv = vita::test::vector_maker<double>::make<3>(v, s);
    const auto yv = vita::test::vector_maker<double>::make<3>(y, s);
    const vita::loss::focal_formula focal{};
    // the focal loss body is written with the façade: the same values deferred and eager, each
    // in the type of its input
    const auto on_eigen = focal.pixelwise(xe, ye);
    const auto on_xtensor = focal.pixelwise(xx, yx);
    const auto on_vector = focal.pixelwise(xv, yv);
    STATIC_REQUIRE(std::is_same_v<std::decay_t<decltype(on_xtensor)>, xt::xarray<double>>);
    STATIC_REQUIRE(std::is_same_v<std::decay_t<decltype(on_vector)>, vita::test::vec_tensor<double>>);
    require_all_close(host(on_xtensor), host(on_eigen), 1e-13, "focal value, xtensor");
    require_all_close(host(on_vector), host(on_eigen), 1e-13, "focal value, vector backend");
    require_all_close(host(focal.pixelwise_grad(xx, yx)), host(focal.pixelwise_grad(xe, ye)), 1e-13, "focal gradient");
    require_all_close(host(focal.pixelwise_grad(xv, yv)), host(focal.pixelwise_grad(xe, ye)), 1e-13, "focal gradient");
    // an xtensor function is not host memory: wrapping evaluates it
    const auto twice = vita::lazy(xx * 2.0);
    require_all_close(host(vita::evaluate(twice + 1.0)), host(vita::backend::xtensor::add(xx * 2.0, 1.0)), 0, "xfunction");
    const auto x = vita::lazy(xx);
    // every free function of the façade, also where xtensor's own (found by ADL) would compete
    const auto xl = vita::lazy(xe);
    using X = vita::backend::xtensor;
    require_all_close(host(vita::evaluate(exp(x) + log1p(square(x)) - abs(x) + sqrt(abs(x)) + sign(x) + pow(abs(x), 1.5))),
                      host(vita::evaluate(exp(xl) + log1p(square(xl)) - abs(xl) + sqrt(abs(xl)) + sign(xl) + pow(abs(xl), 1.5))),
                      1e-12, "element-wise functions");
    require_all_close(host(vita::evaluate(sigmoid(x) - log_sigmoid(-x) + log(exp(x)))),
                      host(vita::evaluate(sigmoid(xl) - log_sigmoid(-xl) + log(exp(xl)))), 1e-12, "sigmoid, log");
    REQUIRE(X::item(vita::evaluate(sum(x))) == Approx(E::item(E::sum(xe))).epsilon(1e-12));
    REQUIRE(X::item(vita::evaluate(mean(x))) == Approx(E::item(E::mean(xe))).epsilon(1e-12));
    REQUIRE(X::item(vita::evaluate(max(x))) == E::item(E::max(xe)));
    REQUIRE(X::item(vita::evaluate(min(x))) == E::item(E::min(xe)));
    require_all_close(host(vita::evaluate(1.0 - x * x / 2.0)),
                      host(vita::backend::xtensor::sub(1.0, vita::backend::xtensor::div(vita::backend::xtensor::square(xx), 2.0))),
                      0, "operators");
}
