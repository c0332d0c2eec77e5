// vita/metrics/boundary_band.hpp: a map's mean in the band around the label boundaries against its
// mean elsewhere, on a hand-counted label map, on every backend.
#include <catch2/catch.hpp>

#include <algorithm>
#include <vector>

#include <vita/metrics/boundary_band.hpp>

#include "support/backends.hpp"

namespace {

// 4 x 6: traversable on the left, not on the right, one ignored pixel on the edge at (2, 2).
const std::vector<double> label_4x6 = {1, 1, 1,   0, 0, 0,  //
                                       1, 1, 1,   0, 0, 0,  //
                                       1, 1, 255, 0, 0, 0,  //
                                       1, 1, 1,   0, 0, 0};
// 1 on the two edge columns, 0.1 elsewhere; the ignored pixel holds 9 (never counted).
const std::vector<double> map_4x6 = {0.1, 0.1, 1, 1, 0.1, 0.1,  //
                                     0.1, 0.1, 1, 1, 0.1, 0.1,  //
                                     0.1, 0.1, 9, 1, 0.1, 0.1,  //
                                     0.1, 0.1, 1, 1, 0.1, 0.1};

}  // namespace

TEST_CASE("boundary band: the mask of a hand-drawn label map, ignore pixels are no class edge", "[metrics][band]")
{
    // w = 0: the pixels with a 4-neighbour of the other label. Row 2 has none: its neighbours across
    // the edge are the ignored pixel.
    const auto edge = vita::metrics::boundary_band_mask(label_4x6.data(), 4, 6, 0, 255);
    const std::vector<std::uint8_t> expected_edge = {0, 0, 1, 1, 0, 0,  //
                                                     0, 0, 1, 1, 0, 0,  //
                                                     0, 0, 0, 0, 0, 0,  //
                                                     0, 0, 1, 1, 0, 0};
    CHECK(edge == expected_edge);
    // w = 1: a 3 x 3 dilation of those, without the ignored pixel.
    const auto band = vita::metrics::boundary_band_mask(label_4x6.data(), 4, 6, 1, 255);
    const std::vector<std::uint8_t> expected_band = {0, 1, 1, 1, 1, 0,  //
                                                     0, 1, 1, 1, 1, 0,  //
                                                     0, 1, 0, 1, 1, 0,  //
                                                     0, 1, 1, 1, 1, 0};
    CHECK(band == expected_band);
    // A width beyond the image covers every labelled pixel.
    const auto all = vita::metrics::boundary_band_mask(label_4x6.data(), 4, 6, 10, 255);
    CHECK(std::count(all.begin(), all.end(), 1) == 23);
    CHECK_THROWS_WITH(vita::metrics::boundary_band_mask(label_4x6.data(), 4, 6, -1, 255), Catch::Contains("'width'"));
}

TEMPLATE_LIST_TEST_CASE("boundary band: means in and out of the band against hand-computed sums, pooled over a batch",
                        "[metrics][band]", vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const auto as = [](const std::vector<double>& v) { return std::vector<T>(v.begin(), v.end()); };
    SECTION("one image, w = 0 and w = 1")
    {
        const auto label = TestType::template make<2>(as(label_4x6), {4, 6});
        const auto map = TestType::template make<2>(as(map_4x6), {4, 6});
        vita::metrics::boundary_band edge({0});
        edge.add(map, label);
        const auto e = edge.means();
        CHECK(e.images == 1);
        CHECK(e.band_pixels == 6);
        CHECK(e.elsewhere_pixels == 17);
        CHECK(e.band == Approx(1.0).epsilon(1e-6));
        CHECK(e.elsewhere == Approx(2.6 / 17).epsilon(1e-6));  // the 1 at (2, 3) is off the band

        vita::metrics::boundary_band band({1});
        band.add(map, label);
        const auto m = band.means();
        CHECK(m.band_pixels == 15);
        CHECK(m.elsewhere_pixels == 8);
        CHECK(m.band == Approx(7.8 / 15).epsilon(1e-6));
        CHECK(m.elsewhere == Approx(0.1).epsilon(1e-6));
        REQUIRE(m.ratio());
        CHECK(*m.ratio() == Approx(5.2).epsilon(1e-5));
    }
    SECTION("a batch pools its images; an image without a boundary adds only to elsewhere")
    {
        std::vector<double> labels = label_4x6, maps = map_4x6;
        labels.insert(labels.end(), 24, 1.0);
        maps.insert(maps.end(), 24, 0.5);
        const auto label = TestType::template make<3>(as(labels), {2, 4, 6});
        const auto map = TestType::template make<3>(as(maps), {2, 4, 6});
        vita::metrics::boundary_band band({1});
        band.add(map, label);
        const auto m = band.means();
        CHECK(m.images == 2);
        CHECK(m.band_pixels == 15);
        CHECK(m.elsewhere_pixels == 8 + 24);
        CHECK(m.elsewhere == Approx((0.8 + 12.0) / 32).epsilon(1e-6));
    }
    SECTION("a map that is 0 off the band has no ratio")
    {
        std::vector<double> zero_off(24, 0.0);
        const auto label = TestType::template make<2>(as(label_4x6), {4, 6});
        const auto map = TestType::template make<2>(as(zero_off), {4, 6});
        vita::metrics::boundary_band band;
        band.add(map, label);
        CHECK_FALSE(band.means().ratio());
    }
    SECTION("bad input is named")
    {
        const auto label = TestType::template make<2>(as(label_4x6), {4, 6});
        const auto wrong = TestType::template make<2>(as(map_4x6), {6, 4});
        vita::metrics::boundary_band band;
        CHECK_THROWS_WITH(band.add(wrong, label), Catch::Contains("'target'"));
        std::vector<double> bad = label_4x6;
        bad[0] = 2;
        const auto bad_label = TestType::template make<2>(as(bad), {4, 6});
        const auto map = TestType::template make<2>(as(map_4x6), {4, 6});
        CHECK_THROWS_WITH(band.add(map, bad_label), Catch::Contains("label 2"));
        CHECK_THROWS_WITH(vita::metrics::boundary_band({-2}), Catch::Contains("'width'"));
    }
}
