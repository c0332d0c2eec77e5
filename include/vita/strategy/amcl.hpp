#pragma once
/// @file
/// Annealed multiple choice learning: soft winner-takes-all with a temperature.

#include <limits>

#include <vita/backend/backend.hpp>
#include <vita/core/check.hpp>
#include <vita/strategy/weighting.hpp>

namespace vita::strategy {

/// Annealed MCL: Boltzmann weights over the per-hypothesis losses, detached from the graph.
///
/// \f[ w_{bk} = \mathrm{sg}\Big[\frac{e^{-L_{bk}/T}}{\sum_j e^{-L_{bj}/T}}\Big],\qquad
///     \mathcal L = \frac1B\sum_b\sum_k w_{bk}\,L_{bk}. \f]
/// T → 0 gives `wta`, T → ∞ the mean over hypotheses. The softmin is evaluated after subtracting
/// the per-image minimum, so no exponent overflows at small T. At T = 0, and below `wta_below`,
/// the weights are the hard WTA one-hot (the end of an annealing schedule).
/// Paper: the soft-WTA baseline that PDT is compared with (Related Works; Fig. fig:pdt b).
///
/// Parameters (read at every call; anneal `temperature` with a `schedule::` policy):
/// `temperature` = 1 (≥ 0; 0 is hard WTA); `wta_below` = 0 (switch only at T = 0).
///
/// Shapes: (B, K) → a 0-d value.
///
/// @code
/// vita::strategy::schedule::exponential anneal{/*t0=*/1.0, /*rate=*/0.9, /*floor=*/1e-3};
/// auto total = vita::strategy::amcl{anneal(epoch)}(per_hypothesis_losses);
/// @endcode
/// @code
/// @inproceedings{amcl, title = {Annealed Multiple Choice Learning: Overcoming Limitations of Winner-Takes-All
///   with Annealing}, author = {Perera, D. and Letzelter, V. and Mariotte, T. and Cort{\'e}s, A. and Chen, M. and
///   Essid, S. and Richard, G.}, booktitle = {NeurIPS}, year = {2024}}
/// @endcode
struct amcl_weights
{
    double temperature = 1.0;  ///< T ≥ 0 (0: hard WTA)
    double wta_below = 0.0;    ///< use hard WTA weights when T < wta_below

    template <class X>
    auto weights(const X& per_hypothesis) const
    {
        using B = backend_for_t<X>;
        check_at_least(temperature, 0.0, "temperature");
        check_at_least(wta_below, 0.0, "wta_below");
        if (temperature == 0.0 || temperature < wta_below)
            return B::eval(B::one_hot_argmin(per_hypothesis, 1));
        const auto lowest = B::expand(B::min(per_hypothesis, 1), 1, per_hypothesis);
        const auto e = B::exp(B::div(B::sub(lowest, per_hypothesis), temperature));
        return B::eval(B::div(e, B::expand(B::sum(e, 1), 1, per_hypothesis)));
    }
};

/// The user-facing strategy (see amcl_weights for the formula and parameters).
using amcl = hypothesis_weighting<amcl_weights>;

}  // namespace vita::strategy
