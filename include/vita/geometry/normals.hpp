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

/// The finite-difference stencil policy.
///
/// @code
/// vita::geometry::central_differences stencil{vita::geometry::border::one_sided, vita::geometry::occlusion::one_sided, 2.0};
/// @endcode
struct central_differences
{
    border at_border = border::one_sided;       ///< see `border`
    occlusion at_edges = occlusion::one_sided;  ///< see `occlusion`
    /// > 1; one-sided differences whose lengths differ by more than this factor mark an edge.
    /// 2 separates planes (ratio 1 exactly, ≈ 1 under mild noise or curvature) from jumps.
    double edge_ratio = 2.0;

    /// The tangent along one axis at `p0` from its neighbours `prev` and `next` (ignored where
    /// `has_prev`/`has_next` is false). Where the policy gives the pixel no tangent it returns the
    /// zero vector, so that the normal (a cross product with it) is zero and the pixel invalid.
    template <class T>
    basic_vec3<T> operator()(const basic_vec3<T>& p0, const basic_vec3<T>& prev, bool has_prev,
                             const basic_vec3<T>& next, bool has_next) const
    {
        if (has_prev && has_next) {
            if (at_edges == occlusion::keep)
                return next - prev;
            const basic_vec3<T> forward = next - p0, backward = p0 - prev;
            const T f2 = squared_norm(forward), b2 = squared_norm(backward);
            const T r2 = static_cast<T>(edge_ratio * edge_ratio);
            if (f2 > r2 * b2)  // the forward side spans a depth jump
                return at_edges == occlusion::one_sided ? backward : basic_vec3<T>{};
            if (b2 > r2 * f2)
                return at_edges == occlusion::one_sided ? forward : basic_vec3<T>{};
            return next - prev;
        }
        if (at_border == border::invalid)
            return {};
        if (has_next)
            return next - p0;
        if (has_prev)
            return p0 - prev;
        return {};
    }
};

}  // namespace vita::geometry
