// Pseudo-labels on analytic scenes (paper Sec. III-E): each expected value is a closed form of the
// scene, for both depth kinds and both element types.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <vita/geometry/pseudo_labels.hpp>

#include "scene.hpp"
#include "support/errors.hpp"
#include "support/isa.hpp"
#include "support/random.hpp"

using namespace vita::geometry;
using vita::test::surface;

namespace {

constexpr double nan_v = std::numeric_limits<double>::quiet_NaN();

/// Float inputs lose ~7 digits in the inverse depth; double keeps them.
template <class T>
constexpr double zero_tol = std::is_same_v<T, float> ? 2e-5 : 1e-9;

vita::test::scene ground_scene()
{
    return {};
}

vita::test::scene box_scene(double height)
{
    vita::test::scene s;
    s.boxes.push_back({-0.6, 0.6, 4.0, 5.0, height});
    return s;
}

vita::test::scene ramp_scene(double angle)
{
    vita::test::scene s;
    s.has_ramp = true;
    s.slope = {6.0, angle};
    return s;
}

/// Runs `labeler` on the rendered depth given as depth (inverse = false) or as 1/z (inverse = true),
/// with `traversable` as the mask.
template <class T, class Labeler>
pseudo_labels_result<image<T>> run(Labeler labeler, const vita::test::rendering& scene, bool inverse,
                                   const image<std::uint8_t>& traversable, double scale = 1.0)
{
    labeler.input = inverse ? depth_kind::inverse_depth : depth_kind::depth;
    const image<T> input = vita::test::as_kind<T>(scene.depth, inverse, scale);
    return labeler(input.view(), traversable.view());
}

template <class T, class Labeler = paper_pseudo_labeler>
pseudo_labels_result<image<T>> run(const vita::test::rendering& scene, bool inverse, Labeler labeler = {})
{
    return run<T>(labeler, scene, inverse, scene.mask(surface::ground));
}

/// The largest |difference| between the slope or elevation risks of two results of one scene.
template <class T>
double largest_risk_difference(const pseudo_labels_result<image<T>>& a, const pseudo_labels_result<image<T>>& b)
{
    double worst = 0;
    for (std::size_t i = 0; i < a.slope.values.size(); ++i) {
        worst = std::max<double>(worst, std::abs(a.slope.values[i] - b.slope.values[i]));
        worst = std::max<double>(worst, std::abs(a.elevation.values[i] - b.elevation.values[i]));
    }
    return worst;
}

struct stats
{
    double max = 0, sum = 0;
    std::int64_t count = 0;
    double mean() const { return count ? sum / static_cast<double>(count) : 0; }
};

/// Max and mean of `values` over the pixels where `keep(r, c)` holds.
template <class T, class Keep>
stats over(const image<T>& values, Keep keep)
{
    stats s;
    for (std::int64_t r = 0; r < values.rows; ++r)
        for (std::int64_t c = 0; c < values.cols; ++c)
            if (keep(r, c)) {
                const double v = static_cast<double>(values(r, c));
                s.max = std::max(s.max, v);
                s.sum += v;
                ++s.count;
            }
    return s;
}

/// The lower median of the rendered inverse depth over non-sky pixels, computed by sorting.
double sorted_lower_median_inverse_depth(const vita::test::rendering& scene)
{
    std::vector<double> d;
    for (double z : scene.depth.values)
        if (std::isfinite(z) && z > 0)
            d.push_back(1 / z);
    std::sort(d.begin(), d.end());
    return d[(d.size() - 1) / 2];
}

/// A straightforward scalar version of the labeller's steps for a given ground plane (which it
/// orients as the labeller does): one pixel at a time, the stencil's rules as branches, the
/// neighbours looked up by (r, c), the depth quantum estimated by a plain scan (or `declared`).
/// It shares with the library only the formulas of the projection, the slope risk and the
/// elevation risk, each evaluated in the same element type, so the labeller's baseline copy,
/// compiled for the same instruction set as this test, must give exactly its labels.
template <class T, class Projection>
struct reference_labels
{
    image<T> slope, elevation, valid;
    std::vector<T> x, y, z, d;  ///< the points and the normalised inverse depth (0 where invalid)
    double median = 0;
    double quantum = 0;  ///< the depth quantum used
    std::int64_t valid_pixels = 0;

