// The rendered world checked against itself: depth, normals, slope and elevation agree.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include <vita/core/error.hpp>
#include <vita/synth/render.hpp>

using namespace vita::synth;

namespace {

scene_options small(biome b = biome::forest, int size = 128)
{
    scene_options o;
    o.width = o.height = size;
    o.biome = b;
    return o;
}

double angle_deg(vec3 a, vec3 b) { return std::acos(std::clamp(dot(normalize(a), normalize(b)), -1.0, 1.0)) * 180.0 / M_PI; }

vec3 normal_of(const frame& f, std::size_t i)
{
    return {f.normal[3 * i], f.normal[3 * i + 1], f.normal[3 * i + 2]};
}

double percentile(std::vector<double> v, double q)
{
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(q * (v.size() - 1))];
}

}  // namespace

TEST_CASE("Finite differences of the rendered depth reproduce the rendered normals", "[synth][render]")
{
    for (const biome b : all_biomes) {
        const scene s = generate_scene(100 + static_cast<int>(b), small(b, 256));
        const frame f = render(s);
        const pinhole& k = s.camera.k;
        auto point = [&](int u, int v) {
            const double z = f.depth[static_cast<std::size_t>(v) * f.width + u];
            return vec3{z * (u - k.cx) / k.fx, z * (v - k.cy) / k.fy, z};
        };
        std::vector<double> errors;
        for (int v = 1; v + 1 < f.height; ++v)
            for (int u = 1; u + 1 < f.width; ++u) {
                const std::size_t i = static_cast<std::size_t>(v) * f.width + u;
                if (f.depth[i] == 0.0f)
                    continue;
                // Only where the 3 × 3 neighbourhood is one smooth surface.
                bool smooth = true;
                for (int dv = -1; dv <= 1 && smooth; ++dv)
                    for (int du = -1; du <= 1 && smooth; ++du) {
                        const std::size_t j = i + static_cast<std::ptrdiff_t>(dv) * f.width + du;
                        smooth = f.instance[j] == f.instance[i] && f.depth[j] > 0.0f &&
                                 std::abs(f.depth[j] - f.depth[i]) < 0.03 * f.depth[i] &&
                                 (f.semantic[j] == static_cast<std::uint8_t>(semantic_class::water)) ==
                                     (f.semantic[i] == static_cast<std::uint8_t>(semantic_class::water));
                    }
                if (!smooth)
                    continue;
                const vec3 fd = cross(point(u + 1, v) - point(u - 1, v), point(u, v + 1) - point(u, v - 1));
                errors.push_back(angle_deg(-fd, normal_of(f, i)));
            }
        INFO("biome " << name_of(b) << ", " << errors.size() << " smooth pixels");
        REQUIRE(errors.size() > 20000);
        // Measured: median below 0.01°, 90th percentile below 0.2°, 99th below 2.1°.
        CHECK(percentile(errors, 0.5) < 0.1);
        CHECK(percentile(errors, 0.9) < 1.0);
        CHECK(percentile(errors, 0.99) < 5.0);
    }
}

TEST_CASE("The slope is the angle between the normal and the world's up", "[synth][render]")
{
    const scene s = generate_scene(3, small());
    const frame f = render(s);
    const vec3 up = s.camera.to_camera({0.0, 0.0, 1.0});
    std::size_t checked = 0;
    for (std::size_t i = 0; i < f.pixels(); ++i) {
        if (f.depth[i] == 0.0f) {
            CHECK(std::isnan(f.slope[i]));
            CHECK(std::isnan(f.elevation[i]));
            continue;
        }
        const vec3 n = normal_of(f, i);
        CHECK(length(n) == Approx(1.0).epsilon(1e-5));
        CHECK(f.slope[i] == Approx(angle_deg(n, up)).margin(0.05));
        ++checked;
    }
    CHECK(checked > f.pixels() / 3);
}

