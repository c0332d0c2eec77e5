#pragma once
/// @file
/// The renderer and labeller of the synthetic world: one ray per pixel centre, cast against the
/// terrain's height field (block-bounded ray marching refined by bisection), the objects'
/// analytic primitives and the pond's water plane. Every output is read off the first hit.
///
/// Per pixel (H × W, row-major):
/// - `rgb`: sRGB; \f$\rho\,(E_\odot \max(0, n\cdot l)\,V + E_{\text{sky}} (0.55 + 0.45 n_z))\f$
///   with procedural albedo ρ and sun visibility V (cast shadows), then fog
///   \f$T = e^{-r/d_{\text{fog}}}\f$ over range r, exposure, sensor noise and γ = 2;
/// - `depth`: metric z-depth Z (m), 0 for sky; `inverse_depth`: 1/Z, 0 for sky;
/// - `normal`: unit surface normal in the camera frame (x right, y down, z forward), 0 for sky;
/// - `semantic`: class id (classes.hpp); `instance`: object id, 0 for terrain, water and sky;
/// - `slope`: angle between the surface normal and the world's up (degrees), NaN for sky;
/// - `elevation`: height of the hit above the local ground (terrain.hpp) in metres, NaN for sky;
///   for water, the water's depth;
/// - `shadow`: 1 where the sun does not reach the surface (cast or attached shadow).
///
/// Terrain shadows are looked up in a horizon map swept over the height nodes along the sun's
/// azimuth (exact up to the node spacing); object shadows are exact ray–primitive tests.
///
/// @code
/// auto s = vita::synth::generate_scene(7, {});
/// vita::synth::frame f = vita::synth::render(s);
/// @endcode

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <vita/core/noise.hpp>
#include <vita/core/random.hpp>
#include <vita/synth/classes.hpp>
#include <vita/synth/materials.hpp>
#include <vita/synth/math.hpp>
#include <vita/synth/objects.hpp>
#include <vita/synth/scene.hpp>
#include <vita/synth/terrain.hpp>

namespace vita::synth {

/// Parameters of the renderer.
struct render_options
{
    double max_distance = 160.0;  ///< rays end after this range (m) and see the sky; > 0
    double step_pixels = 2.0;     ///< smallest march step, in pixel footprints at the current range; > 0
    int refine_iterations = 4;    ///< bisection steps per terrain hit (then one secant step); >= 1
    bool shadows = true;          ///< cast shadows (attached shadows are always kept)
};

/// The rendered images and per-pixel truth of one scene (see the file comment for each field).
struct frame
{
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgb;        ///< H × W × 3
    std::vector<float> depth;             ///< H × W
    std::vector<float> inverse_depth;     ///< H × W
    std::vector<float> normal;            ///< H × W × 3
    std::vector<std::uint8_t> semantic;   ///< H × W
    std::vector<std::uint16_t> instance;  ///< H × W
    std::vector<float> slope;             ///< H × W, degrees
    std::vector<float> elevation;         ///< H × W, metres above the local ground
    std::vector<std::uint8_t> shadow;     ///< H × W