    reference_labels(const image<T>& input, depth_kind kind, const Projection& projection, scale_rule scale,
                     const central_differences& stencil, const ground_plane& fitted, double beta,
                     std::optional<double> declared = std::nullopt)
        : slope(input.rows, input.cols), elevation(input.rows, input.cols), valid(input.rows, input.cols)
    {
        const std::int64_t rows = input.rows, cols = input.cols;
        const auto n = static_cast<std::size_t>(rows * cols);
        // the quantum: the smallest non-zero step between consecutive valid (finite, > 0) values
        const auto usable = [](T v) { return std::isfinite(v) && v > 0; };
        T smallest = std::numeric_limits<T>::infinity();
        for (std::size_t i = 1; i < n; ++i)
            if (usable(input.values[i - 1]) && usable(input.values[i]) && input.values[i] != input.values[i - 1])
                smallest = std::min(smallest, std::abs(input.values[i] - input.values[i - 1]));
        quantum = declared ? *declared : std::isfinite(smallest) ? static_cast<double>(smallest) : 0.0;
        x.assign(n, 0), y.assign(n, 0), z.assign(n, 0), d.assign(n, 0);
        std::vector<T> valid_d;
        for (std::size_t i = 0; i < n; ++i) {
            const T v = input.values[i];
            const T inverse = kind == depth_kind::depth ? T(1) / v : v;
            if (std::isfinite(v) && v > 0 && std::isfinite(inverse)) {
                d[i] = inverse;
                valid_d.push_back(inverse);
            }
        }
        std::sort(valid_d.begin(), valid_d.end());
        median = static_cast<double>(valid_d[(valid_d.size() - 1) / 2]);
        const T k = scale == scale_rule::median ? static_cast<T>(1.0 / median) : T(1);
        const T ratio = static_cast<T>(scale == scale_rule::median ? 1.0 : 1.0 / median);
        const auto point = projection.bind(rows, cols);
        for (std::int64_t r = 0; r < rows; ++r)
            for (std::int64_t c = 0; c < cols; ++c) {
                const auto i = static_cast<std::size_t>(r * cols + c);
                const T di = d[i] * k;
                d[i] = 0;
                if (!(di > 0))
                    continue;
                const vec3 p = point(static_cast<double>(r), static_cast<double>(c), static_cast<double>(di));
                const T pi[] = {static_cast<T>(p.x), static_cast<T>(p.y), static_cast<T>(p.z)};
                if (std::isfinite(pi[0]) && std::isfinite(pi[1]) && std::isfinite(pi[2]))
                    d[i] = di, x[i] = pi[0], y[i] = pi[1], z[i] = pi[2];
            }
        const ground_plane plane = projection.orient(fitted);
        const basic_vec3<T> g = vec3_cast<T>(plane.normal);
        const auto at = [&](std::int64_t r, std::int64_t c) -> std::optional<basic_vec3<T>> {
            const auto i = static_cast<std::size_t>(r * cols + c);
            if (r < 0 || r >= rows || c < 0 || c >= cols || d[i] == 0)
                return std::nullopt;
            return basic_vec3<T>{x[i], y[i], z[i]};
        };
        const T r2 = static_cast<T>(stencil.edge_ratio * stencil.edge_ratio);
        // the noise floor κ·q_d of the inverse depth d' = k·d: (q/k)·d'² for depth, k·q for inverse depth
        const double k_scale = scale == scale_rule::median ? 1.0 / median : 1.0;
        const T floor_quadratic = static_cast<T>(stencil.jump_quanta * (kind == depth_kind::depth ? quantum / k_scale : 0.0));
        const T floor_constant = static_cast<T>(stencil.jump_quanta * (kind == depth_kind::depth ? 0.0 : quantum * k_scale));
        const auto d_at = [&](std::int64_t r, std::int64_t c) { return d[static_cast<std::size_t>(r * cols + c)]; };
        // the tangent at (r, c) along (dr, dc)
        const auto tangent = [&](std::int64_t r, std::int64_t c, std::int64_t dr, std::int64_t dc) -> basic_vec3<T> {
            const basic_vec3<T> p0 = *at(r, c);
            const auto prev = at(r - dr, c - dc), next = at(r + dr, c + dc);
            if (prev && next) {
                const basic_vec3<T> forward = *next - p0, backward = p0 - *prev;
                const T f2 = squared_norm(forward), b2 = squared_norm(backward);
                const T d0 = d_at(r, c);
                const T bend = std::abs((d_at(r + dr, c + dc) - d0) - (d0 - d_at(r - dr, c - dc)));
                const bool bends = bend > (floor_quadratic * d0) * d0 + floor_constant;
                if (stencil.at_edges == occlusion::keep || !bends || (f2 <= r2 * b2 && b2 <= r2 * f2))
                    return forward + backward;  // central
                if (stencil.at_edges == occlusion::invalid)
                    return {};
                return f2 > b2 ? backward : forward;  // the shorter side: the pixel's own surface
            }
            if (stencil.at_border == border::invalid || (!prev && !next))
                return {};
            return next ? *next - p0 : p0 - *prev;
        };
        for (std::int64_t r = 0; r < rows; ++r)
            for (std::int64_t c = 0; c < cols; ++c) {
                const auto p0 = at(r, c);
                if (!p0)
                    continue;
                const auto i = static_cast<std::size_t>(r * cols + c);
                // the elevation needs only the point
                elevation.values[i] = elevation_risk(dot(*p0, g) - static_cast<T>(plane.offset), static_cast<T>(beta));
                const basic_vec3<T> normal = cross(tangent(r, c, 0, 1), tangent(r, c, 1, 0));
                if (!(squared_norm(normal) > 0))
                    continue;
                slope.values[i] = slope_risk(normal, g, d[i] * ratio);
                valid.values[i] = 1;
                ++valid_pixels;
            }
    }
};

/// The plane the fit policy gives over the reference's valid points that `selected` keeps,
/// oriented by `projection`.
template <class T, class Projection, class PlaneFit, class Selected>
ground_plane reference_plane(const reference_labels<T, Projection>& ref, const Projection& projection,
                             const PlaneFit& fit, Selected selected)
{
    std::vector<T> sel(ref.d.size());
    for (std::size_t i = 0; i < sel.size(); ++i)
        sel[i] = ref.d[i] > 0 && selected(i) ? T(1) : T(0);
    const auto plane =
        fit(point_set<T>{ref.x.data(), ref.y.data(), ref.z.data(), sel.data(), static_cast<std::int64_t>(sel.size())});
    REQUIRE(plane);
    return projection.orient(*plane);
}

/// The first pixel where two maps differ by more than `tolerance`, as "(r, c): a vs b", or "".
template <class T>
std::string first_difference(const image<T>& a, const image<T>& b, double tolerance = 0)
{
    std::ostringstream out;
    out.precision(std::numeric_limits<T>::max_digits10);
    for (std::int64_t i = 0; i < a.rows * a.cols; ++i)
        if (!(std::abs(a.values[static_cast<std::size_t>(i)] - b.values[static_cast<std::size_t>(i)]) <= tolerance)) {
            out << "(" << i / a.cols << ", " << i % a.cols << "): " << a.values[static_cast<std::size_t>(i)] << " vs "
                << b.values[static_cast<std::size_t>(i)];
            break;
        }
    return out.str();
}

/// `labels` equal `ref`: the risks to `tolerance`, everything else exactly.
template <class T, class Result, class Projection>
void check_equal(const Result& labels, const reference_labels<T, Projection>& ref, double tolerance)
{
    CHECK(first_difference(labels.slope, ref.slope, tolerance) == "");
    CHECK(first_difference(labels.elevation, ref.elevation, tolerance) == "");
    CHECK(first_difference(labels.valid, ref.valid) == "");
    CHECK(labels.valid_pixels == ref.valid_pixels);
    CHECK(labels.median_inverse_depth == ref.median);
    CHECK(labels.depth_quantum == ref.quantum);
}

/// Ground pixels with a box neighbour across a depth jump (not the crease where the box stands).
auto next_to_box(const vita::test::rendering& scene)
{
    return [&scene](std::int64_t r, std::int64_t c) {
        if (scene.label(r, c) != surface::ground)
            return false;
        const std::int64_t dr[] = {-1, 1, 0, 0}, dc[] = {0, 0, -1, 1};
        for (int k = 0; k < 4; ++k) {
            const std::int64_t rr = r + dr[k], cc = c + dc[k];
            if (rr >= 0 && rr < scene.label.rows && cc >= 0 && cc < scene.label.cols &&
                scene.label(rr, cc) == surface::box && scene.depth(rr, cc) < 0.9 * scene.depth(r, c))
                return true;
        }
        return false;
    };
}

}  // namespace

