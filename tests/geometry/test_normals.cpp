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

TEST_CASE("a bend of the inverse depth within the noise floor is no edge", "[geometry][normals]")
{
    // a staircase of pseudo-3D points: no step backward, one quantum (0.1) forward, both one
    // lateral step 0.01 long: the ratio test alone takes it for a jump
    const vec3 p0{0.01, 0, 1}, prev{0, 0, 1}, next{0.02, 0, 1.1};
    const double d0 = 1, d_prev = 1, d_next = 1.1;  // the inverse depth is the points' third coordinate
    central_differences policy{};
    const auto central = [](const vec3& t) { return t.x == Approx(0.02) && t.z == Approx(0.1); };
    const auto backward = [](const vec3& t) { return t.x == Approx(0.01) && t.z == 0; };
    CHECK(backward(policy.bind()(p0, prev, true, next, true)));                              // no floor
    CHECK(central(policy.bind({0, 0.1})(p0, d0, prev, d_prev, true, next, d_next, true)));   // 2 quanta of 0.1 > the bend
    CHECK(central(policy.bind({0.1, 0})(p0, d0, prev, d_prev, true, next, d_next, true)));   // 0.1·d0², the same at d0 = 1
    CHECK(backward(policy.bind({0.1, 0})(p0, 0.5, prev, 0.5, true, next, 0.6, true)));      // 0.1·0.5² per quantum: 0.05 < 0.1
    CHECK(backward(policy.bind({0, 0.04})(p0, d0, prev, d_prev, true, next, d_next, true)));  // 2 quanta of 0.04 < the bend
    policy.jump_quanta = 0;  // the ratio test alone
    CHECK(backward(policy.bind({0, 0.1})(p0, d0, prev, d_prev, true, next, d_next, true)));
    policy.jump_quanta = 1.5;
    CHECK(backward(policy.bind({0, 0.05})(p0, d0, prev, d_prev, true, next, d_next, true)));  // 0.075 < 0.1
    policy.at_edges = occlusion::invalid;  // an edge within the floor is no edge for `invalid` either
    CHECK(central(policy.bind({0, 0.1})(p0, d0, prev, d_prev, true, next, d_next, true)));

    policy.jump_quanta = -1;
    CHECK_THROWS_WITH(policy.bind(), Catch::Matchers::Contains("argument 'jump_quanta' must be finite and >= 0"));
    policy.jump_quanta = 2;
    CHECK_THROWS_WITH(policy.bind({-1, 0}), Catch::Matchers::Contains("argument 'depth_quantum'"));
}
