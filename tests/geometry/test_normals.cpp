// The finite-difference stencil: tangents on planes, at borders and across jumps.
#include <catch2/catch.hpp>

#include <vita/geometry/normals.hpp>

using namespace vita::geometry;

TEST_CASE("a flat plane gives the normal (0, 0, 1)", "[geometry][normals]")
{
    const auto stencil = central_differences{}.bind();
    const auto point = [](double u, double v) { return vec3{u, v, 2.0}; };
    const vec3 tu = stencil(point(1, 1), point(0, 1), true, point(2, 1), true);
    const vec3 tv = stencil(point(1, 1), point(1, 0), true, point(1, 2), true);
    const vec3 n = cross(tu, tv);
    CHECK(n.x == 0);
    CHECK(n.y == 0);
    CHECK(n.z > 0);
}

TEST_CASE("the stencil goes one-sided at borders and across jumps, or gives up, as configured", "[geometry][normals]")
{
    const vec3 p0{1, 0, 1}, prev{0, 0, 1}, next_flat{2, 0, 1}, next_jump{2, 0, 9};
    const auto is_zero = [](const vec3& v) { return v.x == 0 && v.y == 0 && v.z == 0; };
    central_differences policy{};
    auto stencil = policy.bind();
    // both neighbours on the plane: the central difference
    CHECK(stencil(p0, prev, true, next_flat, true).x == 2);
    // a jump on the next side: the backward difference
    const vec3 across = stencil(p0, prev, true, next_jump, true);
    CHECK(across.x == 1);
    CHECK(across.z == 0);
    // at the border: one-sided, or nothing
    CHECK(stencil(p0, prev, false, next_flat, true).x == 1);
    CHECK(stencil(p0, prev, true, next_flat, false).x == 1);
    CHECK(is_zero(stencil(p0, prev, false, next_flat, false)));
    policy.at_border = border::invalid;
    stencil = policy.bind();
    CHECK(is_zero(stencil(p0, prev, false, next_flat, true)));
    policy.at_edges = occlusion::keep;
    stencil = policy.bind();
    CHECK(stencil(p0, prev, true, next_jump, true).z == 8);
    policy.at_edges = occlusion::invalid;
    stencil = policy.bind();
    CHECK(is_zero(stencil(p0, prev, true, next_jump, true)));
}