TEMPLATE_TEST_CASE("flat ground gets zero slope and elevation risk on every ground pixel", "[geometry][pseudo_labels]",
                   float, double)
{
    const auto scene = vita::test::render(ground_scene());
    for (const bool inverse : {false, true}) {
        INFO((inverse ? "inverse depth" : "depth"));
        const auto labels = run<TestType>(scene, inverse);
        const auto ground = [&](auto r, auto c) { return scene.label(r, c) == surface::ground; };
        CHECK(over(labels.slope, ground).max < zero_tol<TestType>);
        CHECK(over(labels.elevation, ground).max < zero_tol<TestType>);
        CHECK(over(labels.valid, ground).count == labels.valid_pixels);  // every ground pixel is labelled
        CHECK(over(labels.valid, [&](auto r, auto c) { return !ground(r, c); }).max == 0);  // sky is invalid
        CHECK(labels.plane.normal.z > 0);  // oriented towards the camera (+d)
    }
}

TEMPLATE_TEST_CASE("a ramp gets the slope risk that the pseudo-3D convention predicts in closed form",
                   "[geometry][pseudo_labels]", float, double)
{
    // The last case is a wall 5 m ahead, 89° steep: its pseudo-3D normal points away from the
    // ground's (n·n_gnd < 0, checked below), so there the absolute value in g_slope matters.
    const struct
    {
        double start, angle;
    } ramps[] = {{6.0, 0.15}, {6.0, 0.3}, {6.0, 0.6}, {5.0, 1.55}};
    for (const auto [start, angle] : ramps) {
        auto s = ramp_scene(angle);
        s.slope.start = start;
        const auto scene = vita::test::render(s);
        const double m = sorted_lower_median_inverse_depth(scene);
        const double step = 1.0 / static_cast<double>(std::max(s.cam.rows, s.cam.cols));
        // d' = N·K⁻¹(u, v, 1)/(e m), so ∂d'/∂u' = N_x/(f e m step): n ∝ (−∂d'/∂u', −∂d'/∂v', 1).
        const auto pseudo_normal = [&](const vita::test::camera_plane& p) {
            const double k = 1.0 / (s.cam.f * p.offset * m * step);
            const vec3 n{-p.normal.x * k, -p.normal.y * k, 1};
            return (1 / norm(n)) * n;
        };
        const auto ground = vita::test::to_camera(s.cam, {0, 1, 0}, 0);
        const auto ramp = vita::test::to_camera(s.cam, s.slope.normal(), s.slope.offset());
        const double signed_cosine = dot(pseudo_normal(ground), pseudo_normal(ramp));
        if (angle > 1.5)
            CHECK(signed_cosine < -0.05);
        const double cosine = std::abs(signed_cosine);
        for (const bool inverse : {false, true}) {
            INFO("start " << start << ", angle " << angle << (inverse ? ", inverse depth" : ", depth"));
            const auto labels = run<TestType>(scene, inverse);
            double worst = 0;
            std::int64_t checked = 0;
            for (std::int64_t r = 0; r < s.cam.rows; ++r)
                for (std::int64_t c = 0; c < s.cam.cols; ++c)
                    if (scene.interior(r, c, surface::ramp)) {
                        const double d = ramp.inverse_depth(s.cam, r, c) / m;
                        const double expected = std::clamp((1 - cosine) * d, 0.0, 1.0);
                        worst = std::max(worst, std::abs(labels.slope(r, c) - expected));
                        ++checked;
                    }
            CHECK(checked > 500);
            CHECK(worst < (std::is_same_v<TestType, float> ? 1e-4 : 1e-9));
            CHECK(over(labels.slope, [&](auto r, auto c) { return scene.interior(r, c, surface::ground); }).max <
                  zero_tol<TestType>);
        }
    }
}

TEMPLATE_TEST_CASE("with intrinsics a ramp of angle θ gets slope risk (1 − cos θ)·D/D̃", "[geometry][pseudo_labels][pinhole]",
                   float, double)
{
    const double angle = 0.4;
    const auto s = ramp_scene(angle);
    const auto scene = vita::test::render(s);
    const double m = sorted_lower_median_inverse_depth(scene);
    metric_pseudo_labeler labeler;
    labeler.projection = {s.cam.f, s.cam.f, s.cam.cx, s.cam.cy};
    for (const bool inverse : {false, true}) {
        INFO((inverse ? "inverse depth" : "depth"));
        const auto labels = run<TestType>(labeler, scene, inverse, scene.mask(surface::ground));
        double worst = 0;
        for (std::int64_t r = 0; r < s.cam.rows; ++r)
            for (std::int64_t c = 0; c < s.cam.cols; ++c)
                if (scene.interior(r, c, surface::ramp)) {
                    const double expected = std::min(1.0, (1 - std::cos(angle)) / scene.depth(r, c) / m);
                    worst = std::max(worst, std::abs(labels.slope(r, c) - expected));
                }
        CHECK(worst < (std::is_same_v<TestType, float> ? 1e-4 : 1e-9));
    }
}

TEMPLATE_TEST_CASE("a box gets elevation risk on the box only, rising with its height", "[geometry][pseudo_labels]",
                   float, double)
{
    for (const bool inverse : {false, true}) {
        INFO((inverse ? "inverse depth" : "depth"));
        double previous = 0;
        for (const double height : {0.2, 0.5, 1.0}) {
            INFO("box height " << height);
            const auto scene = vita::test::render(box_scene(height));
            const auto labels = run<TestType>(scene, inverse);
            const auto on_box = over(labels.elevation, [&](auto r, auto c) { return scene.label(r, c) == surface::box; });
            CHECK(over(labels.elevation, [&](auto r, auto c) { return scene.label(r, c) == surface::ground; }).max <
                  zero_tol<TestType>);
            CHECK(on_box.count > 100);
            CHECK(on_box.mean() > previous + 0.02);
            previous = on_box.mean();
        }
    }
}

