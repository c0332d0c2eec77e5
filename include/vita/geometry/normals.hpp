#pragma once
/// @file
/// Surface normals of a point image by finite differences (the paper: "surface normals obtained
/// via central differences"), with explicit rules at the image border, next to invalid pixels and
/// across occlusion edges.
///
/// At pixel (r, c) with point \f$\mathbf p_{rc}\f$ the tangents are the central differences
/// \f[ \mathbf t_u = \mathbf p_{r,c+1} - \mathbf p_{r,c-1},\quad \mathbf t_v = \mathbf p_{r+1,c} - \mathbf p_{r-1,c},
///     \qquad \mathbf n_{rc} = \frac{\mathbf t_u \times \mathbf t_v}{\|\mathbf t_u \times \mathbf t_v\|}. \f]
/// For the pseudo-3D points (u', v', d) this is \f$\mathbf n \propto (-\partial d/\partial u', -\partial d/\partial v', 1)\f$.

#include <cmath>

#include <vita/core/check.hpp>
#include <vita/geometry/branchless.hpp>
#include <vita/geometry/vec3.hpp>

namespace vita::geometry {

/// Where the central stencil lacks a neighbour (outside the image, or a pixel of invalid depth).
enum class border
{
    one_sided,  ///< default: the one-sided difference towards the neighbour that exists (valid labels up to the edge)
    invalid,    ///< the pixel gets no normal and is reported invalid
};

/// At an occlusion edge: the two one-sided differences along an axis differ in length by more
/// than `edge_ratio`, and the inverse depth d bends there by more than its noise floor. On a
/// planar surface the differences are equal (a plane is affine in (u, v, d)); across a depth
/// discontinuity one of them spans the jump, and the central difference then tilts the normal of
/// the ground pixels next to an obstacle into a slope spike (> 1 before clamping).
///
/// The noise floor. Sensor depth is quantised (millimetres for RealSense/ZED/Kinect-style maps,
/// a disparity step for stereo), and where a surface changes depth by less than one quantum per
/// pixel the stored map is a staircase: one one-sided difference is 0 and the other one quantum,
/// which the ratio test alone takes for a jump on almost every such pixel. On any plane the second
/// difference \f$\delta^2 d = d_{+1} - 2 d_0 + d_{-1}\f$ of the inverse depth is 0, and on the
/// rounded map of a plane it is at most one quantum of d (the two one-sided differences of a rounded
/// arithmetic progression are n or n + 1 quanta); across a real jump it is the jump itself. A pixel
/// is therefore an edge only where also \f$|\delta^2 d| > \kappa\,q_d\f$, with κ =
/// `central_differences::jump_quanta` and \f$q_d\f$ the quantum of d at the pixel (`inverse_depth_quantum`).
enum class occlusion
{
    keep,       ///< the paper's literal central differences: spikes along obstacle outlines
    one_sided,  ///< default: the shorter one-sided difference, i.e. the side of the pixel's own surface
    invalid,    ///< the pixel gets no normal and is reported invalid (excluded from supervision)
};

/// The quantum of the (normalised) inverse depth d at a pixel, \f$q_d(d) = \text{quadratic}\,d^2 +
/// \text{constant}\f$: a depth map on a grid of step q gives \f$q_d \approx q\,d^2\f$ (the
/// derivative of 1/z), an inverse-depth map on a grid of step q gives \f$q_d = q\f$, each times
/// the scale applied to d (<vita/geometry/pseudo_labels.hpp> computes it). {0, 0}: continuous
/// depth, no noise floor.
struct inverse_depth_quantum
{
    double quadratic = 0, constant = 0;
};

/// The finite-difference stencil policy. Like a projection (<vita/geometry/backproject.hpp>) it
/// is bound before the per-pixel loop: `bind<T>()` checks the parameters and returns the stencil
/// as a small value of loop-invariant members, which is what the loop calls.
///
/// @code
/// const auto tangent = vita::geometry::central_differences{}.bind();   // border and edges one-sided, edge_ratio 2
/// vita::geometry::vec3 t_u = tangent(p, left, true, right, true);      // the central difference right − left
/// @endcode
struct central_differences
{
    border at_border = border::one_sided;       ///< see `border`
    occlusion at_edges = occlusion::one_sided;  ///< see `occlusion`
    /// > 1; one-sided differences whose lengths differ by more than this factor mark an edge.
    /// 2 separates planes (ratio 1 exactly, ≈ 1 under mild noise or curvature) from jumps.
    double edge_ratio = 2.0;
    /// ≥ 0, κ of the noise floor (see `occlusion`): an edge also needs |δ²d| > κ·q_d. The rounded
    /// map of a plane gives |δ²d| ≤ q_d (to first order in the change of q_d between neighbours);
    /// 2 leaves a margin of one quantum for that change and for rounding, and is small next to the
    /// jumps at obstacle outlines (hundreds of quanta). 0: the ratio test alone.
    double jump_quanta = 2.0;

