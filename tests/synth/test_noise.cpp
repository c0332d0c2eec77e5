// Counter-based randomness and noise: pure functions of their inputs, with known values.
#include <catch2/catch.hpp>

#include <cmath>
#include <set>

#include <vita/synth/noise.hpp>

using namespace vita::synth;

TEST_CASE("mix64 is SplitMix64, so its values are the same on every machine", "[synth][noise]")
{
    // The first two outputs of SplitMix64 seeded with 0 (Steele, Lea & Flood 2014, reference code).
    CHECK(mix64(0) == 0xe220a8397b1dcdafull);
    CHECK(mix64(0x9e3779b97f4a7c15ull) == 0x6e789e6aa1b965f4ull);
}

TEST_CASE("A random stream is a pure function of its seed and counter", "[synth][noise]")
{
    random_stream a{42}, b{42}, c{43};
    for (int i = 0; i < 100; ++i) {
        const auto x = a.next();
        CHECK(x == b.next());
        CHECK(x != c.next());
    }
    random_stream u{7};
    for (int i = 0; i < 1000; ++i) {
        const double x = u.uniform(-2.0, 3.0);
        CHECK(x >= -2.0);
        CHECK(x < 3.0);
        const long k = u.integer(3, 5);
        CHECK(k >= 3);
        CHECK(k <= 5);
    }
}

TEST_CASE("Forked streams are independent of how much the parent drew", "[synth][noise]")
{
    random_stream a{9}, b{9};
    b.next();
    b.next();
    CHECK(a.fork(3).next() == b.fork(3).next());
    CHECK(a.fork(3).next() != a.fork(4).next());
}

TEST_CASE("The normal draws have zero mean and unit variance", "[synth][noise]")
{
    random_stream r{11};
    double sum = 0.0, sum2 = 0.0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
        const double x = r.normal();
        sum += x;
        sum2 += x * x;
    }
    CHECK(std::abs(sum / n) < 0.03);
    CHECK(std::abs(sum2 / n - 1.0) < 0.05);
}

TEST_CASE("Noise stays in [-1, 1], is continuous, and gradient noise vanishes on the lattice", "[synth][noise]")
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