    std::size_t pixels() const { return static_cast<std::size_t>(width) * height; }
};

namespace detail {

/// First t in (t0, t1] where the ray o + t·d (|d| = 1) goes below the terrain, or +∞.
///
/// Super-blocks and blocks whose bound lies below the ray are skipped whole. Inside a block the step is the safe
/// distance gap / (G·|d_xy| − d_z), G the block's gradient bound, so the ray cannot pass through
/// the surface, but at least `step_per_range`·t (a pixel's footprint); the crossing is then
/// bisected and finished by one secant step.
inline double march_terrain(const terrain& land, vec3 o, vec3 d, double t0, double t1, double step_per_range,
                            int refine)
{
    const double bs = land.block_size(), bx0 = land.block_origin_x(), by0 = land.block_origin_y();
    const double ss = bs * terrain::super_blocks, inv_bs = 1.0 / bs;
    const double horizontal = std::sqrt(d.x * d.x + d.y * d.y);
    const double inv_dx = d.x != 0.0 ? 1.0 / d.x : 0.0, inv_dy = d.y != 0.0 ? 1.0 / d.y : 0.0;
    // Ray parameter at which the ray leaves the axis-aligned square of side `size` with index (i, j).
    auto exit_of = [&](double size, int i, int j, double t) {
        double te = t1;
        if (d.x != 0.0)
            te = std::min(te, (bx0 + (i + (d.x > 0.0)) * size - o.x) * inv_dx);
        if (d.y != 0.0)
            te = std::min(te, (by0 + (j + (d.y > 0.0)) * size - o.y) * inv_dy);
        return std::max(te, t);
    };
    double t = t0, t_above = t0;
    while (t < t1) {
        const vec3 p = o + d * t;
        const double ux = (p.x - bx0) * inv_bs, uy = (p.y - by0) * inv_bs;
        const int si = static_cast<int>(vita::detail::floor_fast(ux * (1.0 / terrain::super_blocks)));
        const int sj = static_cast<int>(vita::detail::floor_fast(uy * (1.0 / terrain::super_blocks)));
        const double super_top = land.super_block_max(si, sj);
        if (super_top == -HUGE_VAL)
            return HUGE_VAL;  // left the terrain
        const double t_super = exit_of(ss, si, sj, t);
        if (std::min(p.z, o.z + d.z * t_super) > super_top) {
            t_above = t_super;
            t = t_super + 1e-7;
            continue;
        }
        const int bi = static_cast<int>(vita::detail::floor_fast(ux)), bj = static_cast<int>(vita::detail::floor_fast(uy));
        const double top = land.block_max(bi, bj);
        if (top == -HUGE_VAL)
            return HUGE_VAL;
        const double t_exit = exit_of(bs, bi, bj, t);
        const double closing = land.block_gradient(bi, bj) * horizontal - d.z;  // max rate at which the gap shrinks
        if (std::min(p.z, o.z + d.z * t_exit) > top || closing <= 0.0) {
            t_above = t_exit;
            t = t_exit + 1e-7;
            continue;
        }
        for (;;) {
            const vec3 q = o + d * t;
            const double gap = q.z - land.height(q.x, q.y);
            if (gap < 0.0) {
                const vec3 a = o + d * t_above;
                double lo = t_above, hi = t, f_lo = a.z - land.height(a.x, a.y), f_hi = gap;
                for (int k = 0; k < refine; ++k) {
                    const double mid = 0.5 * (lo + hi);
                    const vec3 m = o + d * mid;
                    const double f = m.z - land.height(m.x, m.y);
                    if (f < 0.0) {
                        hi = mid;
                        f_hi = f;
                    } else {
                        lo = mid;
                        f_lo = f;
                    }
                }
                return lo + (hi - lo) * f_lo / (f_lo - f_hi);
            }
            t_above = t;
            if (t >= t_exit)
                break;
            t = std::min(t + std::max(gap / closing, step_per_range * t), t_exit);
        }
        t = t_exit + 1e-7;
    }
    return HUGE_VAL;
}

/// The lowest height at which a point of (x, y) sees the sun over the terrain, on the height
/// nodes: \f$S(p) = \max(h(p),\, S(p + \delta u) - \delta \tan\epsilon)\f$, swept from the sun's side
/// (u the sun's horizontal direction, ε its elevation), with linear interpolation across rows.
class horizon_map
{
public:
    horizon_map(const terrain& land, vec3 sun)
        : x0_(land.block_origin_x()), y0_(land.block_origin_y()), cell_(land.options().cell), nx_(land.nodes_x()),
          ny_(land.nodes_y()), h_(land.surface_at_nodes()), s_(h_.size())
    {
        const double c = cell_;
        const double horizontal = std::sqrt(sun.x * sun.x + sun.y * sun.y);
        if (horizontal < 1e-9) {  // the sun at the zenith: nothing casts a shadow
            for (int j = 0; j < ny_; ++j)
                for (int i = 0; i < nx_; ++i)
                    at(i, j) = h_[static_cast<std::size_t>(j) * nx_ + i];
            return;
        }
        const double ux = sun.x / horizontal, uy = sun.y / horizontal, tan_el = sun.z / horizontal;
        const bool x_major = std::abs(ux) >= std::abs(uy);
        // Along the major axis step one node towards the sun; the minor axis moves by `frac` nodes.
        const int n_major = x_major ? nx_ : ny_, n_minor = x_major ? ny_ : nx_;
        const double u_major = x_major ? ux : uy, u_minor = x_major ? uy : ux;
        const int dir = u_major > 0 ? 1 : -1;
        const double frac = u_minor / std::abs(u_major);
        const double drop = c / std::abs(u_major) * tan_el;
        auto cell_at = [&](int major, int minor) -> double& { return x_major ? at(major, minor) : at(minor, major); };
        const int first = dir > 0 ? n_major - 1 : 0;
        for (int m = first; m >= 0 && m < n_major; m -= dir) {
            for (int k = 0; k < n_minor; ++k) {
                const double h = x_major ? h_[static_cast<std::size_t>(k) * nx_ + m] : h_[static_cast<std::size_t>(m) * nx_ + k];
                double s = h;
                if (m != first) {
                    const double kk = std::clamp(k + frac, 0.0, n_minor - 1.0);
                    const int k0 = std::min(static_cast<int>(kk), n_minor - 2);
                    const double w = kk - k0;
                    const double up = (1.0 - w) * cell_at(m + dir, k0) + w * cell_at(m + dir, k0 + 1);
                    s = std::max(h, up - drop);
                }
                cell_at(m, k) = s;
            }
        }
    }

