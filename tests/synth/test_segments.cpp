// The segments SAM2 is pretrained on: object instances and connected stuff regions of a frame.
#include <catch2/catch.hpp>

#include <cstdint>
#include <set>
#include <vector>

#include <vita/core/error.hpp>
#include <vita/synth/render.hpp>
#include <vita/synth/segments.hpp>

namespace {

using vita::synth::semantic_class;

/// A hand-made 6 x 8 frame: two grass regions split by a trail column, a two-part object
/// (instance 4, not connected in the image), a 1-pixel rock and sky on the top row.
vita::synth::frame segment_test_frame()
{
    vita::synth::frame f;
    f.width = 8;
    f.height = 6;
    f.semantic.assign(48, static_cast<std::uint8_t>(semantic_class::low_grass));
    f.instance.assign(48, 0);
    for (int x = 0; x < 8; ++x)
        f.semantic[static_cast<std::size_t>(x)] = static_cast<std::uint8_t>(semantic_class::sky);
    for (int y = 1; y < 6; ++y)
        f.semantic[static_cast<std::size_t>(y * 8 + 3)] = static_cast<std::uint8_t>(semantic_class::dirt_trail);
    for (const int i : {9, 10, 17, 18, 14, 15}) {  // instance 4: a 2x2 block at (1..2, 1..2) and a pair at row 1, x 6..7
        f.semantic[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(semantic_class::bush);
        f.instance[static_cast<std::size_t>(i)] = 4;
    }
    f.semantic[45] = static_cast<std::uint8_t>(semantic_class::rock);  // (5, 5)
    f.instance[45] = 7;
    return f;
}

}  // namespace

TEST_CASE("segments: an object is its instance, stuff is split into 4-connected regions of one class", "[synth][segments]")
{
    const auto f = segment_test_frame();
    vita::synth::segment_options o;
    o.min_area_fraction = 0;
    o.min_area_pixels = 1;
    const auto s = vita::synth::segments_of(f, o);
    // sky (row 0), bush (instance 4), left grass, trail, right grass, rock: in order of first pixel.
    REQUIRE(s.count() == 6);
    CHECK(s.classes[0] == semantic_class::sky);
    CHECK(s.area[0] == 8);
    CHECK(s.classes[1] == semantic_class::low_grass);  // (0, 1) comes before the bush at (1, 1)
    CHECK(s.classes[2] == semantic_class::bush);
    CHECK(s.is_object[2]);
    CHECK(s.area[2] == 6);                              // both parts of instance 4
    CHECK(s.label[9] == s.label[15]);
    CHECK(s.classes[3] == semantic_class::dirt_trail);
    CHECK(s.area[3] == 5);
    CHECK(s.classes[4] == semantic_class::low_grass);   // the grass right of the trail is another region
    CHECK(s.label[8] != s.label[12]);
    CHECK(s.area[1] + s.area[4] == 40 - 5 - 6 - 1);
    CHECK(s.classes[5] == semantic_class::rock);
    CHECK(s.area[5] == 1);

    // Tiny segments are dropped and the rest renumbered; sky can be left out.
    o.min_area_pixels = 2;
    o.include_sky = false;
    const auto t = vita::synth::segments_of(f, o);
    REQUIRE(t.count() == 4);
    CHECK(t.label[0] == -1);
    CHECK(t.label[45] == -1);
    for (std::size_t k = 0; k < t.count(); ++k)
        CHECK(t.area[k] >= 2);
}

TEST_CASE("segments of rendered scenes cover most of the image and respect the area rule", "[synth][segments]")
{
    for (const auto b : vita::synth::all_biomes) {
        vita::synth::scene_options o;
        o.width = o.height = 96;
        o.biome = b;
        const auto f = vita::synth::render(vita::synth::generate_scene(17, o));
        const auto s = vita::synth::segments_of(f);
        CAPTURE(vita::synth::name_of(b));
        REQUIRE(s.count() >= 3);
        std::size_t covered = 0;
        std::vector<std::size_t> area(s.count(), 0);
        for (const auto l : s.label)
            if (l >= 0) {
                ++covered;
                ++area[static_cast<std::size_t>(l)];
            }
        CHECK(covered > f.pixels() * 8 / 10);
        for (std::size_t k = 0; k < s.count(); ++k) {
            CHECK(area[k] == s.area[k]);
            CHECK(s.area[k] >= 19);  // ceil(0.002 · 96²) = 19 > min_area_pixels
        }
    }
    vita::synth::segment_options bad;
    bad.min_area_fraction = 1.0;
    CHECK_THROWS_AS(vita::synth::segments_of(segment_test_frame(), bad), vita::argument_error);
    CHECK_THROWS_AS(vita::synth::segments_of(vita::synth::frame{}), vita::argument_error);
}
