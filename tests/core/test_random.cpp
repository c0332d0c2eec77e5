// Counter-based randomness (vita/core/random.hpp): pure functions of seed and counter, with known values.
#include <catch2/catch.hpp>

#include <cmath>

#include <vita/core/random.hpp>

using namespace vita;

TEST_CASE("mix64 is SplitMix64, so its values are the same on every machine", "[core][random]")
{
    // The first two outputs of SplitMix64 seeded with 0 (Steele, Lea & Flood 2014, reference code).
    CHECK(mix64(0) == 0xe220a8397b1dcdafull);
    CHECK(mix64(0x9e3779b97f4a7c15ull) == 0x6e789e6aa1b965f4ull);
}

TEST_CASE("A random stream is a pure function of its seed and counter", "[core][random]")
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

TEST_CASE("Forked streams are independent of how much the parent drew", "[core][random]")
{
    random_stream a{9}, b{9};
    b.next();
    b.next();
    CHECK(a.fork(3).next() == b.fork(3).next());
    CHECK(a.fork(3).next() != a.fork(4).next());
}

TEST_CASE("The normal draws have zero mean and unit variance", "[core][random]")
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

TEST_CASE("The hash and the stream give the pinned values (a change here changes every seeded output)", "[core][random]")
{
    // Values of the code as it was in vita/synth/noise.hpp before it moved to the core: the worlds,
    // corruptions and augmentations of earlier runs are reproducible as long as these hold.
    CHECK(hash(1, 2, 3, 4) == 0x6c04b0f05c0493c1ull);
    CHECK(hash(7, 0) == 0xc6703ce4e541426bull);
    CHECK(lattice_hash(5, -3, 4) == 0x980842c92666c12bull);
    CHECK(to_unit(mix64(0)) == 0x1.c4415072f63b9p-1);

    random_stream r{42};
    CHECK(r.next() == 0xe12acb50006c1818ull);
    CHECK(r.next() == 0xfbead1c72e8afd34ull);
    CHECK(r.next() == 0x3951529fe8a0cc63ull);
    CHECK(r.uniform(-2.0, 3.0) == 0x1.1d21ca5a11fc4p+0);
    for (long expected : {3, 4, 5, 4, 4, 5})
        CHECK(r.integer(3, 5) == expected);
    for (bool expected : {false, true, true, false, true, false})
        CHECK(r.bernoulli(0.5) == expected);
    for (int expected : {-1, 1, -1, -1, -1, -1})
        CHECK(r.sign() == expected);
    CHECK(r.normal() == -0x1.6ca353ec03ed1p+0);
    CHECK(r.fork(3).seed() == 0x1e30c0914af45feull);
    CHECK(r.fork(3).next() == 0x8c85947c133c1d13ull);
}
