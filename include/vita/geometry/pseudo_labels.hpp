#pragma once
/// @file
/// Geometric pseudo-labels (paper Sec. III-E, "Geometric Pseudo-label Generation"): slope risk,
/// elevation risk and a validity mask from a depth map and a traversable mask.
///
/// Steps, for an (H, W) depth map and an (H, W) traversable mask:
///  1. inverse depth d = 1/z (or the input itself for `depth_kind::inverse_depth`); pixels with
///     0, negative, NaN or infinite values are invalid and take part in nothing below;
///  2. scale: \f$\tilde D\f$ = lower median of d over valid pixels; with `scale_rule::median`
///     (default) d' = d / D̃, which fixes the unknown scale of relative maps so that h and β mean
///     the same in every image, and makes the output invariant to rescaling the input;
///  3. points \f$\mathbf x_{uv}\f$ by the `Projection` policy (`pseudo_3d` (u', v', d') by default);
///  4. ground plane \f$(\mathbf n_{\text{gnd}}, b)\f$ by the `PlaneFit` policy over valid pixels
///     that the mask marks traversable (value > 0.5), oriented so that the camera side is "above";
///  5. per pixel: the normal by `central_differences` (its occlusion-edge test with a noise floor
///     of `jump_quanta` quanta of the depth, `depth_quantum`), then
///     \f[ g^{\text{slope}} = \operatorname{clamp}\big((1 - |\mathbf n\cdot\mathbf n_{\text{gnd}}|)\,d/\tilde D,\,0,\,1\big),\qquad
///         g^{\text{elev}} = 1 - e^{-\beta\,(\mathbf x\cdot\mathbf n_{\text{gnd}} - b)^+}. \f]
///
/// All outputs are 0 where the depth is invalid. Where the depth is valid but the stencil gives no
/// normal (no valid neighbour along an axis, or a rule that reports the pixel invalid) the slope
/// risk and `valid` are 0 and the elevation risk is kept: it needs only the pixel's own point.
/// `valid` thus marks the pixels where both labels are defined. An invalid pixel never enters a
/// neighbour's normal (the stencil goes one-sided around it), the median or the plane fit.
///
/// Errors: `vita::shape_error` for a depth map that is not (H, W) with H, W > 0, and its
/// `shape_mismatch_error` for a mask of another shape; `vita::argument_error` for out-of-range
/// parameters, and its causes `no_valid_depth_error` when no pixel has valid depth,
/// `degenerate_ground_plane_error` when the traversable valid pixels do not determine a plane
/// (fewer than 3, or collinear) and no `fallback` region does, `empty_traversable_error` (a
/// degenerate ground plane) when there are none at all.
///
/// @code
/// vita::geometry::pseudo_labeler<> labeler{vita::geometry::depth_kind::depth};
/// auto labels = labeler(depth, traversable);   // labels.slope, labels.elevation, labels.valid: (H, W)
/// @endcode
/// Citation: the ViTA paper (this repository's shared/paper/ViTA.tex), Sec. III-E.

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <vita/backend/backend.hpp>
#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/core/isa.hpp>
#include <vita/core/memory.hpp>
#include <vita/core/shape.hpp>
#include <vita/geometry/backproject.hpp>
#include <vita/geometry/branchless.hpp>
#include <vita/geometry/depth_kind.hpp>
#include <vita/geometry/elevation.hpp>
#include <vita/geometry/image_view.hpp>
#include <vita/geometry/median.hpp>
#include <vita/geometry/normals.hpp>
#include <vita/geometry/plane_fit.hpp>
#include <vita/geometry/prior_region.hpp>
#include <vita/geometry/slope.hpp>

