#pragma once
/// @file
/// Ground-plane fit policies over the traversable points: least squares (the paper's SVD, done as a
/// 3×3 scatter-matrix eigen-solve), iteratively reweighted least squares (robust to mislabelled
/// pixels), and a known plane that skips the fit.
///
/// A fit policy is a struct with
/// `template <class ForEachPoint> std::optional<ground_plane> operator()(const ForEachPoint& points) const`,
/// where `points(f)` calls `f(const vec3&)` once per traversable point (it may be called several
/// times); it returns `std::nullopt` when the points do not determine a plane (fewer than 3, or all
/// on one line). `pseudo_labeler` passes a `point_set` (the points as arrays and a selection),
/// which is such a callable; `least_squares` also reads its arrays directly, in vectorised loops.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <vector>

#include <vita/core/check.hpp>
#include <vita/core/isa.hpp>
#include <vita/geometry/symmetric_eigen.hpp>
#include <vita/geometry/vec3.hpp>

namespace vita::geometry {

/// The plane n·x = b (|n| = 1) and the number of points that supported it.
struct ground_plane
{
    vec3 normal{0, 0, 1};
    double offset = 0;
    std::int64_t support = 0;

    /// n·x − b: the signed distance of `x` (positive "above", once oriented by a projection).
    double signed_distance(const vec3& x) const { return dot(normal, x) - offset; }
};

/// The points a plane fit runs over, as arrays: components `x`, `y`, `z` of `size` points and a
/// flag per point, `selected` (1 or 0, in T: a T that the vectorised loops read as a weight). Calling it with `visit` visits the selected points in index order
/// (the `ForEachPoint` contract above). Every component must be finite, selected or not (the
/// vectorised accumulation multiplies unselected points by 0).
template <class T>
struct point_set
{
    const T* x;
    const T* y;
    const T* z;
    const T* selected;
    std::int64_t size;

    template <class Visit>
    void operator()(const Visit& visit) const
    {
        for (std::int64_t i = 0; i < size; ++i)
            if (selected[i] != T(0))
                visit(vec3{static_cast<double>(x[i]), static_cast<double>(y[i]), static_cast<double>(z[i])});
    }

    /// The number of selected points.
    std::int64_t count() const
    {
        std::int64_t n = 0;
        for (std::int64_t i = 0; i < size; ++i)
            n += selected[i] != T(0);
        return n;
    }
};

/// Weighted first and second moments of points, accumulated in double about the first point
/// (shifting keeps Σxxᵀ − N c̄c̄ᵀ free of cancellation when the points lie far from the origin).
class scatter_accumulator
{
public:
    void add(const vec3& p, double weight = 1.0)
    {
        if (count_ == 0)
            shift_ = p;
        const vec3 q = p - shift_;
        ++count_;
        w_ += weight;
        s_[0] += weight * q.x;
        s_[1] += weight * q.y;
        s_[2] += weight * q.z;
        m_[0] += weight * q.x * q.x;
        m_[1] += weight * q.x * q.y;
        m_[2] += weight * q.x * q.z;
        m_[3] += weight * q.y * q.y;
        m_[4] += weight * q.y * q.z;
        m_[5] += weight * q.z * q.z;
    }