TEMPLATE_TEST_CASE("with intrinsics and metric depth the elevation risk of a box top is 1 − exp(−β·height)",
                   "[geometry][pseudo_labels][pinhole]", float, double)
{
    const double height = 0.5;
    auto s = box_scene(height);
    s.cam.height = 2.5;  // look down on the box top
    const auto scene = vita::test::render(s);
    metric_pseudo_labeler labeler;
    labeler.projection = {s.cam.f, s.cam.f, s.cam.cx, s.cam.cy};
    labeler.scale = scale_rule::none;
    const auto labels = run<TestType>(labeler, scene, false, scene.mask(surface::ground));
    const double expected = 1 - std::exp(-3.0 * height);
    std::int64_t top = 0;
    for (std::int64_t r = 0; r < s.cam.rows; ++r)
        for (std::int64_t c = 0; c < s.cam.cols; ++c)
            if (scene.label(r, c) == surface::box) {
                // the top face: the back-projected point lies at world height `height`
                const vec3 x = scene.depth(r, c) * s.cam.ray(r, c);
                if (std::abs(s.cam.height + x.y - height) < 1e-9) {
                    CHECK(labels.elevation(r, c) == Approx(expected).margin(zero_tol<TestType> * 10));
                    ++top;
                }
            }
    CHECK(top > 20);
    CHECK(labels.plane.offset == Approx(-s.cam.height).epsilon(1e-6));  // the camera is 2.5 m above the plane
}

TEMPLATE_TEST_CASE("ground next to an obstacle gets no slope spike with one-sided differences at occlusion edges",
                   "[geometry][pseudo_labels][normals]", float, double)
{
    const auto scene = vita::test::render(box_scene(0.8));
    const auto next_to_box_pixel = next_to_box(scene);
    const bool inverse = GENERATE(false, true);
    INFO((inverse ? "inverse depth" : "depth"));
    paper_pseudo_labeler labeler;
    const auto one_sided = run<TestType>(scene, inverse, labeler);
    CHECK(over(one_sided.slope, next_to_box_pixel).count > 20);
    CHECK(over(one_sided.slope, next_to_box_pixel).max < zero_tol<TestType>);

    labeler.stencil.at_edges = occlusion::keep;  // the paper's literal central differences
    const auto central = run<TestType>(scene, inverse, labeler);
    CHECK(over(central.slope, next_to_box_pixel).max > 0.5);

    labeler.stencil.at_edges = occlusion::invalid;
    const auto excluded = run<TestType>(scene, inverse, labeler);
    CHECK(excluded.valid_pixels < one_sided.valid_pixels);
    CHECK(over(excluded.slope, next_to_box_pixel).max < zero_tol<TestType>);
}

namespace {

/// A low camera (0.3 m up, pitched down 0.6 rad, f = 500 px at 512 × 384) over a floor with a box
/// (0.6 m wide, 0.3 m deep, 0.1 m high, 0.5 m ahead) before a wall 1.5 m ahead. Near the camera
/// the floor's depth changes by less than a millimetre per pixel row while the median is the
/// wall's, so on a millimetre grid the near floor is a staircase of steps longer than the lateral
/// pixel step: the ratio test alone takes most of it for depth jumps.
vita::test::scene near_floor_scene()
{
    vita::test::scene s;
    s.cam = s.cam.scaled(4);
    s.cam.f = 500;
    s.cam.height = 0.3;
    s.cam.pitch = 0.6;
    s.boxes.push_back({-0.3, 0.3, 0.5, 0.8, 0.1});
    s.has_ramp = true;
    s.slope = {1.5, 1.55};  // the wall
    return s;
}

/// The rendered depth as the given kind in T, rounded to multiples of `quantum` (in that kind's unit).
template <class T>
image<T> quantised(const image<double>& depth, bool inverse, double quantum)
{
    image<T> out(depth.rows, depth.cols);
    for (std::size_t i = 0; i < out.values.size(); ++i)
        out.values[i] = static_cast<T>(std::round((inverse ? 1 / depth.values[i] : depth.values[i]) / quantum) * quantum);
    return out;
}

}  // namespace

TEMPLATE_TEST_CASE("quantised depth keeps the floor's slope risk low and still finds the occlusion edges",
                   "[geometry][pseudo_labels][normals][quantised]", float, double)
{
    using T = TestType;
    const auto s = near_floor_scene();
    const auto scene = vita::test::render(s);
    const auto mask = scene.mask(surface::ground);
    const auto edge = next_to_box(scene);
    const auto floor = [&](std::int64_t r, std::int64_t c) { return scene.label(r, c) == surface::ground && !edge(r, c); };
    const auto vertical = [&](std::int64_t r, std::int64_t c) {  // the box's front and side faces
        const vec3 x = scene.depth(r, c) * s.cam.ray(r, c);
        return scene.label(r, c) == surface::box && std::abs(s.cam.height + x.y - s.boxes[0].height) > 1e-6;
    };
    // metric depth on a millimetre grid, or inverse depth on a grid of 0.008 per metre (a disparity step)
    const bool inverse = GENERATE(false, true);
    const double quantum = inverse ? 0.008 : 0.001;
    INFO((inverse ? "inverse depth" : "depth") << " on a grid of " << quantum);
    paper_pseudo_labeler labeler{inverse ? depth_kind::inverse_depth : depth_kind::depth};
    const image<T> exact = vita::test::as_kind<T>(scene.depth, inverse), stepped = quantised<T>(scene.depth, inverse, quantum);
    const auto smooth = labeler(exact.view(), mask.view());
    const auto labels = labeler(stepped.view(), mask.view());
    CHECK(labels.depth_quantum == Approx(quantum).epsilon(1e-4));  // the estimate finds the grid

    const double floor_exact = over(smooth.slope, floor).mean();
    const double floor_stepped = over(labels.slope, floor).mean();
    CHECK(over(labels.slope, floor).count > 50000);
    CHECK(floor_stepped < floor_exact + 0.02);  // near the unquantised scene's floor
    CHECK(over(labels.slope, vertical).count > 10000);
    CHECK(over(labels.slope, vertical).mean() > 0.5);  // the box's faces stay steep
    const auto across = over(labels.slope, edge);
    CHECK(across.count > 300);

    paper_pseudo_labeler ratio_alone = labeler;  // the former default: every staircase step is a jump
    ratio_alone.stencil.jump_quanta = 0;
    const double floor_ratio_alone = over(ratio_alone(stepped.view(), mask.view()).slope, floor).mean();
    CHECK(floor_ratio_alone > 0.05);
    CHECK(floor_ratio_alone > 5 * floor_stepped);

    paper_pseudo_labeler keep = labeler;  // the real edges are still found: no spikes next to the box
    keep.stencil.at_edges = occlusion::keep;
    CHECK(across.mean() < 0.3 * over(keep(stepped.view(), mask.view()).slope, edge).mean());

    labeler.depth_quantum = quantum;  // declared instead of estimated: the same labels to rounding
    const auto declared = labeler(stepped.view(), mask.view());
    CHECK(declared.depth_quantum == quantum);
    CHECK(over(declared.slope, floor).mean() == Approx(floor_stepped).margin(1e-4));
}