    /// True if a point at height z above (x, y) sees the sun over the terrain.
    bool lit(double x, double y, double z, double bias) const
    {
        const double u = std::clamp((x - x0_) / cell_, 0.0, nx_ - 1.001), v = std::clamp((y - y0_) / cell_, 0.0, ny_ - 1.001);
        const int i = static_cast<int>(u), j = static_cast<int>(v);
        const double a = u - i, b = v - j;
        const double s = (1 - b) * ((1 - a) * at(i, j) + a * at(i + 1, j)) + b * ((1 - a) * at(i, j + 1) + a * at(i + 1, j + 1));
        return z >= s - bias;
    }

private:
    double& at(int i, int j) { return s_[static_cast<std::size_t>(j) * nx_ + i]; }
    double at(int i, int j) const { return s_[static_cast<std::size_t>(j) * nx_ + i]; }

    double x0_, y0_, cell_;
    int nx_, ny_;
    std::vector<double> h_;  ///< the surface at the nodes
    std::vector<double> s_;  ///< the horizon height at the nodes
};

/// Primitives binned by their bounding disks in the plane perpendicular to the sun, so that a
/// shadow ray only tests the primitives whose disk contains its point.
class light_bins
{
public:
    light_bins(const std::vector<primitive>& prims, vec3 sun) : prims_(prims), sun_(sun)
    {
        e1_ = std::abs(sun.z) < 0.99 ? normalize(cross(sun, vec3{0, 0, 1})) : vec3{1, 0, 0};
        e2_ = cross(sun, e1_);
        if (prims.empty())
            return;
        lo1_ = lo2_ = HUGE_VAL;
        double hi1 = -HUGE_VAL, hi2 = -HUGE_VAL;
        for (const auto& p : prims) {
            const sphere s = bounding_sphere(p);
            const double a = dot(s.centre, e1_), b = dot(s.centre, e2_);
            lo1_ = std::min(lo1_, a - s.radius);
            lo2_ = std::min(lo2_, b - s.radius);
            hi1 = std::max(hi1, a + s.radius);
            hi2 = std::max(hi2, b + s.radius);
        }
        n1_ = std::max(1, static_cast<int>(std::ceil((hi1 - lo1_) / cell)));
        n2_ = std::max(1, static_cast<int>(std::ceil((hi2 - lo2_) / cell)));
        bins_.resize(static_cast<std::size_t>(n1_) * n2_);
        for (std::size_t k = 0; k < prims.size(); ++k) {
            const sphere s = bounding_sphere(prims[k]);
            const double a = dot(s.centre, e1_), b = dot(s.centre, e2_);
            for (int j = bin(b - s.radius, lo2_, n2_); j <= bin(b + s.radius, lo2_, n2_); ++j)
                for (int i = bin(a - s.radius, lo1_, n1_); i <= bin(a + s.radius, lo1_, n1_); ++i)
                    bins_[static_cast<std::size_t>(j) * n1_ + i].push_back(static_cast<std::uint32_t>(k));
        }
    }