    /// Adds the selected points of `points` with weight 1, as `add` one by one would, but in
    /// vectorised loops (compiled for the CPU's widest instruction set, <vita/core/isa.hpp>): the
    /// sums are kept in `block` interleaved partial sums, in double, and added up at the end, so
    /// they differ from the one-by-one sums by rounding only.
    template <class T>
    void add_selected(const point_set<T>& points)
    {
        std::int64_t first = 0;
        while (first < points.size && points.selected[first] == T(0))
            ++first;
        if (first == points.size)
            return;
        if (count_ == 0)
            shift_ = {static_cast<double>(points.x[first]), static_cast<double>(points.y[first]),
                      static_cast<double>(points.z[first])};
        constexpr int block = 8;
        double partial[10][block];
        const vec3 c = shift_;
        isa::run([&]() VITA_INLINE_LAMBDA {
            const T* __restrict px = points.x;
            const T* __restrict py = points.y;
            const T* __restrict pz = points.z;
            const T* __restrict sel = points.selected;
            double sum[10][block] = {};
            const auto accumulate = [&](std::int64_t i, int j) VITA_INLINE_LAMBDA {
                const double w = static_cast<double>(sel[i]);
                const double qx = static_cast<double>(px[i]) - c.x;
                const double qy = static_cast<double>(py[i]) - c.y;
                const double qz = static_cast<double>(pz[i]) - c.z;
                const double wx = w * qx, wy = w * qy, wz = w * qz;
                sum[0][j] += w;
                sum[1][j] += wx;
                sum[2][j] += wy;
                sum[3][j] += wz;
                sum[4][j] += wx * qx;
                sum[5][j] += wx * qy;
                sum[6][j] += wx * qz;
                sum[7][j] += wy * qy;
                sum[8][j] += wy * qz;
                sum[9][j] += wz * qz;
            };
            const std::int64_t n = points.size, body = first + (n - first) / block * block;
            for (std::int64_t i = first; i < body; i += block)
                for (int j = 0; j < block; ++j)
                    accumulate(i + j, j);
            for (std::int64_t i = body; i < n; ++i)
                accumulate(i, 0);
            std::memcpy(partial, sum, sizeof sum);
        });
        double totals[10];
        for (int k = 0; k < 10; ++k) {
            totals[k] = 0;
            for (int j = 0; j < block; ++j)
                totals[k] += partial[k][j];
        }
        count_ += static_cast<std::int64_t>(totals[0]);  // a sum of ones: exact below 2^53
        w_ += totals[0];
        for (int k = 0; k < 3; ++k)
            s_[k] += totals[1 + k];
        for (int k = 0; k < 6; ++k)
            m_[k] += totals[4 + k];
    }

    /// Total least-squares plane of the accumulated points:
    /// \f[ \bar{\mathbf c} = \tfrac{1}{W}\textstyle\sum_i w_i\mathbf x_i,\quad
    ///     C = \textstyle\sum_i w_i(\mathbf x_i - \bar{\mathbf c})(\mathbf x_i - \bar{\mathbf c})^\top,\quad
    ///     \mathbf n = \text{eigenvector of } \lambda_{\min}(C),\quad b = \mathbf n\cdot\bar{\mathbf c}. \f]
    /// With unit weights, n is the right singular vector of the smallest singular value of the
    /// centred points (the paper's SVD), since the SVD X = UΣVᵀ gives XᵀX = VΣ²Vᵀ.
    /// `std::nullopt` when fewer than 3 points carry weight or they are (nearly) collinear.
    std::optional<ground_plane> plane() const
    {
        if (count_ < 3 || !(w_ > 0))
            return std::nullopt;
        const vec3 c{s_[0] / w_, s_[1] / w_, s_[2] / w_};
        const std::array<std::array<double, 3>, 3> cov{{
            {m_[0] - w_ * c.x * c.x, m_[1] - w_ * c.x * c.y, m_[2] - w_ * c.x * c.z},
            {0, m_[3] - w_ * c.y * c.y, m_[4] - w_ * c.y * c.z},
            {0, 0, m_[5] - w_ * c.z * c.z},
        }};
        const auto e = eigen_symmetric(cov);
        if (!(e.values[2] > 0) || e.values[1] <= 1e-12 * e.values[2])
            return std::nullopt;  // a point or a line: no unique plane
        ground_plane p;
        p.normal = (1.0 / norm(e.vectors[0])) * e.vectors[0];
        p.offset = dot(p.normal, c + shift_);
        p.support = count_;
        return p;
    }

    std::int64_t count() const { return count_; }

private:
    vec3 shift_{};
    std::int64_t count_ = 0;
    double w_ = 0;
    double s_[3] = {0, 0, 0};
    double m_[6] = {0, 0, 0, 0, 0, 0};
};

/// Least-squares plane over all traversable points (the paper: "SVD fitting over traversable
/// regions"). One pass; exact for noise-free planar ground; pulled off the ground by mislabelled
/// points (an obstacle inside the mask tilts and lifts the plane).
///
/// @code
/// vita::geometry::least_squares fit;  auto plane = fit(points);
/// @endcode
struct least_squares
{
    template <class ForEachPoint>
    std::optional<ground_plane> operator()(const ForEachPoint& points) const
    {
        scatter_accumulator acc;
        points([&](const vec3& p) { acc.add(p); });
        return acc.plane();
    }

