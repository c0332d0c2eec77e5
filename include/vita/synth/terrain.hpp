#pragma once
/// @file
/// The terrain of the synthetic world: a height field made of a gentle navigable ground, a carved
/// trail, steep hillsides, raised banks, an optional pond and a far ridge, and the class of the
/// surface cover at every point.
///
/// The surface is a uniform cubic B-spline over a node grid (C² smooth, exact derivatives), whose
/// node values are
/// \f[ h = g + r, \qquad g = \text{ground (gentle fBm, tilt, trail carving, pond basin)},\quad
///     r \ge 0 = \text{relief (hillside, bank, ridge)} . \f]
/// The *local ground* of a point is \f$g\f$ at its (x, y); its height above the local ground is
/// \f$z - g(x, y)\f$, so a bank's top or a hillside is elevated (\f$r > 0\f$) and so is every
/// object standing on them. The B-spline weights are non-negative, hence the interpolated relief
/// is non-negative too.
///
/// World frame: x east, y north (the trail runs roughly along +y from the camera), z up, metres.
///
/// @code
/// vita::synth::terrain land{seed, {}};
/// auto s = land.sample(x, y);            // height and gradient
/// double above = z - land.ground(x, y);  // height above the local ground
/// @endcode

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <vita/core/check.hpp>
#include <vita/core/noise.hpp>
#include <vita/core/random.hpp>
#include <vita/synth/classes.hpp>
#include <vita/synth/math.hpp>

namespace vita::synth {

/// Parameters of the terrain generator (ranges are drawn per scene). Changing them after a
/// `terrain` is built has no effect on it.
struct terrain_options
{
    double width = 90.0;               ///< extent in x (m), centred on the trail: x ∈ [−width/2, width/2]; > 0
    double depth = 84.0;               ///< extent in y (m): y ∈ [−4, depth − 4]; > 8
    double cell = 0.3;                 ///< node spacing of the height field (m); > 0
    double ground_amplitude = 0.5;     ///< amplitude of the gentle ground's fBm (m); >= 0
    double ground_wavelength = 22.0;   ///< wavelength of its first octave (m); > 0
    double max_tilt = 0.04;            ///< largest gradient of the ground's plane tilt (0.04 ≈ 2.3°); >= 0
    double trail_width_min = 2.2;      ///< trail width range (m); 0 < min <= max
    double trail_width_max = 4.0;
    double trail_sink = 0.06;          ///< how far the trail is sunk into the ground (m); >= 0
    double hill_probability = 0.85;    ///< chance of a hillside beside the trail; in [0, 1]
    double hill_height_min = 2.5;      ///< hillside height range (m); 0 <= min <= max
    double hill_height_max = 8.0;
    double hill_gradient_min = 0.4;    ///< mean gradient of the hillside flank (0.4 ≈ 22°, 0.9 ≈ 42°); 0 < min <= max
    double hill_gradient_max = 0.9;
    double bank_probability = 0.6;     ///< chance of a raised bank on the other side; in [0, 1]
    double bank_height_min = 0.35;     ///< bank height range (m); 0 <= min <= max
    double bank_height_max = 1.1;
    double pond_probability = 0.3;     ///< chance of a pond with a muddy rim; in [0, 1]
};

/// Throws `vita::argument_error` naming the first invalid field of `o`.
inline void check(const terrain_options& o)
{
    check_greater(o.width, 0.0, "terrain.width");
    check_greater(o.depth, 8.0, "terrain.depth");
    check_greater(o.cell, 0.0, "terrain.cell");
    check_at_least(o.ground_amplitude, 0.0, "terrain.ground_amplitude");
    check_greater(o.ground_wavelength, 0.0, "terrain.ground_wavelength");
    check_at_least(o.max_tilt, 0.0, "terrain.max_tilt");
    check_greater(o.trail_width_min, 0.0, "terrain.trail_width_min");
    check_at_least(o.trail_width_max, o.trail_width_min, "terrain.trail_width_max");
    check_at_least(o.trail_sink, 0.0, "terrain.trail_sink");
    check_at_least(o.hill_height_min, 0.0, "terrain.hill_height_min");
    check_at_least(o.hill_height_max, o.hill_height_min, "terrain.hill_height_max");
    check_greater(o.hill_gradient_min, 0.0, "terrain.hill_gradient_min");
    check_at_least(o.hill_gradient_max, o.hill_gradient_min, "terrain.hill_gradient_max");
    check_at_least(o.bank_height_min, 0.0, "terrain.bank_height_min");
    check_at_least(o.bank_height_max, o.bank_height_min, "terrain.bank_height_max");
    for (auto [p, name] : {std::pair{o.hill_probability, "terrain.hill_probability"},
                           std::pair{o.bank_probability, "terrain.bank_probability"},
                           std::pair{o.pond_probability, "terrain.pond_probability"}})
        check_arg(p >= 0.0 && p <= 1.0, name, "is " + std::to_string(p) + " but must be a probability in [0, 1]");
    const double nodes = (o.width / o.cell) * (o.depth / o.cell);
    check_arg(nodes <= 64e6, "terrain.cell", "gives " + std::to_string(nodes) + " height nodes; at most 64e6 are allowed");
}

/// Which classes cover the terrain (chosen by the biome).
struct surface_classes
{
    semantic_class trail = semantic_class::dirt_trail;  ///< the carved trail
    semantic_class ground = semantic_class::low_grass;  ///< everywhere else by default
    semantic_class patch = semantic_class::soil;        ///< noise-shaped patches of the ground
    double patch_cover = 0.2;                           ///< rough fraction of the ground under patches, in [0, 1)
    bool verge = true;                                  ///< high grass along stretches of the trail's edge
};

/// The centre line of the trail: \f$c(y) = c_0 + c_1 y + c_2 y^2 + a\,n(y/\lambda)\f$.
struct trail_curve
{
    double offset = 0.0;      ///< c₀ (m)
    double heading = 0.0;     ///< c₁ (dx/dy)
    double curvature = 0.0;   ///< c₂ (1/m)
    double wiggle = 0.0;      ///< a (m)
    double wavelength = 30.0; ///< λ (m)
    double half_width = 1.5;  ///< half of the trail's width (m)
    std::uint64_t seed = 0;