namespace vita::geometry {

/// How the unknown scale of a relative depth map is fixed before points are built.
enum class scale_rule
{
    median,  ///< default: d' = d / median(d) over valid pixels (scale-free h; rescaling the input changes nothing)
    none,    ///< d as given: for metric depth with `pinhole`, h is then in metres and β is per metre
};

/// The named outputs of a pseudo-label computation; `Array` is an (H, W) value of the input's
/// backend (or `image<T>` for the host-buffer overload).
template <class Array>
struct pseudo_labels_result
{
    Array slope;      ///< g_slope in [0, 1]; 0 where invalid
    Array elevation;  ///< g_elev in [0, 1); 0 where the depth is invalid (defined where `valid` is 0 but the depth is valid)
    Array valid;      ///< 1 where both labels are defined, else 0
    ground_plane plane;            ///< the fitted, oriented ground plane, in the projection's frame
    double median_inverse_depth;   ///< D̃: the lower median of the inverse depth before normalisation
    std::int64_t valid_pixels;     ///< number of pixels with valid == 1
    bool used_fallback;            ///< whether the plane came from the `fallback` region
    double depth_quantum;          ///< the quantum of the input the noise floor used (declared or estimated), in its units
};

namespace detail {

/// Step 1 of `pseudo_labeler`: the inverse depth of `n` stored values of the given kind (in T,
/// 0 where invalid: 0, negative, NaN, ±Inf, or a reciprocal that overflows) into `inverse`;
/// returns the number of valid values. A branch-free loop in the CPU's widest instruction set.
template <class T>
std::int64_t inverse_depth_pass(const T* values, T* inverse, std::int64_t n, depth_kind kind)
{
    std::int64_t valid = 0;
    const bool reciprocal = kind == depth_kind::depth;
    isa::run([&]() VITA_INLINE_LAMBDA {
        const T* __restrict in = values;
        T* __restrict out = inverse;
        std::int64_t count = 0;
        for (std::int64_t i = 0; i < n; ++i) {
            const T v = in[i];
            const T d = blend(reciprocal, T(1) / v, v);
            const bool ok = is_finite(v) & (v > T(0)) & is_finite(d);
            out[i] = blend(ok, d, T(0));
            count += ok;
        }
        valid = count;
    });
    return valid;
}

/// The automatic `depth_quantum` of `n` stored values: the smallest non-zero |difference| between
/// consecutive values (in memory order, so along rows) that are both finite and > 0, or 0 when
/// no two differ. On a map stored on a grid of step q every difference is a multiple of q, and a
/// smooth surface somewhere steps by exactly one; on continuous data it is tiny, and so is the
/// noise floor. One pass in the CPU's widest instruction set, 16 partial minima.
template <class T>
T smallest_step(const T* values, std::int64_t n)
{
    constexpr std::int64_t lanes = 16;
    T smallest = std::numeric_limits<T>::infinity();
    isa::run([&]() VITA_INLINE_LAMBDA {
        const T* __restrict v = values;
        T best[lanes];
        for (std::int64_t k = 0; k < lanes; ++k)
            best[k] = std::numeric_limits<T>::infinity();
        const auto step = [](T a, T b) VITA_INLINE_LAMBDA {
            const T s = std::abs(b - a);
            const bool ok = is_finite(a) & is_finite(b) & (a > T(0)) & (b > T(0)) & (s > T(0));
            return blend(ok, s, std::numeric_limits<T>::infinity());
        };
        std::int64_t i = 1;
        for (; i + lanes <= n; i += lanes)
            for (std::int64_t k = 0; k < lanes; ++k) {
                const T s = step(v[i + k - 1], v[i + k]);
                best[k] = blend(s < best[k], s, best[k]);
            }
        for (; i < n; ++i) {
            const T s = step(v[i - 1], v[i]);
            best[0] = blend(s < best[0], s, best[0]);
        }
        for (std::int64_t k = 0; k < lanes; ++k)
            smallest = blend(best[k] < smallest, best[k], smallest);
    });
    return is_finite(smallest) ? smallest : T(0);
}

/// Steps 1–3 of `pseudo_labeler` on one image, in T: each pixel's point (x, y, z) and normalised
/// inverse depth d (all four 0 where the pixel is invalid: invalid depth, or a point that is not
/// finite), the traversable selection for the plane fit (1 where the mask marks a valid pixel,
/// else 0), and the scale.
template <class T>
struct point_image
{
    std::int64_t rows, cols;
    std::unique_ptr<T[]> x, y, z, d, selected;
    double median_inverse_depth;  ///< D̃
    double depth_ratio;           ///< D/D̃ = depth_ratio · d: 1 with `scale_rule::median` (d is d/D̃), 1/D̃ with `none`

