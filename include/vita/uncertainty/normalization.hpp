#pragma once
/// @file
/// Per-image max normalisation of an uncertainty map (ViTA Eq. for \f$\tilde{\mathbf{p}}_{\text{var}}\f$).

#include <string>

#include <vita/backend/backend.hpp>
#include <vita/config.hpp>
#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/core/shape.hpp>

namespace vita::uncertainty {

/// Divides an uncertainty map by its per-image maximum.
///
/// \f[ \tilde{u} = \frac{u}{\max_{\text{image}}(u) + \epsilon} \in [0, 1) \f]
/// Paper: Section III-D, "Uncertainty Estimation" (\f$\tilde{\mathbf{p}}_{\text{var}}\f$), applied
/// here to any uncertainty measure u >= 0. The maximum is taken over the H×W pixels of each image
/// separately, so the most ambiguous pixel of every image gets \f$\tilde u \approx 1\f$. An image
/// whose u is 0 everywhere (all tokens agree) stays 0, which is what `eps` is for.
///
/// Parameters: `eps` (default 1e-6, > 0; the paper's ε) is read at every call.
///
/// Shapes: `u` is (H, W) (one image) or (B, H, W); returns the same shape. Throws
/// `vita::shape_error` for another rank and `vita::argument_error` for eps <= 0.
///
/// `apply(u, image_max)` is the element-wise part, for a caller that already holds the maximum;
/// `check()` and `formula(u, image_max)` split it into the parameter check and the arithmetic
/// (the fused pass of <vita/pipeline/postprocess.hpp> checks once and calls `formula` per pixel).
///
/// @code
/// auto v = vita::uncertainty::per_image_max{}(u);            // (B, H, W) → (B, H, W)
/// float vi = vita::uncertainty::per_image_max{}.apply(ui, max_u);
/// @endcode
struct per_image_max
{
    double eps = 1e-6;  ///< ε > 0, added to the maximum

    template <class U, class M>
    auto apply(const U& u, const M& image_max) const
    {
        check();
        return formula(u, image_max);
    }

    /// Throws `vita::argument_error` unless ε > 0.
    void check() const { check_greater(eps, 0, "eps"); }

    /// `apply` without the parameter check (for a caller that ran `check()` once).
    template <class U, class M>
    VITA_INLINE auto formula(const U& u, const M& image_max) const
    {
        using B = backend_for_t<U>;
        return B::div(u, B::add(image_max, eps));
    }

    template <class U>
    auto operator()(const U& u) const
    {
        using B = backend_for_t<U>;
        const shape_t s = B::shape(u);
        constexpr int rank = static_rank_v<U>;  // −1 when only known at run time
        if constexpr (rank == -1 || rank == 2)
            if (s.size() == 2)
                return apply(u, B::expand_trailing(B::max(u), u));
        if constexpr (rank == -1 || rank == 3)
            if (s.size() == 3)
                return apply(u, B::expand_trailing(B::max(B::max(u, 2), 1), u));  // (B) → (B, H, W)
        vita::detail::throw_shape("u", s, "(H, W) or (B, H, W)");
    }
};

}  // namespace vita::uncertainty