TEMPLATE_TEST_CASE("a pixel without a valid neighbour on one axis keeps its elevation risk, not its slope risk",
                   "[geometry][pseudo_labels][invalid]", float, double)
{
    auto scene = vita::test::render(box_scene(0.5));
    const bool inverse = GENERATE(false, true);
    INFO((inverse ? "inverse depth" : "depth"));
    const auto full = run<TestType>(scene, inverse);
    // a box pixel whose row has box pixels on both sides, well above the ground
    std::int64_t r = 0, c = 0;
    for (std::int64_t i = 0; i < scene.depth.rows * scene.depth.cols && !r; ++i)
        if (scene.interior(i / scene.depth.cols, i % scene.depth.cols, surface::box) &&
            full.elevation.values[static_cast<std::size_t>(i)] > 0.2)
            r = i / scene.depth.cols, c = i % scene.depth.cols;
    REQUIRE(r > 0);
    scene.depth(r - 1, c) = scene.depth(r + 1, c) = nan_v;  // no vertical neighbour
    const auto labels = run<TestType>(scene, inverse);
    CHECK(labels.valid(r, c) == 0);
    CHECK(labels.slope(r, c) == 0);
    CHECK(labels.elevation(r, c) == Approx(full.elevation(r, c)).epsilon(0.02));  // its own point's height
    CHECK(labels.elevation(r - 1, c) == 0);                                       // invalid depth: nothing
    CHECK(labels.valid(r, c + 1) == 1);
}

TEMPLATE_TEST_CASE("invalid depth is reported invalid and poisons no neighbour, median or plane",
                   "[geometry][pseudo_labels][invalid]", float, double)
{
    auto scene = vita::test::render(ground_scene());
    const std::int64_t cols = scene.depth.cols;
    const double holes[] = {nan_v, 0.0, -1.0, std::numeric_limits<double>::infinity()};
    std::vector<std::int64_t> hole_pixels;
    for (std::int64_t k = 0; k < 40; ++k) {
        const std::int64_t i = (60 + (k % 8) * 3) * cols + 10 + k * 2;  // scattered holes and runs
        scene.depth.values[static_cast<std::size_t>(i)] = holes[k % 4];
        scene.depth.values[static_cast<std::size_t>(i + 1)] = holes[(k + 1) % 4];
        hole_pixels.push_back(i);
        hole_pixels.push_back(i + 1);
    }
    // The label still says "ground": a hole must also be kept out of the plane fit.
    for (const bool inverse : {false, true}) {
        INFO((inverse ? "inverse depth" : "depth"));
        const auto labels = run<TestType>(scene, inverse);
        for (auto i : hole_pixels) {
            CHECK(labels.valid.values[static_cast<std::size_t>(i)] == 0);
            CHECK(labels.slope.values[static_cast<std::size_t>(i)] == 0);
        }
        const auto ground = [&](auto r, auto c) { return labels.valid(r, c) == 1; };
        CHECK(over(labels.slope, ground).max < zero_tol<TestType>);
        CHECK(over(labels.elevation, ground).max < zero_tol<TestType>);
        CHECK(labels.median_inverse_depth == Approx(sorted_lower_median_inverse_depth(scene)).epsilon(1e-6));
        for (double v : labels.slope.values)
            CHECK(std::isfinite(v));
    }
}

TEMPLATE_TEST_CASE("additive noise leaves flat ground near zero risk and the box clearly elevated",
                   "[geometry][pseudo_labels][noise]", float, double)
{
    const auto clean = vita::test::render(box_scene(0.5));
    for (const bool inverse : {false, true}) {
        INFO((inverse ? "inverse depth" : "depth"));
        auto noisy = clean;
        auto rng = vita::test::rng(inverse ? 11 : 12);
        std::normal_distribution<double> noise(0.0, 1e-3);  // 0.1% of the value, in the kind given
        for (auto& z : noisy.depth.values)
            z = inverse ? 1 / (1 / z * (1 + noise(rng))) : z * (1 + noise(rng));
        const auto labels = run<TestType>(noisy, inverse);
        const auto ground = over(labels.elevation, [&](auto r, auto c) { return clean.label(r, c) == surface::ground; });
        const auto box = over(labels.elevation, [&](auto r, auto c) { return clean.label(r, c) == surface::box; });
        CHECK(ground.mean() < 0.01);
        CHECK(box.mean() > 0.1);
        CHECK(over(labels.slope, [&](auto r, auto c) { return clean.label(r, c) == surface::ground; }).mean() < 0.05);
    }
}

TEMPLATE_TEST_CASE("rescaling the input does not change the output", "[geometry][pseudo_labels][scale]", float, double)
{
    auto s = box_scene(0.5);
    s.has_ramp = true;
    const auto scene = vita::test::render(s);
    const auto mask = scene.mask(surface::ground);
    for (const bool inverse : {false, true}) {
        INFO((inverse ? "inverse depth" : "depth"));
        const auto reference = run<TestType>(paper_pseudo_labeler{}, scene, inverse, mask);
        for (const double k : {0.01, 7.3, 1000.0}) {
            INFO("scale " << k);
            const auto scaled = run<TestType>(paper_pseudo_labeler{}, scene, inverse, mask, k);
            CHECK(largest_risk_difference(scaled, reference) < (std::is_same_v<TestType, float> ? 1e-4 : 1e-9));
            CHECK(scaled.valid.values == reference.valid.values);
        }
    }
}