    /// True if a primitive other than `skip` blocks the sun from point x.
    bool blocked(vec3 x, std::size_t skip) const
    {
        if (bins_.empty())
            return false;
        const double a = dot(x, e1_), b = dot(x, e2_);
        if (a < lo1_ || b < lo2_)
            return false;
        const int i = static_cast<int>((a - lo1_) / cell), j = static_cast<int>((b - lo2_) / cell);
        if (i >= n1_ || j >= n2_)
            return false;
        for (const std::uint32_t k : bins_[static_cast<std::size_t>(j) * n1_ + i])
            if (k != skip && intersect(prims_[k], x, sun_, 1e-4) < HUGE_VAL)
                return true;
        return false;
    }

private:
    static constexpr double cell = 1.0;
    static int bin(double v, double lo, int n) { return std::clamp(static_cast<int>((v - lo) / cell), 0, n - 1); }

    const std::vector<primitive>& prims_;
    vec3 sun_, e1_, e2_;
    double lo1_ = 0, lo2_ = 0;
    int n1_ = 0, n2_ = 0;
    std::vector<std::vector<std::uint32_t>> bins_;
};

/// Primitives binned by the screen tiles their projected bounding spheres may cover.
class screen_bins
{
public:
    static constexpr int tile = 16;

    screen_bins(const std::vector<primitive>& prims, const camera& cam)
        : tx_((cam.k.width + tile - 1) / tile), ty_((cam.k.height + tile - 1) / tile), bins_(static_cast<std::size_t>(tx_) * ty_)
    {
        constexpr double near = 0.05;
        for (std::size_t k = 0; k < prims.size(); ++k) {
            const sphere s = bounding_sphere(prims[k]);
            const vec3 c = cam.to_camera(s.centre - cam.position);
            int u0 = 0, u1 = tx_ - 1, v0 = 0, v1 = ty_ - 1;
            if (c.z + s.radius < near)
                continue;  // behind the camera
            if (c.z - s.radius > near) {
                // |X/Z − Xc/Zc| <= r (Zc + |Xc|) / ((Zc − r) Zc) for any point of the sphere.
                const double du = cam.k.fx * s.radius * (c.z + std::abs(c.x)) / ((c.z - s.radius) * c.z);
                const double dv = cam.k.fy * s.radius * (c.z + std::abs(c.y)) / ((c.z - s.radius) * c.z);
                const double uc = cam.k.fx * c.x / c.z + cam.k.cx, vc = cam.k.fy * c.y / c.z + cam.k.cy;
                if (uc + du < 0 || vc + dv < 0 || uc - du > cam.k.width - 1 || vc - dv > cam.k.height - 1)
                    continue;
                u0 = std::max(0, static_cast<int>(std::floor((uc - du) / tile)));
                u1 = std::min(tx_ - 1, static_cast<int>(std::floor((uc + du) / tile)));
                v0 = std::max(0, static_cast<int>(std::floor((vc - dv) / tile)));
                v1 = std::min(ty_ - 1, static_cast<int>(std::floor((vc + dv) / tile)));
            }
            for (int j = v0; j <= v1; ++j)
                for (int i = u0; i <= u1; ++i)
                    bins_[static_cast<std::size_t>(j) * tx_ + i].push_back(static_cast<std::uint32_t>(k));
        }
    }

