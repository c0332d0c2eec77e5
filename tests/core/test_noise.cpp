// Seeded 2-D noise (vita/core/noise.hpp): bounded, continuous, zero on the lattice, with known values.
#include <catch2/catch.hpp>

#include <cmath>
#include <set>

#include <vita/core/noise.hpp>

using namespace vita;

TEST_CASE("Noise stays in [-1, 1], is continuous, and gradient noise vanishes on the lattice", "[core][noise]")
{
    std::set<double> distinct;
    for (int i = 0; i < 2000; ++i) {
        const double x = -20.0 + i * 0.0173, y = 5.0 - i * 0.0091;
        const double g = gradient_noise(5, x, y), v = value_noise(5, x, y), f = fbm(5, x, y, {5});
        CHECK(std::abs(g) <= 1.0);
        CHECK(std::abs(v) <= 1.0);
        CHECK(std::abs(f) <= 1.0);
        CHECK(std::abs(gradient_noise(5, x + 1e-6, y) - g) < 1e-4);
        distinct.insert(g);
    }
    CHECK(distinct.size() > 1900);
    for (int i = -3; i <= 3; ++i)
        CHECK(gradient_noise(5, i, 2 * i) == Approx(0.0).margin(1e-12));
    CHECK(gradient_noise(5, 0.3, 0.7) != gradient_noise(6, 0.3, 0.7));
}

TEST_CASE("The noise functions give the pinned values (a change here changes every world and frost texture)", "[core][noise]")
{
    // Values of the code as it was in vita/synth/noise.hpp before it moved to the core.
    CHECK(value_noise(5, 0.3, 0.7) == -0x1.e247d1a99b061p-2);
    CHECK(gradient_noise(5, -1.25, 2.5) == 0x1.a91be82a01096p-5);
    CHECK(fbm(5, 3.7, -2.2, {5}) == 0x1.d75948c7e9bb9p-6);
    CHECK(fbm_value(17, 1.3, 0.4, {5, 2.0, 0.6}) == 0x1.94956a497d92ap-6);
}
