#pragma once
// Analytic scenes for the geometry tests: a pinhole camera at a known height and pitch over flat
// ground, optionally with a ramp of known angle and axis-aligned boxes standing on the ground.
// Depth is rendered exactly by ray casting (no meshes, no sampling), so every expected value in
// the tests is a closed form of the scene parameters.
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include <vita/geometry/image_view.hpp>
#include <vita/geometry/vec3.hpp>

namespace vita::test {

using geometry::vec3;

/// Surface labels of a rendered pixel.
enum class surface : std::uint8_t { sky, ground, ramp, box };

/// World frame: x right, y up, z forward; the camera sits at (0, height, 0), pitched down by
/// `pitch` radians; camera frame x right, y down, z forward (as in OpenCV).
struct camera
{
    std::int64_t rows = 96, cols = 128;
    double f = 100, cx = 63.5, cy = 47.5;
    double height = 1.5, pitch = 0.35;

    /// The same camera at `k` times the resolution (intrinsics scaled with the pixel grid).
    camera scaled(std::int64_t k) const
    {
        camera c = *this;
        c.rows *= k;
        c.cols *= k;
        c.f *= static_cast<double>(k);
        c.cx = (cx + 0.5) * static_cast<double>(k) - 0.5;
        c.cy = (cy + 0.5) * static_cast<double>(k) - 0.5;
        return c;
    }

    vec3 right() const { return {1, 0, 0}; }
    vec3 down() const { return {0, -std::cos(pitch), -std::sin(pitch)}; }
    vec3 forward() const { return {0, -std::sin(pitch), std::cos(pitch)}; }

    /// World direction of the ray through pixel (r, c), scaled so that its camera z is 1.
    vec3 ray(std::int64_t r, std::int64_t c) const
    {
        return ((static_cast<double>(c) - cx) / f) * right() + ((static_cast<double>(r) - cy) / f) * down() +
               forward();
    }
};

/// A plane N·X = e in the camera frame.
struct camera_plane
{
    vec3 normal;
    double offset;

    /// Inverse depth 1/z at pixel (r, c).
    double inverse_depth(const camera& cam, double r, double c) const
    {
        return (normal.x * (c - cam.cx) / cam.f + normal.y * (r - cam.cy) / cam.f + normal.z) / offset;
    }
};

/// The world plane n·X = e seen from `cam`.
inline camera_plane to_camera(const camera& cam, const vec3& n, double e)
{
    const vec3 centre{0, cam.height, 0};
    return {{dot(n, cam.right()), dot(n, cam.down()), dot(n, cam.forward())}, e - dot(n, centre)};
}

/// A ramp rising at `angle` from the ground line z = `start`, across the whole width.
struct ramp
{
    double start = 6, angle = 0.3;
    vec3 normal() const { return {0, std::cos(angle), -std::sin(angle)}; }
    double offset() const { return -start * std::sin(angle); }
};

/// An axis-aligned box standing on the ground.
struct box
{
    double x0 = -0.6, x1 = 0.6, z0 = 4, z1 = 5, height = 0.5;
};

struct scene
{
    camera cam;
    bool has_ramp = false;
    ramp slope{};
    std::vector<box> boxes;
};

/// Depth z (camera frame) and surface label per pixel; sky pixels get NaN.
struct rendering
{
    geometry::image<double> depth;
    geometry::image<surface> label;

    /// 1 where the label is `s`.
    geometry::image<std::uint8_t> mask(surface s) const
    {
        geometry::image<std::uint8_t> m(label.rows, label.cols);
        for (std::size_t i = 0; i < m.values.size(); ++i)
            m.values[i] = label.values[i] == s;
        return m;
    }

    /// Whether (r, c) and its 4 neighbours inside the image all carry label `s`.
    bool interior(std::int64_t r, std::int64_t c, surface s) const
    {
        const std::int64_t dr[] = {0, -1, 1, 0, 0}, dc[] = {0, 0, 0, -1, 1};
        for (int k = 0; k < 5; ++k) {
            const std::int64_t rr = r + dr[k], cc = c + dc[k];
            if (rr >= 0 && rr < label.rows && cc >= 0 && cc < label.cols && label(rr, cc) != s)
                return false;
        }
        return true;
    }
};

inline double slab_entry(const vec3& dir, const vec3& origin, const box& b)
{
    double t0 = 0, t1 = std::numeric_limits<double>::infinity();
    const double lo[3] = {b.x0, 0, b.z0}, hi[3] = {b.x1, b.height, b.z1};
    const double o[3] = {origin.x, origin.y, origin.z}, d[3] = {dir.x, dir.y, dir.z};
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0) {
            if (o[a] < lo[a] || o[a] > hi[a])
                return -1;
            continue;
        }
        double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
        if (ta > tb)
            std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        if (t0 > t1)
            return -1;
    }
    return t0 > 0 ? t0 : -1;
}

inline rendering render(const scene& s)
{
    const camera& cam = s.cam;
    rendering out{geometry::image<double>(cam.rows, cam.cols), geometry::image<surface>(cam.rows, cam.cols)};
    const vec3 origin{0, cam.height, 0};
    for (std::int64_t r = 0; r < cam.rows; ++r)
        for (std::int64_t c = 0; c < cam.cols; ++c) {
            const vec3 dir = cam.ray(r, c);
            double best = std::numeric_limits<double>::infinity();
            surface what = surface::sky;
            if (dir.y < 0) {
                best = -cam.height / dir.y;
                what = surface::ground;
            }
            if (s.has_ramp) {
                const double denom = dot(s.slope.normal(), dir);
                if (denom != 0) {
                    const double t = (s.slope.offset() - dot(s.slope.normal(), origin)) / denom;
                    if (t > 0 && t < best) {
                        best = t;
                        what = surface::ramp;
                    }
                }
            }
            for (const box& b : s.boxes) {
                const double t = slab_entry(dir, origin, b);
                if (t > 0 && t < best) {
                    best = t;
                    what = surface::box;
                }
            }
            out.depth(r, c) = what == surface::sky ? std::numeric_limits<double>::quiet_NaN() : best;
            out.label(r, c) = what;
        }
    return out;
}

/// The rendered depth as the given kind (inverse depth 1/z; NaN stays NaN) in element type T.
template <class T>
geometry::image<T> as_kind(const geometry::image<double>& depth, bool inverse, double scale = 1.0)
{
    geometry::image<T> out(depth.rows, depth.cols);
    for (std::size_t i = 0; i < out.values.size(); ++i)
        out.values[i] = static_cast<T>(scale * (inverse ? 1.0 / depth.values[i] : depth.values[i]));
    return out;
}

}  // namespace vita::test