TEST_CASE("Depth and inverse depth agree, the sky has neither, and normals face the camera", "[synth][render]")
{
    const scene s = generate_scene(4, small(biome::park));
    const frame f = render(s);
    std::size_t sky = 0;
    for (int v = 0; v < f.height; ++v)
        for (int u = 0; u < f.width; ++u) {
            const std::size_t i = static_cast<std::size_t>(v) * f.width + u;
            if (f.semantic[i] == static_cast<std::uint8_t>(semantic_class::sky)) {
                CHECK(f.depth[i] == 0.0f);
                CHECK(f.inverse_depth[i] == 0.0f);
                ++sky;
                continue;
            }
            CHECK(f.depth[i] > 0.0f);
            CHECK(f.depth[i] * f.inverse_depth[i] == Approx(1.0f).epsilon(1e-6));
            const vec3 ray{(u - s.camera.k.cx) / s.camera.k.fx, (v - s.camera.k.cy) / s.camera.k.fy, 1.0};
            CHECK(dot(normal_of(f, i), ray) < 0.0);
        }
    CHECK(sky > 0);
    CHECK(sky < f.pixels() / 2);
}

TEST_CASE("A flat world has zero slope and zero elevation", "[synth][render]")
{
    scene_options o = small();
    o.terrain.ground_amplitude = 0.0;
    o.terrain.max_tilt = 0.0;
    o.terrain.trail_sink = 0.0;
    o.terrain.hill_probability = 0.0;
    o.terrain.bank_probability = 0.0;
    o.terrain.pond_probability = 0.0;
    o.objects.density = 0.0;
    const scene s = generate_scene(5, o);
    const frame f = render(s);
    std::size_t near = 0;
    for (std::size_t i = 0; i < f.pixels(); ++i)
        if (f.depth[i] > 0.0f && f.depth[i] < 35.0f) {  // before the far ridge
            CHECK(f.slope[i] == Approx(0.0).margin(1e-3));
            CHECK(f.elevation[i] == Approx(0.0).margin(1e-6));
            ++near;
        }
    CHECK(near > f.pixels() / 4);
}

TEST_CASE("Every pixel of an elevated obstacle lies above the local ground", "[synth][render]")
{
    std::size_t obstacles = 0;
    for (int seed = 10; seed < 14; ++seed) {
        const scene s = generate_scene(seed, small(all_biomes[seed % 4]));
        const frame f = render(s);
        for (std::size_t i = 0; i < f.pixels(); ++i)
            if (info(f.semantic[i]).elevated_obstacle) {
                CHECK(f.elevation[i] > 0.0f);
                CHECK(f.instance[i] > 0);
                ++obstacles;
            } else {
                CHECK(f.instance[i] == 0);
            }
    }
    CHECK(obstacles > 1000);
}

TEST_CASE("Steep hillsides are covered in grass that the class remapping calls traversable", "[synth][render]")
{
    std::size_t steep_grass = 0;
    for (int seed = 20; seed < 26; ++seed) {
        const frame f = render(generate_scene(seed, small(biome::forest)));
        for (std::size_t i = 0; i < f.pixels(); ++i)
            steep_grass += f.semantic[i] == static_cast<std::uint8_t>(semantic_class::low_grass) && f.slope[i] > 25.0f;
    }
    CHECK(steep_grass > 500);
}

TEST_CASE("Cast shadows cut across one material and darken it", "[synth][render]")
{
    std::size_t boundaries = 0;
    double lit_sum = 0.0, shadow_sum = 0.0;
    std::size_t lit_n = 0, shadow_n = 0;
    for (int seed = 30; seed < 36; ++seed) {
        scene_options o = small(biome::forest);
        o.appearance.fog_probability = 0.0;
        o.appearance.low_light_probability = 0.0;
        const frame f = render(generate_scene(seed, o));
        const auto trail = static_cast<std::uint8_t>(semantic_class::dirt_trail);
        for (int v = 0; v < f.height; ++v)
            for (int u = 0; u + 1 < f.width; ++u) {
                const std::size_t i = static_cast<std::size_t>(v) * f.width + u;
                if (f.semantic[i] != trail)
                    continue;
                boundaries += f.semantic[i + 1] == trail && f.shadow[i] != f.shadow[i + 1];
                const double luma = f.rgb[3 * i] + f.rgb[3 * i + 1] + f.rgb[3 * i + 2];
                (f.shadow[i] ? shadow_sum : lit_sum) += luma;
                ++(f.shadow[i] ? shadow_n : lit_n);
            }
    }
    REQUIRE(shadow_n > 500);
    REQUIRE(lit_n > 500);
    CHECK(boundaries > 50);
    CHECK(shadow_sum / shadow_n < 0.75 * (lit_sum / lit_n));
}

