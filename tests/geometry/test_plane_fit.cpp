// The 3×3 eigen-solver, the plane fits and the median on inputs with known answers.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <vita/geometry/median.hpp>
#include <vita/geometry/plane_fit.hpp>
#include <vita/geometry/symmetric_eigen.hpp>

#include "support/isa.hpp"
#include "support/random.hpp"

using namespace vita::geometry;

TEST_CASE("Jacobi rotations diagonalise symmetric 3x3 matrices", "[geometry][symmetric_eigen]")
{
    auto rng = vita::test::rng(3);
    std::uniform_real_distribution<double> u(-2, 2);
    for (int trial = 0; trial < 200; ++trial) {
        std::array<std::array<double, 3>, 3> a{};
        for (int i = 0; i < 3; ++i)
            for (int j = i; j < 3; ++j)
                a[i][j] = a[j][i] = u(rng);
        const auto e = eigen_symmetric(a);
        CHECK(e.values[0] <= e.values[1]);
        CHECK(e.values[1] <= e.values[2]);
        for (int k = 0; k < 3; ++k) {
            const vec3& v = e.vectors[k];
            CHECK(norm(v) == Approx(1).epsilon(1e-12));
            const vec3 av{a[0][0] * v.x + a[0][1] * v.y + a[0][2] * v.z, a[1][0] * v.x + a[1][1] * v.y + a[1][2] * v.z,
                          a[2][0] * v.x + a[2][1] * v.y + a[2][2] * v.z};
            CHECK(norm(av - e.values[k] * v) < 1e-12);
        }
    }
    const auto diagonal = eigen_symmetric({{{2, 0, 0}, {0, 1, 0}, {0, 0, 3}}});
    CHECK(diagonal.values == std::array<double, 3>{1, 2, 3});
    CHECK(std::abs(diagonal.vectors[0].y) == 1);
}

TEST_CASE("least squares recovers a plane exactly, far from the origin too", "[geometry][plane_fit]")
{
    const vec3 n = (1 / std::sqrt(1 + 0.04 + 0.09)) * vec3{0.2, -0.3, 1};
    for (const double far : {0.0, 1e4}) {
        std::vector<vec3> points;
        for (int i = 0; i < 30; ++i)
            for (int j = 0; j < 20; ++j) {
                const double x = far + 0.1 * i, y = far + 0.05 * j;
                points.push_back({x, y, (5 - n.x * x - n.y * y) / n.z});  // n·p = 5
            }
        const auto plane = least_squares{}([&](const auto& visit) {
            for (const auto& p : points)
                visit(p);
        });
        REQUIRE(plane);
        CHECK(std::abs(dot(plane->normal, n)) == Approx(1).epsilon(1e-12));
        CHECK(plane->offset * (dot(plane->normal, n) > 0 ? 1 : -1) == Approx(5).epsilon(1e-9));
        CHECK(plane->support == 600);
    }
}

TEST_CASE("a point set without a unique plane gives no plane", "[geometry][plane_fit]")
{
    const auto fit = [](std::vector<vec3> points) {
        return least_squares{}([&](const auto& visit) {
            for (const auto& p : points)
                visit(p);
        });
    };
    CHECK_FALSE(fit({}));
    CHECK_FALSE(fit({{0, 0, 0}, {1, 0, 0}}));
    CHECK_FALSE(fit({{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}}));  // collinear
    CHECK_FALSE(fit({{1, 2, 3}, {1, 2, 3}, {1, 2, 3}}));             // one point
    CHECK(fit({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}));
}

TEST_CASE("IRLS ignores a minority of gross outliers that tilt least squares", "[geometry][plane_fit][irls]")
{
    auto rng = vita::test::rng(5);
    std::normal_distribution<double> noise(0, 1e-3);
    std::vector<vec3> points;
    for (int i = 0; i < 40; ++i)
        for (int j = 0; j < 40; ++j)
            points.push_back({0.025 * i, 0.025 * j, 1 + noise(rng)});  // z = 1
    for (int i = 0; i < 300; ++i)
        points.push_back({0.5 + 0.001 * i, 0.3, 1.5});  // 16% outliers, a "box" above the plane
    const auto visit_all = [&](const auto& visit) {
        for (const auto& p : points)
            visit(p);
    };
    const auto lsq = least_squares{}(visit_all);
    const auto robust = irls{}(visit_all);
    REQUIRE(lsq);
    REQUIRE(robust);
    CHECK(std::abs(robust->normal.z) > 1 - 1e-5);
    CHECK(std::abs(robust->offset) == Approx(1).epsilon(1e-4));
    CHECK(std::abs(std::abs(lsq->offset / lsq->normal.z) - 1) > 0.03);
    CHECK_THROWS_AS(irls{0}(visit_all), vita::argument_error);
}