    double centre(double y) const
    {
        return offset + heading * y + curvature * y * y + wiggle * gradient_noise(seed, y / wavelength, 0.5);
    }
    /// dc/dy by a central difference (the curve is smooth at this scale).
    double centre_slope(double y) const { return (centre(y + 0.01) - centre(y - 0.01)) / 0.02; }
    /// Signed distance from the centre line, positive to the east; exact for a straight trail.
    double lateral(double x, double y) const
    {
        const double s = centre_slope(y);
        return (x - centre(y)) / std::sqrt(1.0 + s * s);
    }
};

/// A hillside or bank rising beside the trail: height · smoothstep((side·d − foot) / run).
struct rise
{
    int side = 0;         ///< +1 east of the trail, −1 west, 0 absent
    double foot = 0.0;    ///< lateral distance of its foot from the centre line (m)
    double run = 1.0;     ///< horizontal run of the rising flank (m); mean gradient = height / run
    double height = 0.0;  ///< (m)
};

/// A round pond: water at `level` inside a basin of `radius`, with a muddy rim.
struct pond
{
    double x = 0.0, y = 0.0;  ///< centre (m)
    double radius = 0.0;      ///< basin radius (m); 0 = no pond
    double level = 0.0;       ///< water surface height (m)
};

/// Height and gradient of the surface at a point.
struct surface_sample
{
    double height;
    double dx;  ///< ∂h/∂x
    double dy;  ///< ∂h/∂y
};

namespace detail {

/// A uniform cubic B-spline surface over nodes; node (i, j) sits at (x0 + i·cell, y0 + j·cell).
/// Outside the grid the surface is clamped to its border cells.
class bspline_grid
{
public:
    bspline_grid() = default;
    bspline_grid(int nx, int ny, double x0, double y0, double cell)
        : nx_(nx), ny_(ny), x0_(x0), y0_(y0), inv_cell_(1.0 / cell), nodes_(static_cast<std::size_t>(nx) * ny, 0.0)
    {
    }
    double& node(int i, int j) { return nodes_[static_cast<std::size_t>(j) * nx_ + i]; }
    double node(int i, int j) const { return nodes_[static_cast<std::size_t>(j) * nx_ + i]; }
    double x0() const { return x0_; }
    double y0() const { return y0_; }
    int nx() const { return nx_; }
    int ny() const { return ny_; }