    /// The stencil bound to points of element type `T`: the policy as loop-invariant values.
    template <class T>
    struct bound
    {
        T squared_edge_ratio;  ///< edge_ratio²
        bool detect_edges;     ///< at_edges != occlusion::keep
        bool one_sided_border; ///< at_border == border::one_sided
        bool invalid_edges;    ///< at_edges == occlusion::invalid
        T floor_quadratic;     ///< jump_quanta · quantum.quadratic
        T floor_constant;      ///< jump_quanta · quantum.constant

        /// The tangent along one axis at `p0` (inverse depth `d0`) from its neighbours `prev` and
        /// `next` (inverse depths `d_prev`, `d_next`; pass any finite point and value where
        /// `has_prev`/`has_next` is false). Where the policy gives the pixel no tangent it returns
        /// the zero vector, so that the normal (a cross product with it) is zero and the pixel
        /// invalid. Branch-free (<vita/geometry/branchless.hpp>), so that the per-pixel loop vectorises.
        VITA_INLINE basic_vec3<T> operator()(const basic_vec3<T>& p0, T d0, const basic_vec3<T>& prev, T d_prev,
                                             bool has_prev, const basic_vec3<T>& next, T d_next, bool has_next) const
        {
            const T floor = (floor_quadratic * d0) * d0 + floor_constant;
            return tangent(p0, prev, has_prev, next, has_next, std::abs((d_next - d0) - (d0 - d_prev)) > floor);
        }

        /// The same without a noise floor (every bend of d may be an edge): the ratio test alone.
        VITA_INLINE basic_vec3<T> operator()(const basic_vec3<T>& p0, const basic_vec3<T>& prev, bool has_prev,
                                             const basic_vec3<T>& next, bool has_next) const
        {
            return tangent(p0, prev, has_prev, next, has_next, true);
        }

    private:
        /// `bends`: whether d bends beyond the noise floor, a condition of an edge.
        VITA_INLINE basic_vec3<T> tangent(const basic_vec3<T>& p0, const basic_vec3<T>& prev, bool has_prev,
                                          const basic_vec3<T>& next, bool has_next, bool bends) const
        {
            const basic_vec3<T> forward = next - p0, backward = p0 - prev;
            const T f2 = squared_norm(forward), b2 = squared_norm(backward);
            const bool both = has_prev & has_next;
            const bool edge = both & detect_edges & bends;
            const bool jump_forward = edge & (f2 > squared_edge_ratio * b2);  // the forward side spans a depth jump
            const bool jump_backward = edge & (b2 > squared_edge_ratio * f2);
            const bool central = both & !jump_forward & !jump_backward;
            const bool ok = (has_prev | has_next) & (both | one_sided_border) &
                            !((jump_forward | jump_backward) & invalid_edges);
            const bool take_forward = ok & (central | (has_next & !has_prev) | jump_backward);
            const bool take_backward = ok & (central | (has_prev & !has_next) | jump_forward);
            return detail::blend(take_forward, forward, basic_vec3<T>{}) +
                   detail::blend(take_backward, backward, basic_vec3<T>{});
        }
    };

    /// Throws `vita::argument_error` unless `edge_ratio` > 1 and `jump_quanta` and the quantum's
    /// terms are finite and ≥ 0; returns the stencil for points of type `T` whose inverse depth
    /// has the given quantum (default: none).
    template <class T = double>
    bound<T> bind(inverse_depth_quantum quantum = {}) const
    {
        check_greater(edge_ratio, 1.0, "edge_ratio");
        check_arg(std::isfinite(jump_quanta) && jump_quanta >= 0, "jump_quanta", "must be finite and >= 0");
        check_arg(std::isfinite(quantum.quadratic) && quantum.quadratic >= 0 && std::isfinite(quantum.constant) &&
                      quantum.constant >= 0,
                  "depth_quantum", "must give a finite inverse-depth quantum >= 0");
        return {static_cast<T>(edge_ratio * edge_ratio),
                at_edges != occlusion::keep,
                at_border == border::one_sided,
                at_edges == occlusion::invalid,
                static_cast<T>(jump_quanta * quantum.quadratic),
                static_cast<T>(jump_quanta * quantum.constant)};
    }
};

}  // namespace vita::geometry
