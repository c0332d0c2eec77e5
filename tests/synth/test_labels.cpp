// Training, annotator and evaluation labels of the synthetic world.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include <vita/core/error.hpp>
#include <vita/core/random.hpp>
#include <vita/synth/labels.hpp>

using namespace vita::synth;

namespace {

frame render_small(int seed, biome b)
{
    scene_options o;
    o.width = o.height = 128;
    o.biome = b;
    return render(generate_scene(seed, o));
}

}  // namespace

TEST_CASE("The distance transform is exact on a random mask", "[synth][labels]")
{
    const int W = 23, H = 17;
    std::vector<std::uint8_t> mask(W * H);
    vita::random_stream r{5};
    for (auto& m : mask)
        m = r.bernoulli(0.1);
    const auto d = squared_distance_to(mask, W, H, 1);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            double best = HUGE_VAL;
            for (int v = 0; v < H; ++v)
                for (int u = 0; u < W; ++u)
                    if (mask[v * W + u])
                        best = std::min(best, double((u - x) * (u - x) + (v - y) * (v - y)));
            CHECK(d[y * W + x] == best);
        }
    CHECK(squared_distance_to(std::vector<std::uint8_t>(6, 0), 3, 2, 1)[0] == HUGE_VAL);
}

TEST_CASE("Training labels follow the class remapping, so steep grass is positive", "[synth][labels]")
{
    const std::vector<std::uint8_t> semantic{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13};
    CHECK(traversable_mask(semantic) == std::vector<std::uint8_t>{0, 1, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0});
    CHECK(traversable_mask(semantic, false) == std::vector<std::uint8_t>{0, 1, 1, 1, 0, 1, 1, 0, 0, 0, 0, 0, 0, 0});
    CHECK(borderline_mask(semantic) == std::vector<std::uint8_t>{0, 0, 0, 0, 1, 0, 0, 1, 0, 0, 0, 0, 0, 0});
}

TEST_CASE("Evaluation labels are the traversable labels minus steep and elevated ground", "[synth][labels]")
{
    std::size_t steep_or_high = 0;
    for (int seed = 1; seed <= 8; ++seed) {
        const frame f = render_small(seed, all_biomes[seed % 4]);
        const auto train = traversable_mask(f.semantic);
        const evaluation_policy policy;
        const auto eval = evaluation_label(f, policy);
        for (std::size_t i = 0; i < f.pixels(); ++i) {
            CHECK(eval[i] <= train[i]);
            if (train[i] && !eval[i]) {
                CHECK((f.slope[i] >= policy.max_slope_deg || f.elevation[i] >= policy.max_elevation));
                ++steep_or_high;
            }
        }
    }
    CHECK(steep_or_high > 1000);
}

TEST_CASE("Annotators differ only near boundaries and on borderline surfaces", "[synth][labels]")
{
    const auto panel = default_annotators();
    std::size_t disagreements = 0;
    for (int seed = 1; seed <= 6; ++seed) {
        const frame f = render_small(seed, all_biomes[seed % 4]);
        const auto canonical = traversable_mask(f.semantic);
        const auto to_negative = squared_distance_to(canonical, f.width, f.height, 0);
        const auto to_positive = squared_distance_to(canonical, f.width, f.height, 1);
        const auto to_borderline = squared_distance_to(borderline_mask(f.semantic), f.width, f.height, 1);
        std::vector<std::vector<std::uint8_t>> labels;
        double reach_max = 0.0;
        for (std::size_t a = 0; a < panel.size(); ++a) {
            labels.push_back(annotate(f, panel[a], vita::hash(seed, a)));
            reach_max = std::max(reach_max, reach(panel[a], f.width));
        }
        const double r2 = (reach_max + 1.0) * (reach_max + 1.0);
        for (std::size_t i = 0; i < f.pixels(); ++i) {
            const bool agree = std::all_of(labels.begin(), labels.end(), [&](const auto& l) { return l[i] == labels[0][i]; });
            if (agree)
                continue;
            ++disagreements;
            const double to_boundary = canonical[i] ? to_negative[i] : to_positive[i];
            CHECK((to_boundary <= r2 || to_borderline[i] <= r2));
        }
        // Conservative ⊆ neutral ⊆ liberal away from borderline surfaces.
        for (std::size_t i = 0; i < f.pixels(); ++i)
            if (to_borderline[i] > r2) {
                CHECK(labels[0][i] <= labels[2][i]);
            }
    }
    CHECK(disagreements > 500);
}

TEST_CASE("An annotator without shift or jitter reproduces the class remapping", "[synth][labels]")
{
    const frame f = render_small(3, biome::forest);
    const annotator exact{"exact", 0.0, 0.0, true};
    CHECK(annotate(f, exact, 1) == traversable_mask(f.semantic));
    const annotator strict{"strict", 0.0, 0.0, false};
    CHECK(annotate(f, strict, 1) == traversable_mask(f.semantic, false));
}

TEST_CASE("One annotator is picked per image, deterministically and evenly", "[synth][labels]")
{
    std::vector<int> counts(3);
    for (std::uint64_t seed = 0; seed < 3000; ++seed) {
        const auto k = pick_annotator(seed, 3);
        REQUIRE(k < 3);
        CHECK(k == pick_annotator(seed, 3));
        ++counts[k];
    }
    for (int c : counts)
        CHECK(c > 900);
    CHECK_THROWS_AS(pick_annotator(1, 0), vita::argument_error);
}

TEST_CASE("Bad annotator and evaluation parameters are rejected", "[synth][labels]")
{
    const frame f = render_small(1, biome::park);
    CHECK_THROWS_WITH(annotate(f, {"x", 0.5, 0.0, true}, 1), Catch::Contains("annotator.boundary_shift"));
    CHECK_THROWS_WITH(evaluation_label(f, {0.0, 0.2}), Catch::Contains("evaluation.max_slope_deg"));
    CHECK_THROWS_WITH(evaluation_label(f, {15.0, -1.0}), Catch::Contains("evaluation.max_elevation"));
}