namespace {

template <class T>
void check_same_plane(const ground_plane& a, const ground_plane& b)
{
    CHECK(a.normal.x == b.normal.x);
    CHECK(a.normal.y == b.normal.y);
    CHECK(a.normal.z == b.normal.z);
    CHECK(a.offset == b.offset);
    CHECK(a.support == b.support);
}

/// Runs `labeler` on `input` for both depth kinds, every stencil rule, both scale rules and every
/// instruction-set copy, and checks the labels against `reference_labels`; `plane(ref, labels)` is
/// the ground plane the reference uses (it may also check the labeller's). The baseline copy must
/// agree exactly; the AVX2 and AVX-512 copies to the rounding of the multiply-adds that GCC
/// contracts into FMA there (as in "every instruction-set copy of the per-pixel loops ...").
template <class T, class Labeler, class Plane>
void check_against_reference(Labeler labeler, const image<T>& input, const image<std::uint8_t>& mask, Plane plane)
{
    for (const auto kind : {depth_kind::depth, depth_kind::inverse_depth})
        for (const auto at_border : {border::one_sided, border::invalid})
            for (const auto at_edges : {occlusion::keep, occlusion::one_sided, occlusion::invalid})
                for (const auto scale : {scale_rule::median, scale_rule::none})
                    for (const auto level : vita::test::isa_copies("the pseudo-label pass against its reference")) {
                        const vita::isa::scoped_limit limit{level};
                        vita::test::ran("the pseudo-label pass against its reference");
                        labeler.input = kind;
                        labeler.stencil = {at_border, at_edges, at_edges == occlusion::keep ? 2.0 : 1.3};
                        labeler.scale = scale;
                        labeler.beta = scale == scale_rule::median ? 3.0 : 1.7;
                        INFO(to_string(kind) << ", border " << int(at_border) << ", edges " << int(at_edges) << ", scale "
                                             << int(scale) << ", " << vita::isa::to_string(vita::isa::active()));
                        const auto labels = labeler(input.view(), mask.view());
                        // the reference's points do not depend on the plane: build it once to get them
                        const reference_labels<T, decltype(labeler.projection)> points(
                            input, kind, labeler.projection, scale, labeler.stencil, labels.plane, labeler.beta,
                            labeler.depth_quantum);
                        const ground_plane ground = plane(points, labels);
                        check_same_plane<T>(labels.plane, ground);
                        const double tolerance = level == vita::isa::level::baseline ? 0.0
                                                 : std::is_same_v<T, float>         ? 1e-5
                                                                                    : 1e-12;
                        check_equal(labels,
                                    reference_labels<T, decltype(labeler.projection)>(
                                        input, kind, labeler.projection, scale, labeler.stencil, ground, labeler.beta,
                                        labeler.depth_quantum),
                                    tolerance);
                    }
}

}  // namespace

TEMPLATE_TEST_CASE("the labels equal a scalar reference of the steps on a scene with holes, with the fitted plane",
                   "[geometry][pseudo_labels][reference]", float, double)
{
    using T = TestType;
    vita::test::scene s;
    s.has_ramp = true;
    s.boxes.push_back({});
    auto scene = vita::test::render(s);
    const std::int64_t rows = scene.depth.rows, cols = scene.depth.cols;
    const double holes[] = {nan_v, 0.0, -1.0, std::numeric_limits<double>::infinity()};
    for (std::int64_t k = 0; k < 24; ++k)  // scattered, and on the border columns and rows
        scene.depth(40 + 2 * k, (k * 37) % cols) = holes[k % 4];
    scene.depth(50, 0) = scene.depth(51, cols - 1) = scene.depth(rows - 1, 5) = scene.depth(rows - 1, cols - 1) = 0;
    const image<T> depth = vita::test::as_kind<T>(scene.depth, false);
    const auto ground = scene.mask(surface::ground);
    SECTION("pseudo-3D points in unit and pixel coordinates, least squares")
    {
        for (const auto uv : {coordinates::unit, coordinates::pixel}) {
            paper_pseudo_labeler labeler;
            labeler.projection.uv = uv;
            check_against_reference<T>(labeler, depth, ground, [&](const auto& ref, const auto&) {
                return reference_plane(ref, labeler.projection, least_squares{},
                                       [&](std::size_t i) { return ground.values[i] != 0; });
            });
        }
    }
    SECTION("a declared depth quantum large enough to hide some edges")
    {
        paper_pseudo_labeler labeler;
        labeler.depth_quantum = 0.05;
        check_against_reference<T>(labeler, depth, ground, [&](const auto& ref, const auto&) {
            return reference_plane(ref, labeler.projection, least_squares{},
                                   [&](std::size_t i) { return ground.values[i] != 0; });
        });
    }
    SECTION("pinhole points, least squares")
    {
        metric_pseudo_labeler labeler;
        labeler.projection = {s.cam.f, s.cam.f, s.cam.cx, s.cam.cy};
        check_against_reference<T>(labeler, depth, ground, [&](const auto& ref, const auto&) {
            return reference_plane(ref, labeler.projection, least_squares{},
                                   [&](std::size_t i) { return ground.values[i] != 0; });
        });
    }
    SECTION("an empty mask and the fallback region")
    {
        paper_pseudo_labeler labeler;
        labeler.fallback = prior_region{0.3, 0.6};
        const image<std::uint8_t> empty(rows, cols, 0);
        check_against_reference<T>(labeler, depth, empty, [&](const auto& ref, const auto& labels) {
            CHECK(labels.used_fallback);
            return reference_plane(ref, labeler.projection, least_squares{}, [&](std::size_t i) {
                const auto r = static_cast<std::int64_t>(i) / cols, c = static_cast<std::int64_t>(i) % cols;
                return labeler.fallback->contains(r, c, rows, cols);
            });
        });
    }
}

