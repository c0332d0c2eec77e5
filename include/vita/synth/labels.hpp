#pragma once
/// @file
/// Labels of a rendered frame: binary traversable training labels (the paper's class remapping),
/// simulated annotators who disagree at boundaries, and evaluation labels that add the physical
/// truth (slope and elevation).
///
/// - Training label: \f$y = \text{traversable}(c)\f$ for class c (classes.hpp), so grass on a
///   steep hillside is positive (the paper's semantic–traversability discrepancy).
/// - Annotator a: with signed distance \f$\delta(p)\f$ to the boundary of its base mask (positive
///   inside, Euclidean, in pixels) and shift \f$s_a(p) = W (\sigma_a + j_a\, n_a(p))\f$, W the
///   image width and \f$n_a\f$ smooth noise along the image,
///   \f[ y_a(p) = [\delta(p) + s_a(p) > 0] , \f]
///   i.e. the boundary dilated (σ > 0, liberal) or eroded (σ < 0, conservative) by a wobbling
///   radius; its base mask includes or excludes the borderline classes (high grass, mud).
///   Annotators therefore differ only within \f$W(|\sigma_a| + j_a)\f$ of a boundary or of a
///   borderline region (paper, Sec. I, challenge 2).
/// - Evaluation label: \f$y_{\text{eval}} = \text{traversable}(c) \wedge \theta < \theta_{\max}
///   \wedge h < h_{\max}\f$ with θ the true slope and h the true height above the local ground,
///   the protocol of the paper's test sets ("excluding steep slopes and impassable surfaces",
///   Sec. IV-A); hence \f$y_{\text{eval}} \le y\f$.
///
/// Masks are H × W row-major bytes holding 0 or 1.
///
/// @code
/// auto train = vita::synth::traversable_mask(f.semantic);
/// auto eval = vita::synth::evaluation_label(f, {});
/// auto a = vita::synth::annotate(f, vita::synth::default_annotators()[0], seed);
/// @endcode

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <vita/core/check.hpp>
#include <vita/core/noise.hpp>
#include <vita/core/random.hpp>
#include <vita/synth/classes.hpp>
#include <vita/synth/render.hpp>