TEST_CASE("The same seed renders the same bytes and another seed does not", "[synth][render]")
{
    const auto o = small(biome::snow);
    const frame a = render(generate_scene(77, o)), b = render(generate_scene(77, o)), c = render(generate_scene(78, o));
    CHECK(a.rgb == b.rgb);
    CHECK(a.depth == b.depth);
    CHECK(a.semantic == b.semantic);
    CHECK(a.normal == b.normal);
    CHECK(a.rgb != c.rgb);
    CHECK(a.depth != c.depth);
}

TEST_CASE("Bad scene options are rejected with vita::argument_error naming them", "[synth][render]")
{
    scene_options o;
    o.width = 0;
    CHECK_THROWS_AS(generate_scene(1, o), vita::argument_error);
    CHECK_THROWS_WITH(generate_scene(1, o), Catch::Contains("size"));
    o = {};
    o.terrain.cell = -1.0;
    CHECK_THROWS_WITH(generate_scene(1, o), Catch::Contains("terrain.cell"));
    o = {};
    o.terrain.hill_probability = 1.5;
    CHECK_THROWS_WITH(generate_scene(1, o), Catch::Contains("terrain.hill_probability"));
    o = {};
    o.hfov_deg = 180.0;
    CHECK_THROWS_AS(generate_scene(1, o), vita::argument_error);
    o = {};
    o.objects.density = -1.0;
    CHECK_THROWS_WITH(generate_scene(1, o), Catch::Contains("objects.density"));
    CHECK_THROWS_AS(parse_biome("desert"), vita::argument_error);
    CHECK_THROWS_WITH(parse_biome("desert"), Catch::Contains("forest, dry_grassland, snow, park"));
    CHECK(parse_biome("snow") == biome::snow);
    render_options r;
    r.step_pixels = 0.0;
    CHECK_THROWS_WITH(render(generate_scene(1, small()), r), Catch::Contains("render.step_pixels"));
}

TEST_CASE("A seed renders the same bytes on every machine (golden hashes)", "[synth][render]")
{
    // FNV-1a over rgb, semantic and depth of 64² renders of seed 2026. The same values come out of
    // GCC 12 at -O0/-O2/-O3, GCC with -mfma -ffp-contract=fast and Clang 14 (x86-64, glibc).
    // A change here means the world changed: update the values only for an intended change.
    const std::pair<biome, std::uint64_t> golden[] = {{biome::forest, 0xd15126fa059a822bull},
                                                      {biome::dry_grassland, 0x98b0a15f9970c231ull},
                                                      {biome::snow, 0x92ba9a683658db75ull},
                                                      {biome::park, 0x89001316b04cb43cull}};
    auto fnv = [](const void* p, std::size_t n, std::uint64_t h) {
        const auto* b = static_cast<const unsigned char*>(p);
        for (std::size_t i = 0; i < n; ++i)
            h = (h ^ b[i]) * 0x100000001b3ull;
        return h;
    };
    for (const auto& [b, expected] : golden) {
        const frame f = render(generate_scene(2026, small(b, 64)));
        std::uint64_t h = 0xcbf29ce484222325ull;
        h = fnv(f.rgb.data(), f.rgb.size(), h);
        h = fnv(f.semantic.data(), f.semantic.size(), h);
        h = fnv(f.depth.data(), f.depth.size() * sizeof(float), h);
        INFO("biome " << name_of(b));
        CHECK(h == expected);
    }
}