    /// The same fit over a `point_set`, accumulated in vectorised loops.
    template <class T>
    std::optional<ground_plane> operator()(const point_set<T>& points) const
    {
        scatter_accumulator acc;
        acc.add_selected(points);
        return acc.plane();
    }
};

/// Robust plane by iteratively reweighted least squares with Tukey's biweight (beyond the paper).
///
/// Starting from the least-squares plane, each iteration computes residuals
/// \f$r_i = \mathbf n\cdot\mathbf x_i - b\f$, the robust scale \f$\sigma = 1.4826\,\mathrm{median}|r_i|\f$
/// and weights \f$w_i = (1 - (r_i / c\sigma)^2)^2\f$ for \f$|r_i| < c\sigma\f$ (else 0), then refits
/// the weighted scatter matrix. Up to half of the points may be mislabelled (breakdown point of
/// the median scale). Stops early when the plane no longer changes or σ = 0 (exact inliers).
///
/// @code
/// vita::geometry::irls fit{/*iterations=*/10, /*tukey_c=*/4.685};
/// @endcode
/// Citation: P. J. Huber, E. M. Ronchetti, *Robust Statistics*, 2nd ed., Wiley 2009 (M-estimation by IRLS).
struct irls
{
    int iterations = 10;    ///< ≥ 1; 5–20 are typical
    double tukey_c = 4.685;  ///< > 0; 4.685 gives 95% efficiency on Gaussian residuals

    template <class ForEachPoint>
    std::optional<ground_plane> operator()(const ForEachPoint& points) const
    {
        check_arg(iterations >= 1, "iterations", "must be >= 1");
        check_greater(tukey_c, 0.0, "tukey_c");
        auto plane = least_squares{}(points);
        std::vector<double> residuals;
        for (int it = 0; plane && it < iterations; ++it) {
            residuals.clear();
            points([&](const vec3& p) { residuals.push_back(std::abs(plane->signed_distance(p))); });
            const auto mid = residuals.begin() + static_cast<std::ptrdiff_t>((residuals.size() - 1) / 2);
            std::nth_element(residuals.begin(), mid, residuals.end());
            const double sigma = 1.4826 * *mid;
            if (!(sigma > 0))
                break;  // more than half the points lie exactly on the plane
            const double cutoff = tukey_c * sigma;
            scatter_accumulator acc;
            points([&](const vec3& p) {
                const double u = plane->signed_distance(p) / cutoff;
                if (std::abs(u) < 1)
                    acc.add(p, (1 - u * u) * (1 - u * u));
            });
            auto next = acc.plane();
            if (!next)
                break;
            if (dot(next->normal, plane->normal) < 0) {
                next->normal = -1.0 * next->normal;
                next->offset = -next->offset;
            }
            const bool converged = squared_norm(next->normal - plane->normal) < 1e-24 &&
                                   std::abs(next->offset - plane->offset) < 1e-12 * (1 + std::abs(plane->offset));
            plane = next;
            if (converged)
                break;
        }
        return plane;
    }
};

/// A known ground plane instead of a fit, e.g. from the camera's calibrated mounting height and
/// pitch (beyond the paper). Visits no point; `plane` must be in the projection's frame and
/// scale (for `pseudo_3d` with median scaling that is the normalised pseudo-3D frame).
///
/// @code
/// vita::geometry::fixed_plane fit{{{0, -0.94, -0.34}, -1.5}};   // pinhole frame, camera 1.5 m above the ground
/// @endcode
struct fixed_plane
{
    ground_plane plane{};

    template <class ForEachPoint>
    std::optional<ground_plane> operator()(const ForEachPoint&) const
    {
        check_arg(std::abs(norm(plane.normal) - 1) < 1e-6, "fixed_plane.normal", "must be a unit vector");
        return plane;
    }
};

}  // namespace vita::geometry
