// C = 1 − α·ũ: its range over the whole chain from random logits, analytic values, scalar calls
// and the check of α.
#include <catch2/catch.hpp>

#include <algorithm>
#include <vector>

#include <vita/backend/scalar.hpp>
#include <vita/uncertainty/confidence.hpp>
#include <vita/uncertainty/moments.hpp>
#include <vita/uncertainty/normalization.hpp>
#include <vita/uncertainty/stddev.hpp>
#include <vita/uncertainty/variance.hpp>

#include "support/backends.hpp"
#include "support/random.hpp"

using vita::test::host;

TEMPLATE_LIST_TEST_CASE("confidence lies in [1 - alpha, 1] and reaches both ends", "[uncertainty][confidence]",
                        vita::test::all_makers)
{
    using T = typename TestType::scalar;
    auto v = vita::test::uniform<T>(2 * 3 * 8 * 8, -6, 6, 31);
    for (int bk = 0; bk < 6; ++bk)
        v[bk * 64] = T(1.5);  // pixel 0 of both images: the three tokens agree
    const auto logits = TestType::template make<4>(v, {2, 3, 8, 8});
    const auto m = vita::uncertainty::moments_of_logits(logits);
    for (double alpha : {0.0, 0.3, 0.7, 1.0}) {
        const vita::uncertainty::confidence conf{alpha};
        const auto c = host(conf(vita::uncertainty::per_image_max{}(vita::uncertainty::variance{}(m.mean, m.variance))));
        const auto [lo, hi] = std::minmax_element(c.begin(), c.end());
        INFO("alpha " << alpha);
        REQUIRE(*lo >= 1 - alpha - 1e-6);
        REQUIRE(*hi <= 1.0);
        REQUIRE(*lo == Approx(1 - alpha).margin(1e-5));  // the most uncertain pixel of each image
        REQUIRE(*hi == Approx(1.0).margin(1e-12));       // agreeing tokens keep full confidence
    }
}

TEST_CASE("confidence is one expression on tensors and scalars", "[uncertainty][confidence]")
{
    const vita::uncertainty::confidence conf{0.5};
    REQUIRE(conf(0.8f) == Approx(0.6f));
    REQUIRE(conf(0.0) == 1.0);
    REQUIRE(vita::uncertainty::confidence{}(1.0) == Approx(0.3));
    REQUIRE_THROWS_AS(vita::uncertainty::confidence{1.5}(0.5), vita::argument_error);
    REQUIRE_THROWS_WITH(vita::uncertainty::confidence{-0.1}(0.5),
                        Catch::Contains("'alpha'") && Catch::Contains("[0, 1]"));
}
