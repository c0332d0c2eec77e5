#pragma once
/// @file
/// Cell policies: how the several pixels that fall into one cell of one frame make the cell's
/// value. A cell policy is a struct with a per-cell state `cell` (value-initialised = empty), a
/// `const` `add(cell&, const observation&)` and a `const` `value(const cell&) -> observation`
/// (called only for a cell that received at least one pixel); `rasterise` counts the pixels itself.
///
/// - `confidence_weighted_mean` (the default): pixels vote with their confidence, as the fusion
///   policies trust a confident token more.
/// - `worst_case`: the least traversable pixel decides, as a costmap's obstacle layer marks a
///   cell lethal for one return; the conservative choice when a small obstacle must not be
///   averaged away by the ground around it.
///
/// @code
/// auto frame = vita::bev::rasterise(pixels, geometry, grid, vita::bev::worst_case{});
/// @endcode

#include <algorithm>

namespace vita::bev {

/// What one pixel (or one cell of a frame) says about the ground under it.
struct observation
{
    float traversability = 0;  ///< T ∈ [0, 1]
    float confidence = 1;      ///< C ∈ [0, 1]
    float slope_risk = 0;      ///< R_slope ∈ [0, 1] (0 when not given)
    float elevation_risk = 0;  ///< R_elev ∈ [0, 1] (0 when not given)
};

/// Confidence-weighted mean of the pixels of a cell.
///
/// \f[ T = \frac{\sum_i w_i T_i}{\sum_i w_i},\quad w_i = \max(C_i, w_{\min}),\qquad
///     C = \tfrac{1}{n}\textstyle\sum_i C_i, \f]
/// and R_slope, R_elev weighted as T. The floor \f$w_{\min}\f$ keeps a cell seen only by
/// zero-confidence pixels defined (their plain mean) instead of 0/0; the cell's C then says how
/// little that value is worth.
///
/// @code
/// vita::bev::confidence_weighted_mean policy{/*min_weight=*/1e-3f};
/// @endcode
struct confidence_weighted_mean
{
    float min_weight = 1e-3f;  ///< w_min > 0; the weight of a pixel of confidence 0. Read at every call

    struct cell
    {
        float weight = 0, traversability = 0, confidence = 0, slope_risk = 0, elevation_risk = 0, pixels = 0;
    };

    void add(cell& s, const observation& o) const
    {
        const float w = std::max(o.confidence, min_weight);
        s.weight += w;
        s.traversability += w * o.traversability;
        s.slope_risk += w * o.slope_risk;
        s.elevation_risk += w * o.elevation_risk;
        s.confidence += o.confidence;
        s.pixels += 1;
    }

    observation value(const cell& s) const
    {
        return {s.traversability / s.weight, s.confidence / s.pixels, s.slope_risk / s.weight, s.elevation_risk / s.weight};
    }
};

/// The worst pixel of a cell: \f$T = \min_i T_i\f$, C the confidence of that pixel (the evidence
/// behind the value kept; the first one on ties), \f$R = \max_i R_i\f$ for each risk.
///
/// @code
/// vita::bev::worst_case policy;
/// @endcode
struct worst_case
{
    struct cell
    {
        float traversability = 2, confidence = 0, slope_risk = 0, elevation_risk = 0;
    };

    void add(cell& s, const observation& o) const
    {
        if (o.traversability < s.traversability) {
            s.traversability = o.traversability;
            s.confidence = o.confidence;
        }
        s.slope_risk = std::max(s.slope_risk, o.slope_risk);
        s.elevation_risk = std::max(s.elevation_risk, o.elevation_risk);
    }

    observation value(const cell& s) const { return {s.traversability, s.confidence, s.slope_risk, s.elevation_risk}; }
};

}  // namespace vita::bev