TEMPLATE_TEST_CASE("the labels equal a scalar reference of the steps on images of 1 to 40 rows and columns",
                   "[geometry][pseudo_labels][reference]", float, double)
{
    using T = TestType;
    const ground_plane tilted{(1 / std::sqrt(1.05)) * vec3{0.1, -0.2, 1}, 0.7, 0};
    const std::pair<std::int64_t, std::int64_t> sizes[] = {{1, 1}, {1, 4}, {4, 1}, {2, 2},  {2, 5},
                                                           {5, 2}, {3, 3}, {5, 7}, {3, 40}, {40, 3}};
    unsigned salt = 0;
    for (const auto& [rows, cols] : sizes) {
        INFO(rows << " x " << cols);
        image<T> depth(rows, cols);
        depth.values = vita::test::uniform<T>(static_cast<std::size_t>(rows * cols), 0.5, 2.0, ++salt);
        if (rows * cols > 4)
            depth(rows / 2, cols / 2) = 0;  // a hole
        const image<std::uint8_t> mask(rows, cols, 1);
        const auto given = [&](const auto&, const auto&) { return tilted; };
        pseudo_labeler<pseudo_3d, fixed_plane> pseudo;
        pseudo.plane_fit.plane = tilted;
        check_against_reference<T>(pseudo, depth, mask, given);
        pseudo_labeler<pinhole, fixed_plane> metric;
        metric.projection = {10, 12, 1.5, 2.5};
        metric.plane_fit.plane = tilted;
        check_against_reference<T>(metric, depth, mask, [&](const auto&, const auto&) { return metric.projection.orient(tilted); });
    }
}

TEMPLATE_TEST_CASE("every instruction-set copy of the per-pixel loops gives the same labels",
                   "[geometry][pseudo_labels][isa]", float, double)
{
    auto s = box_scene(0.5);
    s.has_ramp = true;
    const auto scene = vita::test::render(s);
    const auto mask = scene.mask(surface::ground);
    for (const bool inverse : {false, true}) {
        const auto reference = [&] {
            const vita::isa::scoped_limit baseline{vita::isa::level::baseline};
            return run<TestType>(paper_pseudo_labeler{}, scene, inverse, mask);
        }();
        for (const auto level : vita::test::isa_copies("the pseudo-label pass on the ramp")) {
            if (level == vita::isa::level::baseline)
                continue;  // the reference
            const vita::isa::scoped_limit limit{level};
            vita::test::ran("the pseudo-label pass on the ramp");
            INFO((inverse ? "inverse depth, " : "depth, ") << vita::isa::to_string(vita::isa::active()));
            const auto labels = run<TestType>(paper_pseudo_labeler{}, scene, inverse, mask);
            // the copies differ only where a compiler contracts a multiply-add into one FMA
            CHECK(largest_risk_difference(labels, reference) < (std::is_same_v<TestType, float> ? 1e-5 : 1e-12));
            CHECK(labels.valid.values == reference.valid.values);
            CHECK(labels.valid_pixels == reference.valid_pixels);
            CHECK(labels.median_inverse_depth == reference.median_inverse_depth);
            CHECK(std::abs(dot(labels.plane.normal, reference.plane.normal)) == Approx(1).epsilon(1e-12));
        }
    }
}

TEST_CASE("slope risk is resolution-independent in unit coordinates and vanishes in pixel coordinates",
          "[geometry][pseudo_labels][coordinates]")
{
    const auto low = ramp_scene(0.3);
    auto high = low;
    high.cam = low.cam.scaled(2);
    const auto low_scene = vita::test::render(low), high_scene = vita::test::render(high);
    const auto mean_ramp_slope = [](const vita::test::rendering& scene, coordinates uv) {
        paper_pseudo_labeler labeler;
        labeler.projection.uv = uv;
        const auto labels = run<double>(scene, false, labeler);
        return over(labels.slope, [&](auto r, auto c) { return scene.interior(r, c, surface::ramp); }).mean();
    };
    const double unit_low = mean_ramp_slope(low_scene, coordinates::unit);
    const double unit_high = mean_ramp_slope(high_scene, coordinates::unit);
    CHECK(unit_low > 0.02);
    CHECK(unit_high == Approx(unit_low).epsilon(0.02));
    const double pixel_low = mean_ramp_slope(low_scene, coordinates::pixel);
    const double pixel_high = mean_ramp_slope(high_scene, coordinates::pixel);
    CHECK(pixel_low < 0.01 * unit_low);
    CHECK(pixel_low / pixel_high == Approx(4).epsilon(0.1));  // shrinks with resolution²
}

TEST_CASE("fitting the plane in depth space gives flat ground false elevation; inverse depth does not",
          "[geometry][pseudo_labels][depth_kind]")
{
    const auto scene = vita::test::render(ground_scene());
    const auto ground = [&](auto r, auto c) { return scene.label(r, c) == surface::ground; };
    paper_pseudo_labeler labeler;
    labeler.input = depth_kind::inverse_depth;  // z read as if it were D of (u, v, D): the depth-space fit
    const auto depth_space = labeler(scene.depth.view(), scene.mask(surface::ground).view());
    CHECK(over(depth_space.elevation, ground).max > 0.3);
    CHECK(over(depth_space.elevation, ground).mean() > 0.02);
    labeler.input = depth_kind::depth;  // converted to 1/z: flat ground is an exact plane
    const auto inverse_space = labeler(scene.depth.view(), scene.mask(surface::ground).view());
    CHECK(over(inverse_space.elevation, ground).max < 1e-9);
}

TEST_CASE("an affine change of the inverse depth keeps flat ground flat", "[geometry][pseudo_labels][depth_kind]")
{
    vita::test::scene s;
    s.cam.pitch = 0.9;  // horizon above the image: no sky, so every pixel gets a + b/z with b > 0
    const auto scene = vita::test::render(s);
    image<double> affine(scene.depth.rows, scene.depth.cols);
    for (std::size_t i = 0; i < affine.values.size(); ++i)
        affine.values[i] = 2.0 / scene.depth.values[i] + 0.3;
    const auto labels = paper_pseudo_labeler{}(affine.view(), scene.mask(surface::ground).view());
    CHECK(labels.valid_pixels == static_cast<std::int64_t>(affine.values.size()));
    CHECK(*std::max_element(labels.slope.values.begin(), labels.slope.values.end()) < 1e-9);
    CHECK(*std::max_element(labels.elevation.values.begin(), labels.elevation.values.end()) < 1e-9);
}