    /// The points and the selection as the plane fit policies take them.
    point_set<T> points() const { return {x.get(), y.get(), z.get(), selected.get(), rows * cols}; }
};

/// Which of a pixel's four stencil neighbours exist (inside the image; validity is tested per pixel).
struct neighbours
{
    bool left, right, up, down;
};

/// Step 5 of `pseudo_labeler` bound to one image and its ground plane (n_gnd, b): per pixel, the
/// normal by the bound stencil, then slope risk, elevation risk and validity.
template <class T>
struct label_kernel
{
    const point_image<T>* in;
    T* slope;
    T* elevation;
    T* valid;
    central_differences::bound<T> tangent;  ///< bound to the quantum of `in->d`
    basic_vec3<T> ground_normal;
    T offset, beta, depth_ratio;

    /// Labels the pixels begin, begin + stride, ... before end, which have the neighbours `has`:
    /// stride 1 (a run of a row, `Row` = true) or W (a run of a column).
    template <bool Row>
    VITA_INLINE void run(std::int64_t begin, std::int64_t end, neighbours has) const
    {
        run<Row>(in->x.get(), in->y.get(), in->z.get(), in->d.get(), slope, elevation, valid, begin, end, has);
    }

    /// Labels every pixel and returns the number of valid ones. The interior rows are one run
    /// (one vector epilogue instead of one per row); its pixels in the first and last columns see
    /// the neighbouring row's end as their left or right neighbour and are redone right after, a
    /// column at a time.
    std::int64_t operator()() const
    {
        const std::int64_t rows = in->rows, cols = in->cols, n = rows * cols;
        std::int64_t labelled = 0;
        isa::run([&]() VITA_INLINE_LAMBDA {
            const auto row = [&](std::int64_t r) VITA_INLINE_LAMBDA {
                const std::int64_t first = r * cols, last = first + cols - 1;
                const bool up = r > 0, down = r + 1 < rows;
                if (cols == 1) {
                    run<true>(first, first + 1, {false, false, up, down});
                    return;
                }
                run<true>(first, first + 1, {false, true, up, down});
                run<true>(first + 1, last, {true, true, up, down});
                run<true>(last, last + 1, {true, false, up, down});
            };
            if (rows < 3 || cols < 3) {
                for (std::int64_t r = 0; r < rows; ++r)
                    row(r);
            } else {
                row(0);
                run<true>(cols + 1, (rows - 1) * cols - 1, {true, true, true, true});
                run<false>(cols, (rows - 1) * cols, {false, true, true, true});         // first column
                run<false>(2 * cols - 1, (rows - 1) * cols, {true, false, true, true});  // last column
                row(rows - 1);
            }
            const T* __restrict v = valid;
            std::int64_t count = 0;
            for (std::int64_t i = 0; i < n; ++i)
                count += static_cast<std::int64_t>(v[i]);
            labelled = count;
        });
        return labelled;
    }

private:
    /// The loop of `run`: branch-free, over the arrays as restrict-qualified parameters and the
    /// members copied into loop-invariant locals. In that form GCC vectorises the runs of rows
    /// with default flags (<vita/geometry/branchless.hpp>); it does not through the members, nor
    /// through restrict-qualified local copies of them (it would need more run-time alias checks
    /// than its limit of 10).
    template <bool Row>
    VITA_INLINE void run(const T* __restrict x, const T* __restrict y, const T* __restrict z, const T* __restrict d,
                         T* __restrict out_slope, T* __restrict out_elevation, T* __restrict out_valid,
                         std::int64_t begin, std::int64_t end, neighbours has) const
    {
        const auto stencil = tangent;
        const basic_vec3<T> g = ground_normal;
        const T b = offset, k = beta, ratio = depth_ratio;
        const std::int64_t cols = in->cols, stride = Row ? 1 : cols;  // a compile-time 1 for the loop that must vectorise
        // offset 0 where a neighbour is missing: the pixel itself is read and the flag discards it
        const std::int64_t left = has.left ? -1 : 0, right = has.right ? 1 : 0;
        const std::int64_t up = has.up ? -cols : 0, down = has.down ? cols : 0;
        for (std::int64_t i = begin; i < end; i += stride) {
            const basic_vec3<T> p0{x[i], y[i], z[i]};
            const std::int64_t l = i + left, r = i + right, u = i + up, n = i + down;
            const T d0 = d[i];
            const basic_vec3<T> tu = stencil(p0, d0, {x[l], y[l], z[l]}, d[l], has.left & (d[l] > 0), {x[r], y[r], z[r]},
                                             d[r], has.right & (d[r] > 0));
            const basic_vec3<T> tv = stencil(p0, d0, {x[u], y[u], z[u]}, d[u], has.up & (d[u] > 0), {x[n], y[n], z[n]},
                                             d[n], has.down & (d[n] > 0));
            const basic_vec3<T> normal = cross(tu, tv);  // zero where the stencil gave no tangent
            const bool point = d0 > 0;                   // the elevation needs only the pixel's own point
            const bool ok = point & (squared_norm(normal) > T(0));
            out_slope[i] = blend(ok, slope_risk(normal, g, d0 * ratio), T(0));
            out_elevation[i] = blend(point, elevation_risk(dot(p0, g) - b, k), T(0));
            out_valid[i] = blend(ok, T(1), T(0));
        }
    }
};

/// Throws `empty_traversable_error` when `selected` (the ground points of valid depth) is 0, else
/// `degenerate_ground_plane_error`: the points exist but lie on a line or are fewer than 3.
[[noreturn]] inline void throw_no_ground(std::int64_t selected, const std::string& message)
{
    if (selected == 0)
        throw empty_traversable_error(message);
    throw degenerate_ground_plane_error(message);
}

}  // namespace detail

/// Geometric pseudo-label generator: a template over the projection and plane-fit policies, with
/// the remaining conventions as public members carrying their defaults.
///
/// Members (changing one after construction affects the next call only):
/// - `input`: what the map holds; default `inverse_depth` (Depth Anything relative models).
///   Metric or relative *depth* must be declared `depth_kind::depth`: fitted in depth space, flat
///   ground is not a plane and gets false elevation risk.
/// - `projection`: `pseudo_3d{coordinates::unit}` (paper, resolution-independent) or `pinhole{fx, fy, cx, cy}`.
/// - `plane_fit`: `least_squares` (paper) or `irls` (robust to mislabelled pixels).
/// - `scale`: `scale_rule::median` (default) or `none`.
/// - `stencil`: border and occlusion-edge rules, default one-sided at both (no slope spikes
///   along obstacle outlines, labels up to the image border), `edge_ratio` 2, `jump_quanta` 2.
/// - `depth_quantum`: the grid step of the stored map, in its units (metres for metric depth on a
///   millimetre grid: 0.001); an occlusion edge must bend the inverse depth by more than
///   `stencil.jump_quanta` of its quanta (<vita/geometry/normals.hpp>). Default: estimated per
///   image as the smallest non-zero difference between neighbouring values (`detail::smallest_step`),
///   which is the grid step on quantised maps and negligible on continuous ones. 0: the ratio test
///   alone. Declare it where the estimate cannot see the grid (a map whose holes were filled with
///   continuous values), or set it to the noise where the sensor's noise exceeds its grid.
/// - `beta`: > 0, default 3 (paper).
/// - `fallback`: default none, i.e. an empty or degenerate traversable mask throws; set a
///   `prior_region` to fit the ground to the bottom-centre block instead (`used_fallback` says so).
///
/// @code
/// vita::geometry::robust_pseudo_labeler labeler;   // pseudo_3d + irls
/// auto labels = labeler(depth, traversable);
/// @endcode
template <class Projection = pseudo_3d, class PlaneFit = least_squares>
struct pseudo_labeler
{
    depth_kind input = depth_kind::inverse_depth;
    Projection projection{};
    PlaneFit plane_fit{};
    scale_rule scale = scale_rule::median;
    central_differences stencil{};
    std::optional<double> depth_quantum{};
    double beta = 3.0;
    std::optional<prior_region> fallback{};