    const std::vector<std::uint32_t>& at(int u, int v) const { return bins_[static_cast<std::size_t>(v / tile) * tx_ + u / tile]; }

private:
    int tx_, ty_;
    std::vector<std::vector<std::uint32_t>> bins_;
};

}  // namespace detail

/// Renders `s` (see the file comment for the outputs). Throws `vita::argument_error` for invalid options.
inline frame render(const scene& s, const render_options& o = {})
{
    check_greater(o.max_distance, 0.0, "render.max_distance");
    check_greater(o.step_pixels, 0.0, "render.step_pixels");
    check_arg(o.refine_iterations >= 1, "render.refine_iterations", "must be >= 1");
    const camera& cam = s.camera;
    const int W = cam.k.width, H = cam.k.height;
    frame f;
    f.width = W;
    f.height = H;
    const std::size_t n = f.pixels();
    constexpr float nan = std::numeric_limits<float>::quiet_NaN();
    f.rgb.assign(3 * n, 0);
    f.depth.assign(n, 0.0f);
    f.inverse_depth.assign(n, 0.0f);
    f.normal.assign(3 * n, 0.0f);
    f.semantic.assign(n, static_cast<std::uint8_t>(semantic_class::sky));
    f.instance.assign(n, 0);
    f.slope.assign(n, nan);
    f.elevation.assign(n, nan);
    f.shadow.assign(n, 0);

    const terrain& land = s.land;
    const appearance& look = s.look;
    const biome_traits& traits = s.traits();
    const vec3 sun = look.sun;
    const detail::screen_bins screen(s.objects, cam);
    const detail::light_bins light(s.objects, sun);
    const detail::horizon_map horizon(land, sun);
    const double step_per_range = o.step_pixels / std::max(cam.k.fx, cam.k.fy);
    const vec3 o_w = cam.position;
    const pond& water = land.pond();
    const double shadow_bias = 0.03 + land.options().cell * 0.2;

    for (int v = 0; v < H; ++v)
        for (int u = 0; u < W; ++u) {
            const std::size_t idx = static_cast<std::size_t>(v) * W + u;
            const vec3 ray = cam.ray(u, v);
            const double ray_len = length(ray);
            const vec3 d = ray * (1.0 / ray_len);

            // Nearest object.
            double t_hit = o.max_distance;
            std::size_t hit_prim = SIZE_MAX;
            for (const std::uint32_t k : screen.at(u, v)) {
                const double t = intersect(s.objects[k], o_w, d, 1e-3);
                if (t < t_hit) {
                    t_hit = t;
                    hit_prim = k;
                }
            }
            // Water plane.
            bool hit_water = false;
            if (water.radius > 0.0 && d.z < 0.0 && o_w.z > water.level) {
                const double t = (water.level - o_w.z) / d.z;
                const vec3 p = o_w + d * t;
                if (t < t_hit && (p.x - water.x) * (p.x - water.x) + (p.y - water.y) * (p.y - water.y) < water.radius * water.radius &&
                    land.height(p.x, p.y) < water.level) {
                    t_hit = t;
                    hit_water = true;
                    hit_prim = SIZE_MAX;
                }
            }
            // Terrain, up to the nearest other surface.
            double t_end = t_hit;
            if (d.z > 0.0 && o_w.z < land.max_height())
                t_end = std::min(t_end, (land.max_height() - o_w.z) / d.z);
            else if (d.z >= 0.0)
                t_end = 0.0;
            const double t_land = t_end > 0.0 ? detail::march_terrain(land, o_w, d, 0.01, t_end, step_per_range, o.refine_iterations)
                                              : HUGE_VAL;
            const bool hit_land = t_land < HUGE_VAL;
            if (hit_land) {
                t_hit = t_land;
                hit_water = false;
                hit_prim = SIZE_MAX;
            }

            vec3 colour;
            if (!hit_land && !hit_water && hit_prim == SIZE_MAX) {
                // Sky: gradient from the horizon to the zenith and a sun glow.
                const double e = std::clamp(d.z, 0.0, 1.0);
                colour = mix(look.sky.horizon, look.sky.zenith, std::sqrt(e));
                double g = std::max(0.0, dot(d, sun));
                for (int k = 0; k < 8; ++k)
                    g *= g;  // g^256
                colour = colour + look.sun_colour * (look.fog ? 0.1 : 0.35) * g;
            } else {
                const vec3 p = o_w + d * t_hit;
                vec3 n;
                semantic_class c;
                double above;
                if (hit_land) {
                    const surface_sample sm = land.sample(p.x, p.y);
                    n = normalize(vec3{-sm.dx, -sm.dy, 1.0});
                    c = land.classify(p.x, p.y, traits.cover);
                    above = sm.height - land.ground(p.x, p.y);
                } else if (hit_water) {
                    n = {0.0, 0.0, 1.0};
                    c = semantic_class::water;
                    above = water.level - land.ground(p.x, p.y);
                } else {
                    const primitive& prim = s.objects[hit_prim];
                    n = normal_at(prim, p);
                    c = prim.label;
                    above = p.z - land.ground(p.x, p.y);
                    f.instance[idx] = prim.instance;
                }
                if (dot(n, d) > 0.0)  // seen from inside or behind (grazing): face the camera
                    n = -n;
                const double z = t_hit / ray_len;
                f.depth[idx] = static_cast<float>(z);
                f.inverse_depth[idx] = static_cast<float>(1.0 / z);
                const vec3 nc = cam.to_camera(n);
                f.normal[3 * idx] = static_cast<float>(nc.x);
                f.normal[3 * idx + 1] = static_cast<float>(nc.y);
                f.normal[3 * idx + 2] = static_cast<float>(nc.z);
                f.semantic[idx] = static_cast<std::uint8_t>(c);
                f.slope[idx] = static_cast<float>(std::acos(std::clamp(n.z, -1.0, 1.0)) * (180.0 / 3.14159265358979323846));
                f.elevation[idx] = static_cast<float>(above);

                const double cos_sun = dot(n, sun);
                bool lit = cos_sun > 0.0;
                if (lit && o.shadows) {
                    const vec3 x = p + n * 1e-3;
                    lit = horizon.lit(x.x, x.y, x.z, shadow_bias) && !light.blocked(x, hit_prim);
                }
                f.shadow[idx] = lit ? 0 : 1;
                const vec3 rho = albedo(traits.palette, c, p, land.lateral(p.x, p.y), s.texture_seed);
                const vec3 irradiance = look.sun_colour * (lit ? cos_sun : 0.0) + look.ambient * (0.55 + 0.45 * n.z);
                colour = rho * irradiance;
                if (c == semantic_class::water) {  // a dark body mirroring the sky
                    const vec3 sky = mix(look.sky.horizon, look.sky.zenith, 0.3);
                    colour = mix(colour, sky, 0.55);
                }
                const double transmittance = std::exp(-t_hit / (look.fog ? look.fog_distance : 400.0));
                colour = mix(look.fog_colour, colour, transmittance);
            }
            colour = colour * look.exposure;
            for (int ch = 0; ch < 3; ++ch) {
                double value = ch == 0 ? colour.x : (ch == 1 ? colour.y : colour.z);
                value = std::sqrt(std::max(0.0, value));
                if (look.sensor_noise > 0.0) {
                    random_stream grain{hash(s.texture_seed, idx, static_cast<std::uint64_t>(ch))};
                    value += look.sensor_noise * grain.normal();
                }
                f.rgb[3 * idx + ch] = static_cast<std::uint8_t>(std::clamp(value, 0.0, 1.0) * 255.0 + 0.5);
            }
        }
    return f;
}

}  // namespace vita::synth
