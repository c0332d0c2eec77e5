// The uncertainty measures (variance, stddev, entropy) and the per-image max normalisation: a
// double reference on every backend, analytic values, and the same policy object on scalars.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include <vita/backend/scalar.hpp>
#include <vita/uncertainty/entropy.hpp>
#include <vita/uncertainty/normalization.hpp>
#include <vita/uncertainty/stddev.hpp>
#include <vita/uncertainty/variance.hpp>

#include "support/backends.hpp"
#include "support/random.hpp"
#include "support/tolerances.hpp"

using vita::test::host;
using vita::test::require_all_close;

namespace {

double binary_entropy(double p)
{
    return (p > 0 ? -p * std::log(p) : 0.0) + (p < 1 ? -(1 - p) * std::log(1 - p) : 0.0);
}

}  // namespace

TEMPLATE_LIST_TEST_CASE("variance, stddev and entropy match a double reference and their scalar calls",
                        "[uncertainty][measures]", vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const double tol = vita::test::tolerance<T>();
    auto mean_v = vita::test::uniform<T>(30, 0, 1, 21);
    mean_v[0] = T(0);
    mean_v[1] = T(1);
    mean_v[2] = T(0.5);
    const auto var_v = vita::test::uniform<T>(30, 0, 0.25, 22);
    const auto mean = TestType::template make<2>(mean_v, {5, 6});
    const auto var = TestType::template make<2>(var_v, {5, 6});

    std::vector<double> v, sd, h, v_scalar, sd_scalar, h_scalar;
    for (std::size_t i = 0; i < mean_v.size(); ++i) {
        v.push_back(var_v[i]);
        sd.push_back(std::sqrt(double(var_v[i])));
        h.push_back(binary_entropy(mean_v[i]));
        v_scalar.push_back(vita::uncertainty::variance{}(mean_v[i], var_v[i]));
        sd_scalar.push_back(vita::uncertainty::stddev{}(mean_v[i], var_v[i]));
        h_scalar.push_back(vita::uncertainty::entropy{}(mean_v[i], var_v[i]));
    }
    require_all_close(host(vita::uncertainty::variance{}(mean, var)), v, 0, "variance");
    require_all_close(host(vita::uncertainty::stddev{}(mean, var)), sd, tol, "stddev");
    const auto ht = host(vita::uncertainty::entropy{}(mean, var));
    require_all_close(ht, h, tol, "entropy");
    REQUIRE(ht[0] == 0.0);
    REQUIRE(ht[1] == 0.0);
    REQUIRE(ht[2] == Approx(std::log(2.0)).epsilon(tol));
    // The scalar call of the same policy object gives the tensor's values.
    require_all_close(v_scalar, v, 0, "variance on scalars");
    require_all_close(sd_scalar, sd, tol, "stddev on scalars");
    require_all_close(h_scalar, h, tol, "entropy on scalars");
}

TEMPLATE_LIST_TEST_CASE("per-image max normalisation divides each image by its own maximum",
                        "[uncertainty][normalization]", vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const double tol = vita::test::tolerance<T>();
    // Three images of 2x3: the maxima are 0.2, 0.05 and 0 (all tokens agree everywhere).
    const std::vector<T> u{T(0.1), T(0.2), T(0),    T(0.05), T(0.15), T(0.2),  //
                           T(0.05), T(0), T(0.01), T(0.02), T(0.03), T(0.04),  //
                           T(0), T(0), T(0), T(0), T(0), T(0)};
    const auto x = TestType::template make<3>(u, {3, 2, 3});
    const vita::uncertainty::per_image_max norm{};
    const double maxima[3] = {0.2, 0.05, 0.0};
    std::vector<double> expected;
    for (std::size_t i = 0; i < u.size(); ++i)
        expected.push_back(double(u[i]) / (maxima[i / 6] + 1e-6));
    const auto got = host(norm(x));
    require_all_close(got, expected, tol, "batch");
    REQUIRE(got[1] == Approx(1.0).epsilon(1e-4));  // the most ambiguous pixel of image 0
    REQUIRE(got[6] == Approx(1.0).epsilon(1e-4));  // and of image 1, although its maximum is 4x smaller

    // One image (H, W): the same as its slice of the batch.
    const std::vector<T> first(u.begin(), u.begin() + 6);
    require_all_close(host(norm(TestType::template make<2>(first, {2, 3}))),
                      std::vector<double>(expected.begin(), expected.begin() + 6), tol, "one image");

    REQUIRE_THROWS_WITH(norm(TestType::template make<1>(first, {6})),
                        Catch::Contains("'u'") && Catch::Contains("(6)") && Catch::Contains("(H, W) or (B, H, W)"));
    REQUIRE_THROWS_WITH((vita::uncertainty::per_image_max{0.0}(x)), Catch::Contains("'eps'"));
}