    /// Host-buffer core: `depth` (H, W) of float or double, `traversable` (H, W) of integers,
    /// non-zero = traversable. Returns owning images of the depth's element type.
    template <class Depth, class Mask>
    pseudo_labels_result<image<std::remove_const_t<Depth>>> operator()(image_view<Depth> depth,
                                                                        image_view<Mask> traversable) const
    {
        using T = std::remove_const_t<Depth>;
        static_assert(std::is_floating_point_v<T>, "vita: pseudo-labels need a float or double depth map");
        static_assert(std::is_integral_v<std::remove_const_t<Mask>>,
                      "vita: the host-buffer traversable mask holds integers (non-zero = traversable)");
        const shape_t shape{depth.rows, depth.cols};
        check_rank(shape, "depth", {"H", "W"});
        check_same_shape({traversable.rows, traversable.cols}, "traversable", shape, "depth");
        check_arg(depth.cols <= std::numeric_limits<std::int32_t>::max(), "depth", "has 2^31 or more columns");
        check_greater(beta, 0.0, "beta");
        stencil.template bind<T>();  // checks edge_ratio and jump_quanta; bound to the quantum in `label`
        if (depth_quantum)
            check_arg(std::isfinite(*depth_quantum) && *depth_quantum >= 0, "depth_quantum", "must be finite and >= 0");
        if (fallback)
            fallback->check();
        const auto point = projection.bind(depth.rows, depth.cols);  // checks the projection's parameters

        const detail::point_image<T> points = project(point, depth, traversable);  // steps 1–3
        const auto [ground, used_fallback] = fit_ground(points);                   // step 4
        const double quantum = depth_quantum ? *depth_quantum : static_cast<double>(detail::smallest_step(depth.data, depth.rows * depth.cols));
        return label(stencil.template bind<T>(quantum_of_d(quantum, points)), points, ground, used_fallback, quantum);  // step 5
    }