    /// The surface at every node: the separable (1, 4, 1)/6 filter of the nodes (borders clamped).
    std::vector<double> values_at_nodes() const
    {
        std::vector<double> rows(nodes_.size()), out(nodes_.size());
        for (int j = 0; j < ny_; ++j)
            for (int i = 0; i < nx_; ++i)
                rows[idx(i, j)] = (node(std::max(i - 1, 0), j) + 4.0 * node(i, j) + node(std::min(i + 1, nx_ - 1), j)) / 6.0;
        for (int j = 0; j < ny_; ++j)
            for (int i = 0; i < nx_; ++i)
                out[idx(i, j)] = (rows[idx(i, std::max(j - 1, 0))] + 4.0 * rows[idx(i, j)] + rows[idx(i, std::min(j + 1, ny_ - 1))]) / 6.0;
        return out;
    }

    surface_sample sample(double x, double y) const
    {
        double wx[4], wy[4], dwx[4], dwy[4];
        const int i = locate(x, x0_, nx_, wx, dwx), j = locate(y, y0_, ny_, wy, dwy);
        double h = 0.0, hx = 0.0, hy = 0.0;
        for (int b = 0; b < 4; ++b) {
            const double* row = &nodes_[static_cast<std::size_t>(j + b) * nx_ + i];
            const double r = wx[0] * row[0] + wx[1] * row[1] + wx[2] * row[2] + wx[3] * row[3];
            const double rd = dwx[0] * row[0] + dwx[1] * row[1] + dwx[2] * row[2] + dwx[3] * row[3];
            h += wy[b] * r;
            hx += wy[b] * rd;
            hy += dwy[b] * r;
        }
        return {h, hx * inv_cell_, hy * inv_cell_};
    }

    double value(double x, double y) const
    {
        double wx[4], wy[4];
        const int i = locate(x, x0_, nx_, wx), j = locate(y, y0_, ny_, wy);
        const double* r = &nodes_[static_cast<std::size_t>(j) * nx_ + i];
        double h = 0.0;
        for (int b = 0; b < 4; ++b, r += nx_)
            h += wy[b] * (wx[0] * r[0] + wx[1] * r[1] + wx[2] * r[2] + wx[3] * r[3]);
        return h;
    }

private:
    std::size_t idx(int i, int j) const { return static_cast<std::size_t>(j) * nx_ + i; }

    /// First node index of the 4-node support of `x` and its basis weights (and their derivatives).
    int locate(double x, double origin, int n, double w[4], double* dw = nullptr) const
    {
        double u = (x - origin) * inv_cell_;
        u = u < 1.0 ? 1.0 : (u > n - 2.000001 ? n - 2.000001 : u);
        const int k = static_cast<int>(u);  // u >= 1, so truncation is floor
        const double t = u - k, s = 1.0 - t, t2 = t * t, t3 = t2 * t;
        w[0] = s * s * s * (1.0 / 6.0);
        w[1] = (3.0 * t3 - 6.0 * t2 + 4.0) * (1.0 / 6.0);
        w[2] = (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) * (1.0 / 6.0);
        w[3] = t3 * (1.0 / 6.0);
        if (dw) {
            dw[0] = -0.5 * s * s;
            dw[1] = 1.5 * t2 - 2.0 * t;
            dw[2] = -1.5 * t2 + t + 0.5;
            dw[3] = 0.5 * t2;
        }
        return k - 1;
    }

    int nx_ = 0, ny_ = 0;
    double x0_ = 0.0, y0_ = 0.0, inv_cell_ = 1.0;
    std::vector<double> nodes_;
};

}  // namespace detail

/// The terrain of one scene: drawn from a seed, then fixed.
class terrain
{
public:
    /// Number of cells per side of the blocks whose maxima bound the surface (for ray marching).
    static constexpr int block_cells = 8;
    /// Number of blocks per side of a super-block (the coarser level of the bound).
    static constexpr int super_blocks = 8;

