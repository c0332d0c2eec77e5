#pragma once
/// @file
/// Procedural materials: the albedo of every class as a function of the world position, so the
/// texture sticks to the surface and a cast shadow darkens one continuous texture.
///
/// \f[ \rho(p) = \mathrm{mix}\big(\rho_0, \rho_1, \tfrac12 + \tfrac12 n_{\text{coarse}}(s p)\big)
///     \cdot \big(1 + c\, n_{\text{fine}}(8 s p)\big) \f]
/// with value-noise fBm \f$n\f$, scale s and contrast c per material; trails add darker wheel
/// ruts. Colours are linear RGB in [0, 1] (written from sRGB with γ = 2).
///
/// @code
/// vita::synth::palette p = vita::synth::palette_of(vita::synth::biome::forest);
/// vec3 rho = vita::synth::albedo(p, semantic_class::low_grass, point, lateral, seed);
/// @endcode

#include <array>
#include <cmath>
#include <cstdint>

#include <vita/core/noise.hpp>
#include <vita/core/random.hpp>
#include <vita/synth/classes.hpp>
#include <vita/synth/math.hpp>

namespace vita::synth {

/// Linear RGB of an sRGB colour given in 0–255, with the γ = 2 approximation used throughout.
constexpr vec3 srgb(double r, double g, double b) { return {r * r / 65025.0, g * g / 65025.0, b * b / 65025.0}; }

/// One material: two colours mixed by coarse noise, modulated by fine noise.
struct material
{
    vec3 base = srgb(128, 128, 128);
    vec3 alt = srgb(100, 100, 100);
    double scale = 1.0;     ///< spatial frequency of the coarse noise (1/m)
    double contrast = 0.2;  ///< amplitude of the fine modulation, in [0, 1)
};

/// The material of every class, indexed by class id.
using palette = std::array<material, class_count>;

/// The albedo of class `c` at world point `p`; `lateral` is the signed distance from the trail's
/// centre line (m), used for the ruts of trails and paths.
inline vec3 albedo(const palette& pal, semantic_class c, vec3 p, double lateral, std::uint64_t seed)
{
    const material& m = pal[static_cast<std::size_t>(c)];
    const auto id = static_cast<std::uint64_t>(c);
    // Vertical surfaces (trunks, rock flanks) take z into the second coordinate.
    const double u = p.x * m.scale, v = (p.y + 0.7 * p.z) * m.scale;
    const double coarse = fbm_value(hash(seed, id), u, v, {2});
    const double fine = value_noise(hash(seed, id, 1), 8.0 * u + 0.5 * p.z, 8.0 * v);
    vec3 rho = mix(m.base, m.alt, 0.5 + 0.5 * coarse) * (1.0 + m.contrast * fine);
    if (c == semantic_class::dirt_trail || c == semantic_class::asphalt) {
        const double rut = std::abs(std::abs(lateral) - 0.6);
        if (rut < 0.15)
            rho = rho * (c == semantic_class::dirt_trail ? 0.78 : 0.9);
    }
    if (c == semantic_class::tree_trunk)  // vertical bark furrows
        rho = rho * (0.8 + 0.2 * value_noise(hash(seed, id, 2), 3.0 * (p.x + p.y) * m.scale, 0.3 * p.z));
    return rho;
}

}  // namespace vita::synth