    /// Backend-generic entry: `depth` (H, W) and `traversable` (H, W) values of any backend
    /// (the mask's element type is free; > 0.5 is traversable). Returns values of the depth's
    /// backend and element type (torch: its dtype and device; a torch tensor, whose element type
    /// is known only at run time, is computed in double). The computation runs on the host over
    /// contiguous copies (`B::to_host`): a few passes of loops over one image, a stencil-and-
    /// reduction workload that gains nothing from a device round trip (docs/performance.md).
    template <class Depth, class Mask, std::enable_if_t<has_backend_v<Depth> && has_backend_v<Mask>, int> = 0>
    auto operator()(const Depth& depth, const Mask& traversable) const
    {
        using B = backend_for_t<Depth>;
        using BM = backend_for_t<Mask>;
        using T = std::conditional_t<std::is_floating_point_v<scalar_t<Depth>>, scalar_t<Depth>, double>;
        const shape_t shape = B::shape(depth);
        check_rank(shape, "depth", {"H", "W"});
        check_same_shape(BM::shape(traversable), "traversable", shape, "depth");
        const std::vector<T> host_depth = B::template to_host<T>(depth);
        const std::vector<float> host_mask = BM::template to_host<float>(traversable);
        std::vector<std::uint8_t> mask(host_mask.size());
        for (std::size_t i = 0; i < mask.size(); ++i)
            mask[i] = host_mask[i] > 0.5f;
        const auto host = (*this)(image_view<const T>{host_depth.data(), shape[0], shape[1]},
                                  image_view<const std::uint8_t>{mask.data(), shape[0], shape[1]});
        using Array = decltype(B::from_host(host.slope.values, shape, depth));
        return pseudo_labels_result<Array>{B::from_host(host.slope.values, shape, depth),
                                           B::from_host(host.elevation.values, shape, depth),
                                           B::from_host(host.valid.values, shape, depth),
                                           host.plane,
                                           host.median_inverse_depth,
                                           host.valid_pixels,
                                           host.used_fallback,
                                           host.depth_quantum};
    }

private:
    /// Steps 1–3: inverse depth (0 where invalid), scale, and the points by the bound projection
    /// `point`, with the traversable selection for the fit.
    template <class Depth, class Mask, class Point>
    detail::point_image<std::remove_const_t<Depth>> project(const Point& point, image_view<Depth> depth,
                                                            image_view<Mask> traversable) const
    {
        using T = std::remove_const_t<Depth>;
        const std::int64_t rows = depth.rows, cols = depth.cols, n = rows * cols;
        const auto size = static_cast<std::size_t>(n);
        // every value of the scratch maps is written by the passes below
        detail::point_image<T> p{rows,
                                 cols,
                                 make_buffer_for_overwrite<T>(size),
                                 make_buffer_for_overwrite<T>(size),
                                 make_buffer_for_overwrite<T>(size),
                                 make_buffer_for_overwrite<T>(size),
                                 make_buffer_for_overwrite<T>(size),
                                 0.0,
                                 1.0};

        // 1. inverse depth, 0 where invalid
        const std::int64_t valid_depth = detail::inverse_depth_pass(depth.data, p.d.get(), n, input);
        if (valid_depth == 0)
            throw no_valid_depth_error("argument 'depth' has no valid pixel: all " + std::to_string(n) +
                                 " values are 0, negative, NaN or infinite (read as " + to_string(input) + ")");

        // 2. scale
        p.median_inverse_depth = lower_median_of_positive(p.d.get(), size);
        p.depth_ratio = scale == scale_rule::median ? 1.0 : 1.0 / p.median_inverse_depth;
        const T scale_factor = scale == scale_rule::median ? static_cast<T>(1.0 / p.median_inverse_depth) : T(1);

        // 3. points per component in T (0 where invalid; a point that is not finite makes its pixel
        //    invalid), the scaled inverse depth, and the traversable selection for the fit
        isa::run([&]() VITA_INLINE_LAMBDA {
            T* __restrict d = p.d.get();
            T* __restrict x = p.x.get();
            T* __restrict y = p.y.get();
            T* __restrict z = p.z.get();
            T* __restrict sel = p.selected.get();
            // the mask as 0/1 in T first: a loop that mixes its integer type with T does not vectorise
            const Mask* __restrict mask = traversable.data;
            for (std::int64_t i = 0; i < n; ++i)
                sel[i] = mask[i] != 0 ? T(1) : T(0);
            const auto project_pixel = point;  // loop invariants as locals, which the vectoriser needs
            const T k = scale_factor;
            const auto width = static_cast<std::int32_t>(cols);  // checked by the caller: < 2^31
            for (std::int64_t r = 0; r < rows; ++r)
                for (std::int32_t c = 0; c < width; ++c) {
                    const std::int64_t i = r * cols + c;
                    const T di = d[i] * k;
                    const bool positive = di > T(0);
                    const vec3 q = project_pixel(static_cast<double>(r), static_cast<double>(c),
                                                 static_cast<double>(detail::blend(positive, di, T(1))));
                    const T xi = static_cast<T>(q.x), yi = static_cast<T>(q.y), zi = static_cast<T>(q.z);
                    const bool ok = positive & detail::is_finite(xi) & detail::is_finite(yi) & detail::is_finite(zi);
                    d[i] = detail::blend(ok, di, T(0));
                    x[i] = detail::blend(ok, xi, T(0));
                    y[i] = detail::blend(ok, yi, T(0));
                    z[i] = detail::blend(ok, zi, T(0));
                    sel[i] = detail::blend(ok & (sel[i] != T(0)), T(1), T(0));
                }
        });
        return p;
    }