namespace vita::synth {

/// 1 where the class is traversable (optionally leaving the borderline classes out), else 0.
inline std::vector<std::uint8_t> traversable_mask(const std::vector<std::uint8_t>& semantic, bool include_borderline = true)
{
    std::vector<std::uint8_t> m(semantic.size());
    std::transform(semantic.begin(), semantic.end(), m.begin(), [&](std::uint8_t c) {
        const class_info& ci = info(c);
        return static_cast<std::uint8_t>(ci.traversable && (include_borderline || !ci.borderline));
    });
    return m;
}

/// 1 where the class is borderline (annotators may include or exclude it), else 0.
inline std::vector<std::uint8_t> borderline_mask(const std::vector<std::uint8_t>& semantic)
{
    std::vector<std::uint8_t> m(semantic.size());
    std::transform(semantic.begin(), semantic.end(), m.begin(), [](std::uint8_t c) { return static_cast<std::uint8_t>(info(c).borderline); });
    return m;
}

namespace detail {

/// Stands for +∞ in the distance transform (finite, so the parabola intersections stay defined).
inline constexpr double far_away = 1e20;

/// 1-D squared Euclidean distance transform of f[0, n) into d (Felzenszwalb & Huttenlocher);
/// v and z are scratch of n and n + 1 elements.
inline void distance_transform_1d(const double* f, int n, double* d, int* v, double* z)
{
    auto meet = [&](int q, int p) { return ((f[q] + double(q) * q) - (f[p] + double(p) * p)) / (2.0 * (q - p)); };
    int k = 0;
    v[0] = 0;
    z[0] = -HUGE_VAL;
    z[1] = HUGE_VAL;
    for (int q = 1; q < n; ++q) {
        double s = meet(q, v[k]);
        while (k > 0 && s <= z[k])  // z[0] = −∞ stops it too; the k > 0 makes that visible to the compiler
            s = meet(q, v[--k]);
        ++k;
        v[k] = q;
        z[k] = s;
        z[k + 1] = HUGE_VAL;
    }
    k = 0;
    for (int q = 0; q < n; ++q) {
        while (z[k + 1] < q)
            ++k;
        d[q] = double(q - v[k]) * (q - v[k]) + f[v[k]];
    }
}

}  // namespace detail

/// Squared Euclidean distance (px²) from every pixel to the nearest pixel where `mask == target`
/// (+∞ if there is none). Exact (P. Felzenszwalb, D. Huttenlocher, "Distance transforms of
/// sampled functions", Theory of Computing 8, 2012).
inline std::vector<double> squared_distance_to(const std::vector<std::uint8_t>& mask, int width, int height, std::uint8_t target)
{
    std::vector<double> out(mask.size());
    for (std::size_t i = 0; i < mask.size(); ++i)
        out[i] = mask[i] == target ? 0.0 : detail::far_away;
    const int n = std::max(width, height);
    std::vector<double> f(n), d(n), z(n + 1);
    std::vector<int> v(n);
    for (int x = 0; x < width; ++x) {
        for (int y = 0; y < height; ++y)
            f[y] = out[static_cast<std::size_t>(y) * width + x];
        detail::distance_transform_1d(f.data(), height, d.data(), v.data(), z.data());
        for (int y = 0; y < height; ++y)
            out[static_cast<std::size_t>(y) * width + x] = d[y];
    }
    for (int y = 0; y < height; ++y) {
        double* row = out.data() + static_cast<std::size_t>(y) * width;
        detail::distance_transform_1d(row, width, d.data(), v.data(), z.data());
        std::copy(d.begin(), d.begin() + width, row);
    }
    for (double& e : out)
        if (e >= 0.5 * detail::far_away)
            e = HUGE_VAL;
    return out;
}

/// A simulated annotator (see the file comment).
struct annotator
{
    std::string name = "neutral";
    double boundary_shift = 0.0;    ///< σ: signed boundary shift as a fraction of the image width (> 0 dilates); in (−0.1, 0.1)
    double boundary_jitter = 0.004; ///< j: amplitude of the shift's variation along the boundary (fraction of width); in [0, 0.1)
    bool include_borderline = true; ///< whether high grass and mud count as traversable
};

inline void check(const annotator& a)
{
    check_arg(std::abs(a.boundary_shift) < 0.1, "annotator.boundary_shift",
              "is " + std::to_string(a.boundary_shift) + " but must be in (-0.1, 0.1)");
    check_arg(a.boundary_jitter >= 0.0 && a.boundary_jitter < 0.1, "annotator.boundary_jitter",
              "is " + std::to_string(a.boundary_jitter) + " but must be in [0, 0.1)");
}

/// Three annotators of different conservativeness: conservative (erodes by ≈ 3 px at 256 px and
/// leaves borderline surfaces out), neutral, liberal (dilates by ≈ 3 px).
inline std::vector<annotator> default_annotators()
{
    return {{"conservative", -0.012, 0.004, false}, {"neutral", 0.0, 0.004, true}, {"liberal", 0.012, 0.004, true}};
}

/// The largest distance (px) from a boundary at which `a` can disagree with the base mask.
inline double reach(const annotator& a, int width) { return width * (std::abs(a.boundary_shift) + a.boundary_jitter); }

/// The binary label annotator `a` draws for `f`; `seed` makes its boundary wobble (one per image).
inline std::vector<std::uint8_t> annotate(const frame& f, const annotator& a, std::uint64_t seed)
{
    check(a);
    const auto base = traversable_mask(f.semantic, a.include_borderline);
    const auto to_negative = squared_distance_to(base, f.width, f.height, 0);
    const auto to_positive = squared_distance_to(base, f.width, f.height, 1);
    const double wavelength = f.width / 12.0;
    std::vector<std::uint8_t> out(base.size());
    for (int y = 0; y < f.height; ++y)
        for (int x = 0; x < f.width; ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * f.width + x;
            const double signed_distance = base[i] ? std::sqrt(to_negative[i]) : -std::sqrt(to_positive[i]);
            const double shift = f.width * (a.boundary_shift + a.boundary_jitter * value_noise(seed, x / wavelength, y / wavelength));
            out[i] = static_cast<std::uint8_t>(signed_distance + shift > 0.0);
        }
    return out;
}

/// Which of `count` annotators labels the image of `seed` when one is picked per image.
inline std::size_t pick_annotator(std::uint64_t seed, std::size_t count)
{
    check_arg(count > 0, "count", "must be > 0 (at least one annotator)");
    return static_cast<std::size_t>(((hash(seed, 0xa11ull) >> 32) * count) >> 32);
}

/// Thresholds of the evaluation label.
struct evaluation_policy
{
    double max_slope_deg = 15.0;  ///< θ_max: steeper surfaces are not traversable (degrees); in (0, 90]
    double max_elevation = 0.2;   ///< h_max: surfaces higher above the local ground are not (m); > 0
};

inline void check(const evaluation_policy& p)
{
    check_arg(p.max_slope_deg > 0.0 && p.max_slope_deg <= 90.0, "evaluation.max_slope_deg",
              "is " + std::to_string(p.max_slope_deg) + " but must be in (0, 90]");
    check_greater(p.max_elevation, 0.0, "evaluation.max_elevation");
}

/// traversable(class) ∧ slope < θ_max ∧ elevation < h_max, per pixel.
inline std::vector<std::uint8_t> evaluation_label(const frame& f, const evaluation_policy& p = {})
{
    check(p);
    std::vector<std::uint8_t> out(f.pixels());
    for (std::size_t i = 0; i < out.size(); ++i)
        out[i] = static_cast<std::uint8_t>(info(f.semantic[i]).traversable && f.slope[i] < p.max_slope_deg &&
                                           f.elevation[i] < p.max_elevation);
    return out;
}

}  // namespace vita::synth