    /// Draws the terrain's layout from `seed` and builds its height field. Throws
    /// `vita::argument_error` for invalid `options`.
    terrain(std::uint64_t seed, const terrain_options& options) : options_(options)
    {
        check(options);
        random_stream rng{seed};
        ground_seed_ = rng.next();
        cover_seed_ = rng.next();
        trail_.seed = rng.next();
        trail_.offset = 0.0;
        trail_.heading = rng.uniform(-0.12, 0.12);
        trail_.curvature = rng.uniform(-0.004, 0.004);
        trail_.wiggle = rng.uniform(0.5, 3.0);
        trail_.wavelength = rng.uniform(20.0, 45.0);
        trail_.half_width = 0.5 * rng.uniform(options.trail_width_min, options.trail_width_max);
        tilt_x_ = rng.uniform(-options.max_tilt, options.max_tilt);
        tilt_y_ = rng.uniform(-options.max_tilt, options.max_tilt);

        const int hill_side = rng.sign();
        if (rng.bernoulli(options.hill_probability)) {
            hill_.side = hill_side;
            hill_.height = rng.uniform(options.hill_height_min, options.hill_height_max);
            hill_.run = hill_.height / rng.uniform(options.hill_gradient_min, options.hill_gradient_max);
            hill_.foot = trail_.half_width + rng.uniform(1.0, 6.0);
        }
        if (rng.bernoulli(options.bank_probability)) {
            bank_.side = -hill_side;
            bank_.height = rng.uniform(options.bank_height_min, options.bank_height_max);
            bank_.run = rng.uniform(0.5, 1.0);
            bank_.foot = trail_.half_width + rng.uniform(1.0, 5.0);
        }
        if (rng.bernoulli(options.pond_probability)) {
            pond_.radius = rng.uniform(2.0, 4.5);
            pond_.y = rng.uniform(9.0, 25.0);
            const double side = -hill_side;
            const double lateral = trail_.half_width + 1.0 + pond_.radius;
            pond_.x = trail_.centre(pond_.y) + side * lateral;
            if (bank_.side != 0)  // keep the bank beyond the pond
                bank_.foot = std::max(bank_.foot, lateral + pond_.radius + 1.5);
        }
        ridge_y_ = rng.uniform(0.6, 0.8) * options.depth;
        ridge_height_ = rng.uniform(4.0, 12.0);
        build();
    }

    /// Height and gradient of the surface at (x, y).
    surface_sample sample(double x, double y) const { return height_.sample(x, y); }
    /// Height of the surface at (x, y).
    double height(double x, double y) const { return height_.value(x, y); }
    /// Height of the local (navigable) ground at (x, y): the surface without its relief.
    double ground(double x, double y) const { return ground_.value(x, y); }

    const trail_curve& trail() const { return trail_; }
    /// Signed distance from the trail's centre line, positive to the east: `trail().lateral` with
    /// the centre line and its slope interpolated linearly between the node rows.
    double lateral(double x, double y) const
    {
        const double v = std::clamp((y - ground_.y0()) / options_.cell, 0.0, static_cast<double>(centre_.size()) - 1.001);
        const auto j = static_cast<std::size_t>(v);
        const double w = v - static_cast<double>(j);
        const double c = centre_[j] + w * (centre_[j + 1] - centre_[j]);
        const double inv_norm = inv_norm_[j] + w * (inv_norm_[j + 1] - inv_norm_[j]);
        return (x - c) * inv_norm;
    }
    const rise& hillside() const { return hill_; }
    const rise& bank() const { return bank_; }
    const synth::pond& pond() const { return pond_; }
    const terrain_options& options() const { return options_; }

    double x_min() const { return -0.5 * options_.width; }
    double x_max() const { return 0.5 * options_.width; }
    double y_min() const { return -4.0; }
    double y_max() const { return options_.depth - 4.0; }
    /// Upper bound of the surface over the whole terrain.
    double max_height() const { return max_height_; }