    /// A fitted ground plane, oriented by the projection, and whether it came from the fallback region.
    struct ground_fit
    {
        ground_plane plane;
        bool used_fallback;
    };

    /// Step 4: the ground plane by the fit policy over the selected valid points; where they give
    /// none, over the valid points of the `fallback` region, or an `empty_traversable_error` (no
    /// point) or `degenerate_ground_plane_error` (too few, or collinear), both `argument_error`s.
    template <class T>
    ground_fit fit_ground(const detail::point_image<T>& p) const
    {
        if (const std::optional<ground_plane> plane = plane_fit(p.points()))
            return {projection.orient(*plane), false};
        const std::string seen = "argument 'traversable' marks " + std::to_string(p.points().count()) +
                                 " pixels of valid depth, which do not determine a ground plane "
                                 "(fewer than 3, or all on one line)";
        if (!fallback)
            detail::throw_no_ground(p.points().count(), seen + "; mark more ground or set a fallback prior_region");
        const prior_region region = *fallback;
        const std::int64_t rows = p.rows, cols = p.cols;
        const auto in_region = make_buffer_for_overwrite<T>(static_cast<std::size_t>(rows * cols));
        for (std::int64_t r = 0; r < rows; ++r)
            for (std::int64_t c = 0; c < cols; ++c) {
                const std::int64_t i = r * cols + c;
                in_region[i] = p.d[i] > T(0) && region.contains(r, c, rows, cols) ? T(1) : T(0);
            }
        const point_set<T> region_points{p.x.get(), p.y.get(), p.z.get(), in_region.get(), rows * cols};
        const std::optional<ground_plane> plane = plane_fit(region_points);
        if (!plane)
            detail::throw_no_ground(region_points.count(),
                                    seen + ", and neither does the fallback prior_region (too few valid pixels)");
        return {projection.orient(*plane), true};
    }

