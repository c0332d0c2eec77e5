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
/// than `edge_ratio`. On a planar surface they are equal (a plane is affine in (u, v, d)); across
/// a depth discontinuity one of them spans the jump, and the central difference then tilts the
/// normal of the ground pixels next to an obstacle into a slope spike (> 1 before clamping).
enum class occlusion
{
    keep,       ///< the paper's literal central differences: spikes along obstacle outlines
    one_sided,  ///< default: the shorter one-sided difference, i.e. the side of the pixel's own surface
    invalid,    ///< the pixel gets no normal and is reported invalid (excluded from supervision)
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

    /// The stencil bound to points of element type `T`: the policy as loop-invariant values.
    template <class T>
    struct bound
    {
        T squared_edge_ratio;  ///< edge_ratio²
        bool detect_edges;     ///< at_edges != occlusion::keep
        bool one_sided_border; ///< at_border == border::one_sided
        bool invalid_edges;    ///< at_edges == occlusion::invalid

        /// The tangent along one axis at `p0` from its neighbours `prev` and `next` (pass any
        /// finite point where `has_prev`/`has_next` is false). Where the policy gives the pixel no
        /// tangent it returns the zero vector, so that the normal (a cross product with it) is zero
        /// and the pixel invalid. Branch-free (<vita/geometry/branchless.hpp>), so that the
        /// per-pixel loop vectorises.
        VITA_INLINE basic_vec3<T> operator()(const basic_vec3<T>& p0, const basic_vec3<T>& prev, bool has_prev,
                                             const basic_vec3<T>& next, bool has_next) const
        {
            const basic_vec3<T> forward = next - p0, backward = p0 - prev;
            const T f2 = squared_norm(forward), b2 = squared_norm(backward);
            const bool both = has_prev & has_next;
            const bool jump_forward = both & detect_edges & (f2 > squared_edge_ratio * b2);  // the forward side spans a depth jump
            const bool jump_backward = both & detect_edges & (b2 > squared_edge_ratio * f2);
            const bool central = both & !jump_forward & !jump_backward;
            const bool ok = (has_prev | has_next) & (both | one_sided_border) &
                            !((jump_forward | jump_backward) & invalid_edges);
            const bool take_forward = ok & (central | (has_next & !has_prev) | jump_backward);
            const bool take_backward = ok & (central | (has_prev & !has_next) | jump_forward);
            return detail::blend(take_forward, forward, basic_vec3<T>{}) +
                   detail::blend(take_backward, backward, basic_vec3<T>{});
        }
    };

    /// Throws `vita::argument_error` unless `edge_ratio` > 1; returns the stencil for points of type `T`.
    template <class T = double>
    bound<T> bind() const
    {
        check_greater(edge_ratio, 1.0, "edge_ratio");
        return {static_cast<T>(edge_ratio * edge_ratio), at_edges != occlusion::keep, at_border == border::one_sided,
                at_edges == occlusion::invalid};
    }
};

}  // namespace vita::geometry