    /// Upper bound of the surface over block (bi, bj) of `block_cells`² cells, or −∞ outside.
    double block_max(int bi, int bj) const
    {
        if (bi < 0 || bj < 0 || bi >= blocks_x_ || bj >= blocks_y_)
            return -HUGE_VAL;
        return block_max_[static_cast<std::size_t>(bj) * blocks_x_ + bi];
    }
    /// Upper bound of the surface over super-block (si, sj) of `super_blocks`² blocks, or −∞ outside.
    double super_block_max(int si, int sj) const
    {
        if (si < 0 || sj < 0 || si >= supers_x_ || sj >= supers_y_)
            return -HUGE_VAL;
        return super_max_[static_cast<std::size_t>(sj) * supers_x_ + si];
    }
    /// Upper bound of the surface's gradient norm over block (bi, bj) (which must exist).
    double block_gradient(int bi, int bj) const { return block_gradient_[static_cast<std::size_t>(bj) * blocks_x_ + bi]; }
    /// World size of a block (m).
    double block_size() const { return block_cells * options_.cell; }
    /// The surface's height at every node (row-major, `nodes_x()` × `nodes_y()`), spaced `options().cell`
    /// from (`block_origin_x()`, `block_origin_y()`).
    std::vector<double> surface_at_nodes() const { return height_.values_at_nodes(); }
    int nodes_x() const { return height_.nx(); }
    int nodes_y() const { return height_.ny(); }
    /// World coordinates of the corner of block (0, 0) (which is node (0, 0)).
    double block_origin_x() const { return height_.x0(); }
    double block_origin_y() const { return height_.y0(); }

    /// The class covering the terrain at (x, y), for a biome's `classes`.
    semantic_class classify(double x, double y, const surface_classes& classes) const
    {
        const double d = lateral(x, y);
        if (pond_.radius > 0.0) {
            const double r2 = (x - pond_.x) * (x - pond_.x) + (y - pond_.y) * (y - pond_.y);
            if (r2 < 1.44 * pond_.radius * pond_.radius && ground(x, y) < pond_.level + 0.12)
                return semantic_class::mud;
        }
        const double edge = trail_.half_width + 0.25 * value_noise(cover_seed_, x * 1.3, y * 1.3);
        if (std::abs(d) < edge)
            return classes.trail;
        if (classes.verge && std::abs(d) < edge + 0.9 && value_noise(cover_seed_ + 1, x * 0.3, y * 0.3) > 0.1)
            return semantic_class::high_grass;
        const double n = fbm_value(cover_seed_ + 2, x / 7.0, y / 7.0, {3});
        if (n > 0.6 - 1.2 * classes.patch_cover)
            return classes.patch;
        return classes.ground;
    }

private:
    static double rise_at(const rise& r, double d) { return r.side ? r.height * smoothstep((r.side * d - r.foot) / r.run) : 0.0; }

