#pragma once
/// @file
/// Fusion by a weighted geometric mean of the four safety factors.

#include <cmath>
#include <string>

#include <vita/backend/backend.hpp>
#include <vita/config.hpp>
#include <vita/core/error.hpp>
#include <vita/fusion/detail/check_factors.hpp>

namespace vita::fusion {

/// The weighted geometric mean of C, P, 1 − R_slope and 1 − R_elev.
///
/// \f[ \mathbf{T} = \mathbf{C}^{\hat w_c}\,\mathbf{P}^{\hat w_p}\,(1-\mathbf{R}_{\text{slope}})^{\hat w_s}\,
///     (1-\mathbf{R}_{\text{elev}})^{\hat w_e},\qquad \hat w_i = \frac{w_i}{w_c + w_p + w_s + w_e} \f]
/// Not in the paper: an alternative to its conservative product (Section III-F). The normalised
/// exponents sum to 1, so T stays on the scale of the factors (four factors of 0.8 give 0.8, the
/// product 0.41), a zero factor still gives T = 0, and a weight says how strongly its factor may
/// veto; a weight of 0 drops its factor (\f$x^0 = 1\f$, also for x = 0).
///
/// Parameters (read at every call; each >= 0 and at least one > 0, else `vita::argument_error`):
/// - `confidence_weight` \f$w_c\f$, default 1;
/// - `semantic_weight` \f$w_p\f$, default 1;
/// - `slope_weight` \f$w_s\f$, default 0.5;
/// - `elevation_weight` \f$w_e\f$, default 0.5.
///
/// The defaults give the two geometric risks together the weight of one factor, as the paper's
/// average \f$(\mathbf{R}_{\text{slope}} + \mathbf{R}_{\text{elev}})/2\f$ does.
///
/// Shapes: as `conservative_product`.
///
/// @code
/// vita::fusion::weighted_geometric_mean f{/*confidence=*/1, /*semantic=*/2, /*slope=*/0.5, /*elevation=*/0.5};
/// auto t = f(c, p, r_slope, r_elev);
/// @endcode
struct weighted_geometric_mean
{
    double confidence_weight = 1.0;  ///< w_c >= 0
    double semantic_weight = 1.0;    ///< w_p >= 0
    double slope_weight = 0.5;       ///< w_s >= 0
    double elevation_weight = 0.5;   ///< w_e >= 0

    template <class C, class P, class S, class E>
    auto operator()(const C& confidence, const P& p, const S& r_slope, const E& r_elev) const
    {
        detail::check_factors(confidence, p, r_slope, r_elev);
        check();
        return formula(confidence, p, r_slope, r_elev);
    }

    /// Throws `vita::argument_error` unless the weights are finite, >= 0 and not all 0.
    void check() const
    {
        const double total = confidence_weight + semantic_weight + slope_weight + elevation_weight;
        if (!(confidence_weight >= 0 && semantic_weight >= 0 && slope_weight >= 0 && elevation_weight >= 0 &&
              total > 0 && std::isfinite(total)))
            throw argument_error("arguments 'confidence_weight', 'semantic_weight', 'slope_weight', "
                                 "'elevation_weight' are " + std::to_string(confidence_weight) + ", " +
                                 std::to_string(semantic_weight) + ", " + std::to_string(slope_weight) + ", " +
                                 std::to_string(elevation_weight) + " but must be finite, >= 0 and not all 0");
    }

    /// The formula without the checks (for a caller that ran `check()` once on same-shape factors).
    template <class C, class P, class S, class E>
    VITA_INLINE auto formula(const C& confidence, const P& p, const S& r_slope, const E& r_elev) const
    {
        using B = backend_for_t<C>;
        const double total = confidence_weight + semantic_weight + slope_weight + elevation_weight;
        const auto semantic = B::mul(B::pow(confidence, confidence_weight / total), B::pow(p, semantic_weight / total));
        const auto geometric = B::mul(B::pow(B::sub(1.0, r_slope), slope_weight / total),
                                      B::pow(B::sub(1.0, r_elev), elevation_weight / total));
        return B::mul(semantic, geometric);
    }
};

}  // namespace vita::fusion
