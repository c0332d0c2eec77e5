#pragma once
/// @file
/// Objects standing on the terrain (the elevated obstacles): rocks, bushes and trees, built from
/// two analytic primitives, ellipsoids and vertical cylinders, with exact ray intersections and
/// normals.
///
/// A tree is a trunk (cylinder) and a crown (ellipsoid) sharing one instance id; a bush is one or
/// two ellipsoids; a rock is a flattened, half-buried ellipsoid. Every object is sunk into the
/// ground below its footprint, so no visible point floats and every visible point lies above the
/// local ground.
///
/// @code
/// auto objects = vita::synth::place_objects(land, counts, {}, rng);
/// double t = vita::synth::intersect(objects[0], origin, direction, 1e-4);  // +inf on a miss
/// @endcode

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <vita/core/check.hpp>
#include <vita/core/random.hpp>
#include <vita/synth/classes.hpp>
#include <vita/synth/math.hpp>
#include <vita/synth/terrain.hpp>

namespace vita::synth {

/// The shape of a primitive.
enum class primitive_kind : std::uint8_t {
    ellipsoid,  ///< semi-axes `radii` in a frame rotated by the yaw about z, centred on `centre`
    cylinder,   ///< vertical; base centre `centre`, radius `radii.x`, height `radii.z`; no caps
};

/// One analytic primitive of an object.
struct primitive
{
    primitive_kind kind = primitive_kind::ellipsoid;
    vec3 centre;
    vec3 radii{1.0, 1.0, 1.0};
    double cos_yaw = 1.0, sin_yaw = 0.0;  ///< rotation of the ellipsoid's frame about z
    semantic_class label = semantic_class::rock;
    std::uint16_t instance = 0;  ///< 1, 2, … per object; 0 is reserved for the terrain
};

/// A sphere enclosing a primitive.
struct sphere
{
    vec3 centre;
    double radius;
};

inline sphere bounding_sphere(const primitive& p)
{
    if (p.kind == primitive_kind::cylinder) {
        const double h = 0.5 * p.radii.z;
        return {p.centre + vec3{0.0, 0.0, h}, std::sqrt(h * h + p.radii.x * p.radii.x)};
    }
    return {p.centre, std::max({p.radii.x, p.radii.y, p.radii.z})};
}

/// The smallest t > t_min with `origin + t·direction` on the primitive's surface, or +∞.
inline double intersect(const primitive& p, vec3 origin, vec3 direction, double t_min)
{
    const vec3 q = origin - p.centre;
    if (p.kind == primitive_kind::cylinder) {
        const double r = p.radii.x;
        const double a = direction.x * direction.x + direction.y * direction.y;
        if (a <= 0.0)
            return HUGE_VAL;
        const double b = q.x * direction.x + q.y * direction.y;
        const double c = q.x * q.x + q.y * q.y - r * r;
        const double disc = b * b - a * c;
        if (disc < 0.0)
            return HUGE_VAL;
        const double s = std::sqrt(disc);
        for (const double t : {(-b - s) / a, (-b + s) / a}) {
            const double z = q.z + t * direction.z;
            if (t > t_min && z >= 0.0 && z <= p.radii.z)
                return t;
        }
        return HUGE_VAL;
    }
    // Rotate into the ellipsoid's frame and scale it to the unit sphere.
    const vec3 ql{(p.cos_yaw * q.x + p.sin_yaw * q.y) / p.radii.x, (-p.sin_yaw * q.x + p.cos_yaw * q.y) / p.radii.y,
                  q.z / p.radii.z};
    const vec3 dl{(p.cos_yaw * direction.x + p.sin_yaw * direction.y) / p.radii.x,
                  (-p.sin_yaw * direction.x + p.cos_yaw * direction.y) / p.radii.y, direction.z / p.radii.z};
    const double a = dot(dl, dl), b = dot(ql, dl), c = dot(ql, ql) - 1.0;
    const double disc = b * b - a * c;
    if (disc < 0.0)
        return HUGE_VAL;
    const double s = std::sqrt(disc);
    const double t0 = (-b - s) / a;
    if (t0 > t_min)
        return t0;
    const double t1 = (-b + s) / a;
    return t1 > t_min ? t1 : HUGE_VAL;
}

/// The outward unit normal at a point `x` on the primitive's surface (world frame).
inline vec3 normal_at(const primitive& p, vec3 x)
{
    const vec3 q = x - p.centre;
    if (p.kind == primitive_kind::cylinder)
        return normalize(vec3{q.x, q.y, 0.0});
    const double lx = (p.cos_yaw * q.x + p.sin_yaw * q.y) / (p.radii.x * p.radii.x);
    const double ly = (-p.sin_yaw * q.x + p.cos_yaw * q.y) / (p.radii.y * p.radii.y);
    return normalize(vec3{p.cos_yaw * lx - p.sin_yaw * ly, p.sin_yaw * lx + p.cos_yaw * ly, q.z / (p.radii.z * p.radii.z)});
}

/// How many objects of each kind a scene holds (chosen by the biome).
struct object_counts
{
    int trees = 10;
    int bushes = 8;
    int rocks = 8;
    bool conifers = false;  ///< tall narrow crowns (snow biome) instead of round ones
};

/// Parameters of object placement. Changing them after `place_objects` has no effect on its result.
struct object_options
{
    double density = 1.0;  ///< multiplier of the biome's object counts; >= 0
    double range = 45.0;   ///< objects stand between 2 m and `range` m ahead of the camera; > 2
    double trail_rock_probability = 0.35;  ///< chance that one rock lies on the trail itself; in [0, 1]
};

inline void check(const object_options& o)
{
    check_at_least(o.density, 0.0, "objects.density");
    check_greater(o.range, 2.0, "objects.range");
    check_arg(o.trail_rock_probability >= 0.0 && o.trail_rock_probability <= 1.0, "objects.trail_rock_probability",
              "is " + std::to_string(o.trail_rock_probability) + " but must be a probability in [0, 1]");
}

/// Places trees, bushes and rocks on `land`, off the trail (except for one optional trail rock)
/// and out of the pond, without overlapping footprints. Primitives of one object are adjacent
/// and share its instance id.
inline std::vector<primitive> place_objects(const terrain& land, const object_counts& counts,
                                            const object_options& options, random_stream rng)
{
    check(options);
    struct footprint
    {
        double x, y, r;
    };
    std::vector<footprint> taken;
    std::vector<primitive> out;
    std::uint16_t next_instance = 1;
    const auto& trail = land.trail();
    const auto& pond = land.pond();

    auto lowest_ground = [&](double x, double y, double r) {
        constexpr double ring[8][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {0.7, 0.7}, {-0.7, 0.7}, {0.7, -0.7}, {-0.7, -0.7}};
        double m = land.height(x, y);
        for (const auto& o : ring)
            m = std::min(m, land.height(x + o[0] * r, y + o[1] * r));
        return m;
    };
    // Draws a free spot for a footprint of radius r; false after a bounded number of tries.
    auto find_spot = [&](double r, bool on_trail, double& x, double& y) {
        for (int attempt = 0; attempt < 40; ++attempt) {
            y = rng.uniform(2.0 + r, options.range);
            const double spread = 0.9 * y + 4.0;
            x = on_trail ? trail.centre(y) + rng.uniform(-0.6, 0.6) * trail.half_width
                         : trail.centre(y) + rng.uniform(-spread, spread);
            if (x - r < land.x_min() || x + r > land.x_max() || y + r > land.y_max())
                continue;
            const double d = std::abs(trail.lateral(x, y));
            if (!on_trail && d < trail.half_width + r + 0.4)
                continue;
            if (pond.radius > 0.0 && std::hypot(x - pond.x, y - pond.y) < 1.3 * pond.radius + r)
                continue;
            const bool clear = std::none_of(taken.begin(), taken.end(), [&](const footprint& f) {
                return (f.x - x) * (f.x - x) + (f.y - y) * (f.y - y) < (f.r + r) * (f.r + r);
            });
            if (clear) {
                taken.push_back({x, y, r});
                return true;
            }
        }
        return false;
    };
    auto random_yaw = [&](primitive& p) {
        double cx, cy, n2;
        do {
            cx = rng.uniform(-1.0, 1.0);
            cy = rng.uniform(-1.0, 1.0);
            n2 = cx * cx + cy * cy;
        } while (n2 > 1.0 || n2 < 1e-6);
        const double n = std::sqrt(n2);
        p.cos_yaw = cx / n;
        p.sin_yaw = cy / n;
    };
    auto scaled = [&](int n) { return static_cast<int>(std::lround(n * options.density)); };

    const int trees = scaled(counts.trees);
    for (int k = 0; k < trees; ++k) {
        const double trunk_r = rng.uniform(0.12, 0.32);
        const double crown_r = counts.conifers ? rng.uniform(0.9, 1.8) : rng.uniform(1.2, 2.8);
        double x, y;
        if (!find_spot(std::max(trunk_r + 0.5, 0.6 * crown_r), false, x, y))
            continue;
        const double base = lowest_ground(x, y, trunk_r) - 0.3;
        const double crown_h = counts.conifers ? rng.uniform(2.5, 5.0) : rng.uniform(1.2, 2.6);
        const double crown_bottom = base + 0.3 + rng.uniform(0.8, counts.conifers ? 1.5 : 3.0);
        primitive trunk{primitive_kind::cylinder, {x, y, base}, {trunk_r, trunk_r, crown_bottom - base + crown_h},
                        1.0, 0.0, semantic_class::tree_trunk, next_instance};
        primitive crown{primitive_kind::ellipsoid, {x, y, crown_bottom + crown_h},
                        {crown_r, crown_r * rng.uniform(0.85, 1.15), crown_h}, 1.0, 0.0, semantic_class::tree_crown,
                        next_instance};
        random_yaw(crown);
        out.push_back(trunk);
        out.push_back(crown);
        ++next_instance;
    }
    const int bushes = scaled(counts.bushes);
    for (int k = 0; k < bushes; ++k) {
        const double r = rng.uniform(0.4, 1.2);
        double x, y;
        if (!find_spot(r, false, x, y))
            continue;
        const double rz = rng.uniform(0.35, 0.9) * r;
        const int parts = rng.bernoulli(0.5) ? 2 : 1;
        for (int p = 0; p < parts; ++p) {
            const double ox = p ? rng.uniform(-0.5, 0.5) * r : 0.0, oy = p ? rng.uniform(-0.5, 0.5) * r : 0.0;
            const double s = p ? rng.uniform(0.5, 0.8) : 1.0;
            primitive b{primitive_kind::ellipsoid,
                        {x + ox, y + oy, lowest_ground(x + ox, y + oy, s * r) + 0.55 * s * rz},
                        {s * r, s * r * rng.uniform(0.7, 1.0), s * rz},
                        1.0, 0.0, semantic_class::bush, next_instance};
            random_yaw(b);
            out.push_back(b);
        }
        ++next_instance;
    }
    const int rocks = scaled(counts.rocks);
    const bool trail_rock = rocks > 0 && rng.bernoulli(options.trail_rock_probability);
    for (int k = 0; k < rocks; ++k) {
        const double r = rng.uniform(0.2, 1.0);
        double x, y;
        const bool on_trail = trail_rock && k == 0;
        if (!find_spot(on_trail ? std::min(r, 0.5) : r, on_trail, x, y))
            continue;
        const double rx = on_trail ? std::min(r, 0.5) : r;
        const double rz = rng.uniform(0.35, 0.75) * rx;
        primitive rock{primitive_kind::ellipsoid, {x, y, lowest_ground(x, y, rx) + 0.25 * rz},
                       {rx, rx * rng.uniform(0.6, 1.0), rz}, 1.0, 0.0, semantic_class::rock, next_instance};
        random_yaw(rock);
        out.push_back(rock);
        ++next_instance;
    }
    return out;
}

}  // namespace vita::synth