    void build()
    {
        const double c = options_.cell;
        const int nx = static_cast<int>(std::ceil(options_.width / c)) + 4;
        const int ny = static_cast<int>(std::ceil(options_.depth / c)) + 4;
        const double x0 = x_min() - 2.0 * c, y0 = y_min() - 2.0 * c;
        height_ = detail::bspline_grid(nx, ny, x0, y0, c);
        ground_ = detail::bspline_grid(nx, ny, x0, y0, c);
        const fbm_options ground_octaves{3};
        const double lambda = options_.ground_wavelength;
        auto base = [&](double x, double y) {
            return options_.ground_amplitude * fbm(ground_seed_, x / lambda, y / lambda, ground_octaves) + tilt_x_ * x +
                   tilt_y_ * y;
        };
        if (pond_.radius > 0.0)
            pond_.level = base(pond_.x, pond_.y) - 0.25;
        std::vector<double> ridge_profile(static_cast<std::size_t>(nx));
        for (int i = 0; i < nx; ++i)
            ridge_profile[static_cast<std::size_t>(i)] = 1.0 + 0.4 * gradient_noise(ground_seed_ + 13, (x0 + i * c) / 19.0, 0.75);
        centre_.resize(static_cast<std::size_t>(ny));
        inv_norm_.resize(static_cast<std::size_t>(ny));
        for (int j = 0; j < ny; ++j) {
            const double y = y0 + j * c;
            const double centre = trail_.centre(y);
            const double slope = trail_.centre_slope(y);
            const double inv_norm = 1.0 / std::sqrt(1.0 + slope * slope);
            centre_[static_cast<std::size_t>(j)] = centre;
            inv_norm_[static_cast<std::size_t>(j)] = inv_norm;
            const double trail_level = base(centre, y) - options_.trail_sink;
            const double hill_foot = hill_.foot + 1.5 * gradient_noise(ground_seed_ + 7, y / 17.0, 0.25);
            const double ridge = ridge_height_ * smoothstep((y - ridge_y_) / 10.0);
            for (int i = 0; i < nx; ++i) {
                const double x = x0 + i * c;
                const double ridge_shape = ridge_profile[static_cast<std::size_t>(i)];
                const double d = (x - centre) * inv_norm;
                double g = base(x, y);
                const double w = 1.0 - smoothstep((std::abs(d) - trail_.half_width) / 1.2);
                g += w * (trail_level - g);
                if (pond_.radius > 0.0) {
                    const double r2 = ((x - pond_.x) * (x - pond_.x) + (y - pond_.y) * (y - pond_.y)) /
                                      (pond_.radius * pond_.radius);
                    if (r2 < 1.0)
                        g -= 0.5 * (1.0 - r2) * (1.0 - r2);
                }
                double relief = 0.0;
                if (hill_.side) {
                    rise h = hill_;
                    h.foot = hill_foot;
                    relief += rise_at(h, d) * (1.0 + 0.3 * gradient_noise(ground_seed_ + 11, x / 13.0, y / 13.0));
                }
                relief += rise_at(bank_, d);
                relief += ridge * ridge_shape;
                ground_.node(i, j) = g;
                height_.node(i, j) = g + relief;
            }
        }
        blocks_x_ = (nx + block_cells - 1) / block_cells;
        blocks_y_ = (ny + block_cells - 1) / block_cells;
        block_max_.assign(static_cast<std::size_t>(blocks_x_) * blocks_y_, -HUGE_VAL);
        block_gradient_.assign(block_max_.size(), 0.0);
        max_height_ = -HUGE_VAL;
        // Block (bi, bj) covers cells [bi·B, (bi+1)·B) from the node origin; the spline over cell k
        // depends on nodes k−1 … k+2. It lies below the largest of those nodes (non-negative weights
        // summing to one), and its gradient components are convex combinations of node differences.
        for (int bj = 0; bj < blocks_y_; ++bj)
            for (int bi = 0; bi < blocks_x_; ++bi) {
                double m = -HUGE_VAL, gx = 0.0, gy = 0.0;
                const int j0 = std::max(0, bj * block_cells - 1), j1 = std::min(ny - 1, (bj + 1) * block_cells + 2);
                const int i0 = std::max(0, bi * block_cells - 1), i1 = std::min(nx - 1, (bi + 1) * block_cells + 2);
                for (int j = j0; j <= j1; ++j)
                    for (int i = i0; i <= i1; ++i) {
                        const double h = height_.node(i, j);
                        m = std::max(m, h);
                        if (i < i1)
                            gx = std::max(gx, std::abs(height_.node(i + 1, j) - h));
                        if (j < j1)
                            gy = std::max(gy, std::abs(height_.node(i, j + 1) - h));
                    }
                const std::size_t b = static_cast<std::size_t>(bj) * blocks_x_ + bi;
                block_max_[b] = m;
                block_gradient_[b] = std::sqrt(gx * gx + gy * gy) / c;
                max_height_ = std::max(max_height_, m);
            }
        supers_x_ = (blocks_x_ + super_blocks - 1) / super_blocks;
        supers_y_ = (blocks_y_ + super_blocks - 1) / super_blocks;
        super_max_.assign(static_cast<std::size_t>(supers_x_) * supers_y_, -HUGE_VAL);
        for (int bj = 0; bj < blocks_y_; ++bj)
            for (int bi = 0; bi < blocks_x_; ++bi) {
                double& m = super_max_[static_cast<std::size_t>(bj / super_blocks) * supers_x_ + bi / super_blocks];
                m = std::max(m, block_max(bi, bj));
            }
    }

    terrain_options options_;
    std::uint64_t ground_seed_ = 0, cover_seed_ = 0;
    trail_curve trail_;
    rise hill_, bank_;
    synth::pond pond_;
    double tilt_x_ = 0.0, tilt_y_ = 0.0;
    double ridge_y_ = 0.0, ridge_height_ = 0.0;
    detail::bspline_grid height_, ground_;
    std::vector<double> centre_, inv_norm_;  ///< the trail's centre and 1/√(1 + c′²) per node row
    int blocks_x_ = 0, blocks_y_ = 0, supers_x_ = 0, supers_y_ = 0;
    std::vector<double> block_max_, block_gradient_, super_max_;
    double max_height_ = 0.0;
};

}  // namespace vita::synth