TEMPLATE_TEST_CASE("a point set is fitted as its visitor is, in every instruction-set copy", "[geometry][plane_fit][isa]",
                   float, double)
{
    using T = TestType;
    const vec3 n = (1 / std::sqrt(1 + 0.04 + 0.09)) * vec3{0.2, -0.3, 1};
    const std::int64_t size = 37 * 29;  // not a multiple of the accumulation block
    std::vector<T> x(size), y(size), z(size), selected(size);
    auto rng = vita::test::rng(5);
    std::normal_distribution<double> noise(0.0, 1e-3);
    for (std::int64_t i = 0; i < size; ++i) {
        const double u = 3.0 + 0.01 * static_cast<double>(i % 37), v = 2.0 + 0.02 * static_cast<double>(i / 37);
        const bool ground = (i % 5) != 0;  // every fifth point lies far off the plane and is not selected
        x[i] = static_cast<T>(u);
        y[i] = static_cast<T>(v);
        z[i] = static_cast<T>((5 - n.x * u - n.y * v) / n.z + (ground ? noise(rng) : 40.0));
        selected[i] = ground ? T(1) : T(0);
    }
    const point_set<T> points{x.data(), y.data(), z.data(), selected.data(), size};
    CHECK(points.count() == size - (size + 4) / 5);
    const auto by_visits = least_squares{}([&](const auto& visit) { points(visit); });
    REQUIRE(by_visits);
    for (const auto level : vita::test::isa_copies("least_squares over a point_set")) {
        const vita::isa::scoped_limit limit{level};
        vita::test::ran("least_squares over a point_set");
        INFO(vita::isa::to_string(vita::isa::active()));
        const auto plane = least_squares{}(points);
        REQUIRE(plane);
        CHECK(plane->support == points.count());
        CHECK(std::abs(dot(plane->normal, by_visits->normal)) == Approx(1).epsilon(1e-12));
        CHECK(plane->offset * (dot(plane->normal, by_visits->normal) > 0 ? 1 : -1) ==
              Approx(by_visits->offset).epsilon(1e-10));
        CHECK(std::abs(dot(plane->normal, n)) == Approx(1).epsilon(1e-5));
    }
    std::fill(selected.begin(), selected.end(), T(0));
    CHECK_FALSE(least_squares{}(points));
}

TEMPLATE_TEST_CASE("the radix lower median equals the sorted lower median of the positive values",
                   "[geometry][median]", float, double)
{
    for (const std::size_t n : {1u, 2u, 7u, 1000u, 100001u}) {
        INFO("n = " << n);
        auto values = vita::test::uniform<TestType>(n, -0.5, 40.0, static_cast<unsigned>(n));
        values[0] = TestType(1.25);  // at least one positive value
        std::vector<TestType> positive;
        for (auto v : values)
            if (v > 0)
                positive.push_back(v);
        std::sort(positive.begin(), positive.end());
        CHECK(lower_median_of_positive(values.data(), values.size()) == positive[(positive.size() - 1) / 2]);
        // sorted, as the rows of a depth map nearly are: most blocks hold no member of the median's bucket
        std::sort(values.begin(), values.end());
        CHECK(lower_median_of_positive(values.data(), values.size()) == positive[(positive.size() - 1) / 2]);
    }
    const std::vector<TestType> none{0, -1, 0};
    CHECK(lower_median_of_positive(none.data(), none.size()) == 0);
    const std::vector<TestType> ties(999, TestType(3.5));
    CHECK(lower_median_of_positive(ties.data(), ties.size()) == TestType(3.5));
}

TEST_CASE("a fixed plane is returned as given and must be a unit normal", "[geometry][plane_fit]")
{
    const auto none = [](const auto&) {};
    const fixed_plane fit{{{0, 0, 1}, 2.5, 0}};
    const auto plane = fit(none);
    REQUIRE(plane);
    CHECK(plane->offset == 2.5);
    const fixed_plane not_unit{{{0, 0, 2}, 1, 0}};
    CHECK_THROWS_AS(not_unit(none), vita::argument_error);
}
