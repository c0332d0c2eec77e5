#pragma once
/// @file
/// Biomes (forest, dry grassland, snow, park with paved paths) and the scene's appearance: sun,
/// sky, fog and low light. Biomes give the cross-domain splits; fog and low light are appearance
/// shifts in the spirit of the corruption benchmark GOOSE-val-C the paper evaluates on.
///
/// @code
/// auto b = vita::synth::parse_biome("snow");                 // throws vita::argument_error if unknown
/// const auto& traits = vita::synth::traits_of(b);
/// @endcode

#include <array>
#include <cmath>
#include <string>
#include <string_view>

#include <vita/core/check.hpp>
#include <vita/core/random.hpp>
#include <vita/synth/classes.hpp>
#include <vita/synth/materials.hpp>
#include <vita/synth/math.hpp>
#include <vita/synth/objects.hpp>
#include <vita/synth/terrain.hpp>

namespace vita::synth {

/// The biomes of the synthetic world.
enum class biome { forest, dry_grassland, snow, park };

inline constexpr std::array<biome, 4> all_biomes{biome::forest, biome::dry_grassland, biome::snow, biome::park};

inline std::string_view name_of(biome b)
{
    switch (b) {
    case biome::forest: return "forest";
    case biome::dry_grassland: return "dry_grassland";
    case biome::snow: return "snow";
    case biome::park: return "park";
    }
    return "forest";
}

/// The biome named `name`; throws `vita::argument_error` listing the valid names otherwise.
inline biome parse_biome(std::string_view name)
{
    for (biome b : all_biomes)
        if (name == name_of(b))
            return b;
    throw argument_error("argument 'biome' is '" + std::string(name) +
                         "' but must be one of forest, dry_grassland, snow, park");
}

/// Sky colours of a biome (linear RGB).
struct sky_colours
{
    vec3 zenith;
    vec3 horizon;
};

/// Everything a biome decides.
struct biome_traits
{
    surface_classes cover;
    object_counts objects;
    synth::palette palette;
    sky_colours sky;
};

inline const biome_traits& traits_of(biome b)
{
    using c = semantic_class;
    auto make_palette = [](material grass, material soil, material trail, material crown, material bush, material rock,
                           material snow) {
        palette p{};
        p[std::size_t(c::asphalt)] = {srgb(92, 92, 96), srgb(70, 70, 74), 0.6, 0.12};
        p[std::size_t(c::dirt_trail)] = trail;
        p[std::size_t(c::low_grass)] = grass;
        p[std::size_t(c::high_grass)] = {grass.base * 0.75, grass.alt * 0.65, 1.2, 0.45};
        p[std::size_t(c::soil)] = soil;
        p[std::size_t(c::snow)] = snow;
        p[std::size_t(c::mud)] = {srgb(78, 60, 42), srgb(58, 44, 32), 0.8, 0.15};
        p[std::size_t(c::rock)] = rock;
        p[std::size_t(c::bush)] = bush;
        p[std::size_t(c::tree_trunk)] = {srgb(92, 70, 52), srgb(60, 45, 35), 1.5, 0.2};
        p[std::size_t(c::tree_crown)] = crown;
        p[std::size_t(c::water)] = {srgb(40, 60, 70), srgb(30, 50, 60), 0.3, 0.05};
        return p;
    };
    const material rock{srgb(130, 126, 120), srgb(96, 94, 92), 1.3, 0.3};
    const material snow{srgb(240, 242, 250), srgb(222, 228, 242), 0.4, 0.05};
    static const std::array<biome_traits, 4> table{{
        {{c::dirt_trail, c::low_grass, c::soil, 0.25, true},
         {28, 10, 6, false},
         make_palette({srgb(86, 128, 52), srgb(60, 102, 40), 0.5, 0.35}, {srgb(104, 82, 58), srgb(80, 64, 48), 0.7, 0.3},
                      {srgb(150, 118, 84), srgb(120, 94, 70), 0.8, 0.25}, {srgb(44, 86, 36), srgb(30, 64, 28), 0.9, 0.4},
                      {srgb(56, 92, 40), srgb(40, 72, 34), 1.1, 0.4}, rock, snow),
         {srgb(110, 160, 230), srgb(200, 220, 235)}},
        {{c::dirt_trail, c::low_grass, c::soil, 0.3, true},
         {3, 12, 12, false},
         make_palette({srgb(176, 160, 92), srgb(150, 132, 72), 0.4, 0.3}, {srgb(168, 134, 96), srgb(140, 112, 80), 0.6, 0.25},
                      {srgb(196, 164, 122), srgb(172, 142, 104), 0.8, 0.2}, {srgb(92, 104, 52), srgb(70, 82, 44), 0.9, 0.35},
                      {srgb(110, 112, 60), srgb(84, 90, 50), 1.1, 0.35}, rock, snow),
         {srgb(90, 150, 235), srgb(215, 225, 232)}},
        {{c::dirt_trail, c::snow, c::low_grass, 0.12, false},
         {12, 4, 12, true},
         make_palette({srgb(110, 116, 84), srgb(90, 98, 72), 0.5, 0.3}, {srgb(100, 90, 80), srgb(80, 72, 66), 0.7, 0.25},
                      {srgb(150, 138, 128), srgb(196, 192, 196), 0.9, 0.2}, {srgb(36, 64, 44), srgb(26, 48, 36), 0.9, 0.35},
                      {srgb(60, 74, 56), srgb(46, 60, 46), 1.1, 0.35}, rock, snow),
         {srgb(150, 175, 210), srgb(215, 222, 230)}},
        {{c::asphalt, c::low_grass, c::soil, 0.08, false},
         {12, 10, 3, false},
         make_palette({srgb(70, 140, 50), srgb(56, 120, 44), 0.3, 0.2}, {srgb(120, 94, 66), srgb(96, 76, 56), 0.6, 0.25},
                      {srgb(150, 118, 84), srgb(120, 94, 70), 0.8, 0.25}, {srgb(50, 100, 40), srgb(36, 78, 32), 0.9, 0.35},
                      {srgb(48, 96, 44), srgb(36, 78, 36), 1.1, 0.35}, rock, snow),
         {srgb(100, 160, 240), srgb(205, 222, 238)}},
    }};
    return table[static_cast<std::size_t>(b)];
}

/// Parameters of the appearance draw. Angles in degrees.
struct appearance_options
{
    double fog_probability = 0.15;        ///< chance of fog; in [0, 1]
    double low_light_probability = 0.15;  ///< chance of dusk light with sensor noise; in [0, 1]
    double sun_elevation_min_deg = 18.0;  ///< sun elevation range; 0 < min <= max < 90
    double sun_elevation_max_deg = 60.0;
};

inline void check(const appearance_options& o)
{
    check_arg(o.fog_probability >= 0.0 && o.fog_probability <= 1.0, "appearance.fog_probability",
              "is " + std::to_string(o.fog_probability) + " but must be a probability in [0, 1]");
    check_arg(o.low_light_probability >= 0.0 && o.low_light_probability <= 1.0, "appearance.low_light_probability",
              "is " + std::to_string(o.low_light_probability) + " but must be a probability in [0, 1]");
    check_greater(o.sun_elevation_min_deg, 0.0, "appearance.sun_elevation_min_deg");
    check_at_least(o.sun_elevation_max_deg, o.sun_elevation_min_deg, "appearance.sun_elevation_max_deg");
    check_arg(o.sun_elevation_max_deg < 90.0, "appearance.sun_elevation_max_deg", "must be < 90");
}

/// How a scene is lit and seen.
struct appearance
{
    vec3 sun;                  ///< unit vector towards the sun (world)
    vec3 sun_colour;           ///< irradiance of the sun (linear RGB)
    vec3 ambient;              ///< irradiance of the sky on an upward surface
    sky_colours sky;
    double fog_distance = 0;   ///< extinction distance (m); 0 = no fog (only a faint aerial perspective)
    vec3 fog_colour;
    double exposure = 1.0;     ///< multiplies the radiance before tone mapping
    double sensor_noise = 0;   ///< standard deviation of additive noise on the 0–1 output
    double sun_elevation_deg = 0, sun_azimuth_deg = 0;
    bool fog = false, low_light = false;
};

/// Draws the sun (from the side of the trail more often than not, so tree and hill shadows fall
/// across it), fog and low light.
inline appearance draw_appearance(const biome_traits& traits, const appearance_options& o, random_stream rng)
{
    check(o);
    constexpr double deg = 3.14159265358979323846 / 180.0;
    appearance a;
    a.sun_elevation_deg = rng.uniform(o.sun_elevation_min_deg, o.sun_elevation_max_deg);
    a.sun_azimuth_deg = rng.uniform(-1.0, 1.0) * 60.0 + (rng.bernoulli(0.5) ? 90.0 : -90.0) + (rng.bernoulli(0.3) ? 180.0 : 0.0);
    const double el = a.sun_elevation_deg * deg, az = a.sun_azimuth_deg * deg;
    a.sun = {std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el)};
    a.sky = traits.sky;
    a.sun_colour = vec3{1.0, 0.96, 0.88} * 2.6;
    a.ambient = mix(traits.sky.zenith, traits.sky.horizon, 0.5) * 0.9;
    a.fog_colour = traits.sky.horizon;
    a.fog = rng.bernoulli(o.fog_probability);
    a.low_light = rng.bernoulli(o.low_light_probability);
    if (a.fog) {
        a.fog_distance = rng.uniform(12.0, 35.0);
        a.fog_colour = srgb(200, 204, 208);
        a.sky = {a.fog_colour * 0.95, a.fog_colour};
        a.sun_colour = a.sun_colour * 0.45;
        a.ambient = a.ambient * 1.1;
    }
    if (a.low_light) {
        a.exposure = rng.uniform(0.18, 0.35);
        a.sun_colour = a.sun_colour * vec3{1.0, 0.72, 0.5};
        a.sensor_noise = rng.uniform(0.015, 0.04);
    }
    return a;
}

}  // namespace vita::synth
