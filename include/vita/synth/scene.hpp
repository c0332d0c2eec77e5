#pragma once
/// @file
/// A scene of the synthetic world and its generator: terrain, objects, camera and appearance,
/// all drawn from one seed through independent random sub-streams (so, for example, more rocks
/// never change the terrain).
///
/// @code
/// vita::synth::scene_options o;
/// o.biome = vita::synth::biome::snow;
/// vita::synth::scene s = vita::synth::generate_scene(/*seed=*/42, o);
/// @endcode

#include <cstdint>
#include <optional>
#include <vector>

#include <vita/core/random.hpp>
#include <vita/synth/biome.hpp>
#include <vita/synth/camera.hpp>
#include <vita/synth/objects.hpp>
#include <vita/synth/terrain.hpp>

namespace vita::synth {

/// Everything that parameterises a scene besides its seed.
struct scene_options
{
    int width = 256;            ///< image width (px), > 0
    int height = 256;           ///< image height (px), > 0
    double hfov_deg = 90.0;     ///< horizontal field of view, in (0, 180); ignored when `intrinsics` is set
    std::optional<pinhole> intrinsics;  ///< explicit intrinsics (and size), overriding width, height and hfov
    synth::biome biome = biome::forest;
    terrain_options terrain;
    object_options objects;
    camera_options camera;
    appearance_options appearance;
};

/// One generated scene.
struct scene
{
    std::uint64_t seed;
    synth::biome biome;
    synth::terrain land;
    std::vector<primitive> objects;
    synth::camera camera;
    synth::appearance look;
    std::uint64_t texture_seed;

    const biome_traits& traits() const { return traits_of(biome); }
};

/// The scene of `seed`. Throws `vita::argument_error` naming the first invalid option.
inline scene generate_scene(std::uint64_t seed, const scene_options& o)
{
    const pinhole k = o.intrinsics ? *o.intrinsics : pinhole_from_fov(o.width, o.height, o.hfov_deg);
    const random_stream root{seed};
    const biome_traits& traits = traits_of(o.biome);
    terrain land{root.fork(1).next(), o.terrain};
    auto objects = place_objects(land, traits.objects, o.objects, root.fork(2));
    const camera cam = place_camera(land, k, o.camera, root.fork(3));
    const appearance look = draw_appearance(traits, o.appearance, root.fork(4));
    return {seed, o.biome, std::move(land), std::move(objects), cam, look, root.fork(5).next()};
}

}  // namespace vita::synth