TEST_CASE("the robust plane fit ignores obstacle pixels mislabelled as traversable", "[geometry][pseudo_labels][irls]")
{
    const auto scene = vita::test::render(box_scene(1.0));
    auto mislabelled = scene.mask(surface::ground);
    for (std::size_t i = 0; i < mislabelled.values.size(); ++i)
        mislabelled.values[i] |= scene.label.values[i] == surface::box;
    const auto truth = run<double>(paper_pseudo_labeler{}, scene, false, scene.mask(surface::ground));
    const auto lsq = run<double>(paper_pseudo_labeler{}, scene, false, mislabelled);
    const auto robust = run<double>(robust_pseudo_labeler{}, scene, false, mislabelled);
    CHECK(norm(lsq.plane.normal - truth.plane.normal) > 1e-3);
    CHECK(norm(robust.plane.normal - truth.plane.normal) < 1e-6);
    CHECK(robust.plane.offset == Approx(truth.plane.offset).epsilon(1e-6));
}

TEST_CASE("an empty or degenerate traversable mask is an error unless a fallback region is set",
          "[geometry][pseudo_labels][errors]")
{
    const auto scene = vita::test::render(ground_scene());
    image<std::uint8_t> empty(scene.depth.rows, scene.depth.cols, 0);
    paper_pseudo_labeler labeler{depth_kind::depth};
    CHECK_THROWS_MATCHES(labeler(scene.depth.view(), empty.view()), vita::argument_error,
                         Catch::Matchers::Message("vita: argument 'traversable' marks 0 pixels of valid depth, which do "
                                                  "not determine a ground plane (fewer than 3, or all on one line); "
                                                  "mark more ground or set a fallback prior_region"));
    image<std::uint8_t> one_row(scene.depth.rows, scene.depth.cols, 0);
    for (std::int64_t c = 0; c < one_row.cols; ++c)
        one_row(80, c) = 1;  // one image row of flat ground: collinear points
    CHECK_THROWS_AS(labeler(scene.depth.view(), one_row.view()), vita::argument_error);
    // the causes, for a batch tool that skips such images: no ground at all, or ground that gives no plane
    CHECK(vita::test::throws_exactly<vita::empty_traversable_error>([&] { labeler(scene.depth.view(), empty.view()); }));
    CHECK(vita::test::throws_exactly<vita::degenerate_ground_plane_error>(
        [&] { labeler(scene.depth.view(), one_row.view()); }));
    CHECK_THROWS_AS(labeler(scene.depth.view(), empty.view()), vita::degenerate_ground_plane_error);

    labeler.fallback = prior_region{};
    const auto labels = labeler(scene.depth.view(), empty.view());
    CHECK(labels.used_fallback);
    CHECK(*std::max_element(labels.elevation.values.begin(), labels.elevation.values.end()) < 1e-9);
    CHECK_FALSE(labeler(scene.depth.view(), scene.mask(surface::ground).view()).used_fallback);
    // valid depth on row 80 of 96 only: a fallback region below it is as empty as the mask, one
    // that holds it gives collinear points
    image<double> row_80(scene.depth.rows, scene.depth.cols, nan_v);
    for (std::int64_t c = 0; c < row_80.cols; ++c)
        row_80(80, c) = scene.depth(80, c);
    paper_pseudo_labeler low{depth_kind::depth};
    low.fallback = prior_region{0.1, 0.5};
    CHECK(vita::test::throws_exactly<vita::empty_traversable_error>([&] { low(row_80.view(), empty.view()); }));
    low.fallback = prior_region{0.25, 0.5};
    CHECK(vita::test::throws_exactly<vita::degenerate_ground_plane_error>([&] { low(row_80.view(), empty.view()); }));

    labeler.fallback = prior_region{0.0, 0.5};
    CHECK_THROWS_WITH(labeler(scene.depth.view(), empty.view()),
                      Catch::Matchers::Contains("argument 'prior_region.height' must lie in (0, 1]"));
}

TEST_CASE("bad depth, shapes and parameters are rejected with the argument named", "[geometry][pseudo_labels][errors]")
{
    image<double> invalid(4, 5, nan_v);
    invalid(1, 1) = -2;
    invalid(2, 2) = 0;
    const image<std::uint8_t> mask(4, 5, 1);
    CHECK_THROWS_MATCHES(paper_pseudo_labeler{}(invalid.view(), mask.view()), vita::argument_error,
                         Catch::Matchers::Message("vita: argument 'depth' has no valid pixel: all 20 values are 0, "
                                                  "negative, NaN or infinite (read as inverse_depth)"));
    CHECK(vita::test::throws_exactly<vita::no_valid_depth_error>(
        [&] { paper_pseudo_labeler{}(invalid.view(), mask.view()); }));
    const image<double> depth(4, 5, 1.0);
    const image<std::uint8_t> wrong(5, 4, 1);
    CHECK_THROWS_MATCHES(paper_pseudo_labeler{}(depth.view(), wrong.view()), vita::shape_error,
                         Catch::Matchers::Message("vita: argument 'traversable' has shape (5, 4) but expected (4, 5) "
                                                  "(the shape of 'depth')"));
    CHECK(vita::test::throws_exactly<vita::shape_mismatch_error>(
        [&] { paper_pseudo_labeler{}(depth.view(), wrong.view()); }));
    const image<double> none(0, 5);
    CHECK(vita::test::throws_exactly<vita::shape_error>(
        [&] { paper_pseudo_labeler{}(none.view(), image<std::uint8_t>(0, 5).view()); }));
    CHECK_THROWS_AS(paper_pseudo_labeler{}(none.view(), image<std::uint8_t>(0, 5).view()), vita::shape_error);

    paper_pseudo_labeler bad_beta;
    bad_beta.beta = 0;
    CHECK_THROWS_WITH(bad_beta(depth.view(), mask.view()), Catch::Matchers::Contains("argument 'beta'"));
    paper_pseudo_labeler bad_quantum;
    bad_quantum.depth_quantum = -0.001;
    CHECK_THROWS_WITH(bad_quantum(depth.view(), mask.view()),
                      Catch::Matchers::Contains("argument 'depth_quantum' must be finite and >= 0"));
    bad_quantum.depth_quantum = std::nullopt;
    bad_quantum.stencil.jump_quanta = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_WITH(bad_quantum(depth.view(), mask.view()), Catch::Matchers::Contains("argument 'jump_quanta'"));
    metric_pseudo_labeler no_intrinsics;
    CHECK_THROWS_WITH(no_intrinsics(depth.view(), mask.view()), Catch::Matchers::Contains("argument 'fx'"));
}
