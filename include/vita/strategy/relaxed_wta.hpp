#pragma once
/// @file
/// Relaxed winner-takes-all (Rupprecht et al., 2017).

#include <vita/backend/backend.hpp>
#include <vita/core/check.hpp>
#include <vita/strategy/weighting.hpp>

namespace vita::strategy {

/// Relaxed WTA: the winner gets weight 1 − ε, every other hypothesis ε/(K − 1).
///
/// \f[ w_{bk} = \mathrm{sg}\Big[(1-\epsilon)\,\mathbb 1_{k=k^*_b} + \tfrac{\epsilon}{K-1}\,\mathbb 1_{k\ne k^*_b}\Big],
///     \qquad k^*_b = \arg\min_j L_{bj}. \f]
/// ε = 0 is `wta`; ε = (K−1)/K weights all hypotheses equally (the mean).
///
/// Parameter: `epsilon` = 0.05, in [0, 1]. Shapes: (B, K) with K ≥ 2 → a 0-d value.
///
/// @code
/// auto total = vita::strategy::relaxed_wta{/*epsilon=*/0.1}(per_hypothesis_losses);
/// @endcode
/// @code
/// @inproceedings{rwta, title = {Learning in an Uncertain World: Representing Ambiguity Through Multiple
///   Hypotheses}, author = {Rupprecht, C. and Laina, I. and DiPietro, R. and Baust, M. and Tombari, F. and
///   Navab, N. and Hager, G. D.}, booktitle = {ICCV}, year = {2017}}
/// @endcode
struct relaxed_wta_weights
{
    double epsilon = 0.05;  ///< weight moved from the winner to the others, in [0, 1]

    template <class X>
    auto weights(const X& per_hypothesis) const
    {
        using B = backend_for_t<X>;
        detail::check_losses(per_hypothesis, 2);
        check_arg(epsilon >= 0.0 && epsilon <= 1.0, "epsilon", "must be in [0, 1]");
        const double k = static_cast<double>(B::shape(per_hypothesis)[1]);
        const double others = epsilon / (k - 1.0);
        return B::add(B::mul(B::one_hot_argmin(per_hypothesis, 1), 1.0 - epsilon - others), others);
    }
};

/// The user-facing strategy (see relaxed_wta_weights for the formula and parameters).
using relaxed_wta = hypothesis_weighting<relaxed_wta_weights>;

}  // namespace vita::strategy