    /// The quantum of the normalised inverse depth d' = k·d of `p` for a stored map of grid step
    /// `quantum` (k = 1/D̃ with `scale_rule::median`, else 1): depth z on a grid of step q gives
    /// d = 1/z a step q·d² (to first order), i.e. q_{d'} = (q/k)·d'²; an inverse-depth map gives q_{d'} = k·q.
    template <class T>
    inverse_depth_quantum quantum_of_d(double quantum, const detail::point_image<T>& p) const
    {
        const double k = scale == scale_rule::median ? 1.0 / p.median_inverse_depth : 1.0;
        return input == depth_kind::depth ? inverse_depth_quantum{quantum / k, 0.0} : inverse_depth_quantum{0.0, quantum * k};
    }

    /// Step 5: the labels of every pixel by the bound stencil `tangent` and the oriented `ground`.
    template <class T>
    pseudo_labels_result<image<T>> label(const central_differences::bound<T>& tangent,
                                         const detail::point_image<T>& p, const ground_plane& ground,
                                         bool used_fallback, double quantum) const
    {
        pseudo_labels_result<image<T>> out{image<T>(p.rows, p.cols), image<T>(p.rows, p.cols),
                                           image<T>(p.rows, p.cols), ground, p.median_inverse_depth, 0,
                                           used_fallback, quantum};
        const detail::label_kernel<T> kernel{&p,
                                             out.slope.values.data(),
                                             out.elevation.values.data(),
                                             out.valid.values.data(),
                                             tangent,
                                             vec3_cast<T>(ground.normal),
                                             static_cast<T>(ground.offset),
                                             static_cast<T>(beta),
                                             static_cast<T>(p.depth_ratio)};
        out.valid_pixels = kernel();
        return out;
    }
};

/// The paper's configuration with the conventions of this header: pseudo-3D points, least squares.
using paper_pseudo_labeler = pseudo_labeler<pseudo_3d, least_squares>;
/// Pseudo-3D points with the robust IRLS plane fit.
using robust_pseudo_labeler = pseudo_labeler<pseudo_3d, irls>;
/// Metric back-projection with intrinsics, least squares.
using metric_pseudo_labeler = pseudo_labeler<pinhole, least_squares>;

/// `labeler(depth, traversable)`: the free-function spelling.
///
/// @code
/// auto labels = vita::geometry::pseudo_labels(depth, traversable, vita::geometry::paper_pseudo_labeler{vita::geometry::depth_kind::depth});
/// @endcode
template <class Depth, class Mask, class Labeler = paper_pseudo_labeler>
auto pseudo_labels(const Depth& depth, const Mask& traversable, const Labeler& labeler = {})
{
    return labeler(depth, traversable);
}

}  // namespace vita::geometry
