// The lanes backend of the fused pass: the element-wise contract, its exponential and sigmoid
// against the library's, and element-wise policies giving the scalar backend's values.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <vita/backend/contract.hpp>
#include <vita/backend/scalar.hpp>
#include <vita/fusion/weighted_geometric_mean.hpp>
#include <vita/pipeline/detail/lanes.hpp>
#include <vita/uncertainty/entropy.hpp>

#include "support/random.hpp"
#include "support/tolerances.hpp"

using vita::pipeline::detail::lanes;
using vita::pipeline::detail::lanes_backend;

static_assert(vita::backend::check_elementwise_backend<lanes_backend, lanes<float, 16>>());
static_assert(vita::backend::check_elementwise_backend<lanes_backend, lanes<double, 8>>());

TEMPLATE_TEST_CASE("the branch-free exponential and sigmoid match the library's", "[pipeline][lanes]", float, double)
{
    using T = TestType;
    using V = lanes<T, 8>;
    const double tol = vita::test::tolerance<T>();
    const double range = std::is_same_v<T, float> ? 87.0 : 700.0;
    const auto x = vita::test::uniform<T>(8 * 200, -range, range, 71);
    for (std::size_t i = 0; i < x.size(); i += 8) {
        V in;
        std::copy_n(x.data() + i, 8, in.v.begin());
        const V e = lanes_backend::exp(in), s = lanes_backend::sigmoid(in), ls = lanes_backend::log_sigmoid(in);
        for (int j = 0; j < 8; ++j) {
            const T v = x[i + j];
            INFO("x = " << v);
            REQUIRE(std::abs(e.v[j] - std::exp(v)) <= tol * std::exp(v));
            REQUIRE(std::abs(s.v[j] - vita::backend::scalar::sigmoid(v)) <= tol * vita::backend::scalar::sigmoid(v) + 1e-300);
            REQUIRE(std::abs(ls.v[j] - vita::backend::scalar::log_sigmoid(v)) <= tol * std::max(1.0, std::abs(double(ls.v[j]))));
        }
    }
    // Saturation instead of overflow, 0 or the smallest normals instead of subnormals, and σ's limits.
    const V extreme{{T(-1e30), T(-1000), T(-100), T(0), T(1), T(100), T(1000), T(1e30)}};
    const V e = lanes_backend::exp(extreme), s = lanes_backend::sigmoid(extreme);
    for (int j = 0; j < 8; ++j) {
        REQUIRE(std::isfinite(e.v[j]));
        REQUIRE(std::isfinite(s.v[j]));
        REQUIRE(s.v[j] >= 0);
        REQUIRE(s.v[j] <= 1);
    }
    REQUIRE(s.v[0] == Approx(0).margin(1e-30));
    REQUIRE(s.v[3] == T(0.5));
    REQUIRE(s.v[7] == T(1));
    REQUIRE(e.v[3] == T(1));
}

TEST_CASE("element-wise policies on lanes give the scalar backend's values", "[pipeline][lanes]")
{
    using V = lanes<double, 4>;
    const V c{{0.3, 0.5, 0.9, 1.0}}, p{{0.0, 0.25, 0.5, 1.0}}, r{{0.0, 0.1, 0.5, 1.0}};
    const auto t = vita::fusion::weighted_geometric_mean{}(c, p, r, r);
    const auto h = vita::uncertainty::entropy{}(p, p);
    for (int j = 0; j < 4; ++j) {
        REQUIRE(t.v[j] == Approx(vita::fusion::weighted_geometric_mean{}(c.v[j], p.v[j], r.v[j], r.v[j])).epsilon(1e-14));
        REQUIRE(h.v[j] == Approx(vita::uncertainty::entropy{}(p.v[j], p.v[j])).epsilon(1e-14));
    }
    REQUIRE_FALSE(lanes_backend::all_finite(V{{1.0, std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0}}));
    REQUIRE_FALSE(lanes_backend::all_finite(V{{1.0, 0.0, -std::numeric_limits<double>::infinity(), 0.0}}));
    REQUIRE(lanes_backend::all_finite(V{{1.0, -0.0, std::numeric_limits<double>::max(), 0.0}}));
}
