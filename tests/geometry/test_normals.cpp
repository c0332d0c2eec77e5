// The finite-difference stencil: tangents on planes, at borders and across jumps.
#include <catch2/catch.hpp>

#include <optional>

#include <vita/geometry/normals.hpp>

using namespace vita::geometry;

TEST_CASE("a flat plane gives the normal (0, 0, 1)", "[geometry][normals]")
{
    const central_differences stencil{};
    const auto point = [](double u, double v) { return vec3{u, v, 2.0}; };
    const auto tu = stencil.tangent(point(1, 1), true, true, [&] { return point(0, 1); }, [&] { return point(2, 1); });
    const auto tv = stencil.tangent(point(1, 1), true, true, [&] { return point(1, 0); }, [&] { return point(1, 2); });
    REQUIRE(tu);
    REQUIRE(tv);
    const vec3 n = cross(*tu, *tv);
    CHECK(n.x == 0);
    CHECK(n.y == 0);
    CHECK(n.z > 0);
}

TEST_CASE("the stencil goes one-sided at borders and across jumps, or gives up, as configured", "[geometry][normals]")
{
    const vec3 p0{1, 0, 1}, prev{0, 0, 1}, next_flat{2, 0, 1}, next_jump{2, 0, 9};
    const auto at = [](const vec3& p) { return [p] { return p; }; };
    central_differences stencil{};
    // both neighbours on the plane: the central difference
    CHECK(stencil.tangent(p0, true, true, at(prev), at(next_flat))->x == 2);
    // a jump on the next side: the backward difference
    const auto across = stencil.tangent(p0, true, true, at(prev), at(next_jump));
    CHECK(across->x == 1);
    CHECK(across->z == 0);
    // at the border: one-sided, or nothing
    CHECK(stencil.tangent(p0, false, true, at(prev), at(next_flat))->x == 1);
    CHECK_FALSE(stencil.tangent(p0, false, false, at(prev), at(next_flat)));
    stencil.at_border = border::invalid;
    CHECK_FALSE(stencil.tangent(p0, false, true, at(prev), at(next_flat)));
    stencil.at_edges = occlusion::keep;
    CHECK(stencil.tangent(p0, true, true, at(prev), at(next_jump))->z == 8);
    stencil.at_edges = occlusion::invalid;
    CHECK_FALSE(stencil.tangent(p0, true, true, at(prev), at(next_jump)));
}
