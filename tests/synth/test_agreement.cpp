// Agreement measures of risk maps with the true geometry.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include <vita/core/error.hpp>
#include <vita/synth/agreement.hpp>

using namespace vita::synth;

TEST_CASE("Spearman's rho is 1 for any increasing map, -1 for a decreasing one, and handles ties", "[synth][agreement]")
{
    const std::vector<double> x{0.1, 0.5, 0.2, 3.0, 1.0};
    std::vector<double> up, down;
    for (double v : x) {
        up.push_back(std::exp(v));
        down.push_back(-v * v * v);
    }
    CHECK(spearman(x, up) == Approx(1.0));
    CHECK(spearman(x, down) == Approx(-1.0));
    // Ties take the average rank: ranks (1.5, 1.5, 3) against (1, 2, 3) give rho = sqrt(3)/2.
    CHECK(spearman({0.0, 0.0, 1.0}, {1.0, 2.0, 3.0}) == Approx(std::sqrt(3.0) / 2.0));
    CHECK(std::isnan(spearman({1.0, 1.0}, {1.0, 2.0})));
    CHECK_THROWS_AS(spearman({1.0}, {1.0}), vita::argument_error);
}

TEST_CASE("A risk monotone in the truth recovers the unsafe region exactly", "[synth][agreement]")
{
    std::vector<float> truth, risk;
    for (int i = 0; i < 100; ++i) {
        truth.push_back(0.5f * i);
        risk.push_back(1.0f - std::exp(-0.1f * i));
    }
    const std::vector<std::uint8_t> all(100, 1);
    const auto a = agreement(risk, truth, 40.0, all);  // truth >= 40 at i >= 80
    CHECK(a.pixels == 100);
    CHECK(a.unsafe_fraction == Approx(0.2));
    CHECK(a.iou == Approx(1.0));
    CHECK(a.spearman == Approx(1.0));
    std::vector<float> reversed(risk.rbegin(), risk.rend());
    const auto b = agreement(reversed, truth, 40.0, all);
    CHECK(b.iou == Approx(0.0));
    CHECK(b.spearman == Approx(-1.0));
}

TEST_CASE("The domain and non-finite values restrict the agreement", "[synth][agreement]")
{
    const std::vector<float> risk{0.1f, 0.9f, NAN, 0.5f}, truth{1.0f, 9.0f, 5.0f, NAN};
    const auto a = agreement(risk, truth, 5.0, {1, 1, 1, 1});
    CHECK(a.pixels == 2);
    CHECK(a.iou == Approx(1.0));
    CHECK(agreement(risk, truth, 5.0, {0, 0, 1, 1}).pixels == 0);
    CHECK(std::isnan(agreement(risk, truth, 100.0, {1, 1, 1, 1}).iou));
    CHECK_THROWS_WITH(agreement(risk, truth, 5.0, {1, 1}), Catch::Contains("one size"));
}
