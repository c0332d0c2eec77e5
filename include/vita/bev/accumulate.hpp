#pragma once
/// @file
/// Accumulation of frames into a map over time: an update policy per cell, decay of old evidence
/// and a rolling window that moves with the robot.
///
/// Each frame is rasterised into the map's current grid (`map.grid()`, a world-fixed frame) and
/// added with `map.add(frame)`. Per cell and frame with value \f$(T_f, C_f)\f$ and weight
/// \f$w_f = \max(C_f, w_{\min})\f$, the map first decays every cell by λ (`decay`) and then
/// updates the observed cells:
/// - `confidence_weighted` (the default): \f$W \leftarrow \lambda W + w_f,\quad
///   T \leftarrow (\lambda W_{\text{old}} T + w_f T_f)/W\f$, the running confidence-weighted mean;
///   decay weighs recent frames more without moving the value of an unobserved cell.
/// - `log_odds`: \f$L \leftarrow \operatorname{clamp}(\lambda L + w_f\,\operatorname{logit}(T_f),\ \pm L_{\max})\f$,
///   \f$T = \sigma(L)\f$ (the occupancy-grid update of Thrun, Burgard and Fox, *Probabilistic
///   Robotics*, ch. 9, with T as the inverse sensor model and confidence as its weight); agreeing
///   frames make a cell more certain, and decay pulls an unobserved cell back towards T = ½.
///
/// For both, R_slope and R_elev are running weighted means as T of the first, and the map's
/// C is the decayed mean of the frames' confidences, \f$\sum\lambda^{a}C_f/\sum\lambda^{a}\f$
/// (a the frame's age); `count` is the number of frames that observed the cell (not decayed: a
/// cell stays known once seen).
///
/// The rolling window (`recentre(x, y)`) shifts the grid by whole cells so that (x, y) lies in
/// its centre cell: cells that leave the window are forgotten, those that enter it are unknown;
/// cells are never resampled, so the map is the same as a world-fixed grid over the window.
///
/// @code
/// vita::bev::bev_map<> map{{vita::bev::grid_spec::centred(40, 40, 0.1), /*decay=*/0.99}};
/// map.recentre(pose.translation.x, pose.translation.y);
/// map.add(vita::bev::rasterise(pixels, {k, extrinsics, pose}, map.grid()));
/// @endcode

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include <vita/bev/cell_policy.hpp>
#include <vita/bev/grid.hpp>
#include <vita/bev/layers.hpp>
#include <vita/core/check.hpp>

namespace vita::bev {

/// The running state of one cell of a map (the meaning of `value` is the update policy's).
struct map_cell
{
    float value = 0;           ///< T for `confidence_weighted`, L for `log_odds`
    float weight = 0;          ///< W = Σ λ^a w_f
    float slope_risk = 0;      ///< running weighted mean
    float elevation_risk = 0;  ///< running weighted mean
    float confidence = 0;      ///< Σ λ^a C_f
    float frames = 0;          ///< Σ λ^a (the decayed frame count)
    std::uint32_t count = 0;   ///< frames that observed the cell
};

/// The running confidence-weighted mean of T (see the file comment).
///
/// @code
/// vita::bev::bev_map<vita::bev::confidence_weighted> map{{grid}};
/// @endcode
struct confidence_weighted
{
    /// Folds in a frame's T of weight w; `weight` is already decayed and not yet increased.
    void update(map_cell& s, float t, float w) const { s.value = (s.weight * s.value + w * t) / (s.weight + w); }
    void decay(map_cell&, float) const {}
    float traversability(const map_cell& s) const { return s.value; }
};

/// The clamped log-odds update (see the file comment).
///
/// @code
/// vita::bev::bev_map<vita::bev::log_odds> map{{grid}};   // L_max = 6, T clamped to [0.01, 0.99]
/// @endcode
struct log_odds
{
    /// L_max > 0: |L| ≤ 6 keeps T in [0.0025, 0.9975], so that about six confident contrary frames
    /// can flip a cell (a moved obstacle), however long it was seen before.
    float max_log_odds = 6.0f;
    /// ε ∈ (0, ½): T_f is clamped to [ε, 1 − ε] before the logit, so one frame with T = 0 or 1
    /// (a binary label) adds at most logit(1 − ε) ≈ 4.6 instead of ∞.
    float clamp = 0.01f;

    void update(map_cell& s, float t, float w) const
    {
        const float p = std::clamp(t, clamp, 1.0f - clamp);
        s.value = std::clamp(s.value + w * std::log(p / (1.0f - p)), -max_log_odds, max_log_odds);
    }
    void decay(map_cell& s, float lambda) const { s.value *= lambda; }
    float traversability(const map_cell& s) const { return 1.0f / (1.0f + std::exp(-s.value)); }
};

/// The options of a `bev_map`.
struct map_options
{
    grid_spec grid = grid_spec::centred(40, 40, 0.05);  ///< the initial window (world frame)
    /// λ ∈ (0, 1] per added frame; 1 = no decay. 0.99: evidence halves after 69 frames (7 s at
    /// 10 Hz), so a moved obstacle or a drifted pose fades within seconds while a cell seen for a
    /// second still holds its value.
    double decay = 0.99;
    double min_weight = 1e-3;  ///< w_min > 0, the weight of a frame of confidence 0 (as `confidence_weighted_mean`)
};

/// A map accumulated over frames (see the file comment).
template <class Update = confidence_weighted>
class bev_map
{
public:
    explicit bev_map(const map_options& o = {}, const Update& update = {}) : options_(o), update_(update)
    {
        check(o.grid);
        check_arg(o.decay > 0 && o.decay <= 1, "decay", "is " + std::to_string(o.decay) + " but must be in (0, 1]");
        check_greater(o.min_weight, 0.0, "min_weight");
        cells_.assign(static_cast<std::size_t>(o.grid.cells()), map_cell{});
    }

    const grid_spec& grid() const { return options_.grid; }
    const std::vector<map_cell>& cells() const { return cells_; }

    /// Moves the window by whole cells so that (x, y) lies in its centre cell (see the file comment).
    void recentre(double x, double y)
    {
        check_arg(std::isfinite(x) && std::isfinite(y), "x, y", "must be finite");
        grid_spec& g = options_.grid;
        const auto shift = [&](double p, double origin, std::int64_t n) {
            return static_cast<std::int64_t>(std::floor((p - origin) / g.resolution)) - n / 2;
        };
        const std::int64_t dc = shift(x, g.origin_x, g.cols), dr = shift(y, g.origin_y, g.rows);
        if (dc == 0 && dr == 0)
            return;
        std::vector<map_cell> moved(cells_.size());
        for (std::int64_t r = 0; r < g.rows; ++r) {
            const std::int64_t from = r + dr;
            if (from < 0 || from >= g.rows)
                continue;
            for (std::int64_t c = 0; c < g.cols; ++c) {
                const std::int64_t fc = c + dc;
                if (fc >= 0 && fc < g.cols)
                    moved[static_cast<std::size_t>(r * g.cols + c)] = cells_[static_cast<std::size_t>(from * g.cols + fc)];
            }
        }
        cells_.swap(moved);
        g.origin_x += static_cast<double>(dc) * g.resolution;
        g.origin_y += static_cast<double>(dr) * g.resolution;
    }

    /// Decays the map and folds in one rasterised frame on `grid()`. Throws `vita::argument_error`
    /// when the frame lies on another grid.
    void add(const layers& frame)
    {
        check_arg(frame.grid == options_.grid, "frame", "lies on another grid than the map's: rasterise it into map.grid()");
        const auto lambda = static_cast<float>(options_.decay);
        const auto min_weight = static_cast<float>(options_.min_weight);
        const bool risks = frame.has_risks();
        for (std::size_t k = 0; k < cells_.size(); ++k) {
            map_cell& s = cells_[k];
            if (s.count == 0 && frame.count[k] == 0)
                continue;
            if (lambda != 1.0f) {
                s.weight *= lambda;
                s.confidence *= lambda;
                s.frames *= lambda;
                update_.decay(s, lambda);
            }
            if (frame.count[k] == 0)
                continue;
            const float c = frame.confidence[k], w = std::max(c, min_weight);
            update_.update(s, frame.traversability[k], w);
            if (risks) {
                s.slope_risk = (s.weight * s.slope_risk + w * frame.slope_risk[k]) / (s.weight + w);
                s.elevation_risk = (s.weight * s.elevation_risk + w * frame.elevation_risk[k]) / (s.weight + w);
            }
            s.weight += w;
            s.confidence += c;
            s.frames += 1;
            ++s.count;
            has_risks_ = has_risks_ || risks;
        }
    }

    /// The map's layers (T, C, the risks when frames carried them, count; NaN where unknown).
    layers snapshot() const
    {
        layers out = layers::unknown(options_.grid, has_risks_);
        for (std::size_t k = 0; k < cells_.size(); ++k) {
            const map_cell& s = cells_[k];
            if (s.count == 0)
                continue;
            out.traversability[k] = update_.traversability(s);
            out.confidence[k] = s.frames > 0 ? s.confidence / s.frames : 0.0f;  // 0 once λ^a underflows
            out.count[k] = s.count;
            if (has_risks_) {
                out.slope_risk[k] = s.slope_risk;
                out.elevation_risk[k] = s.elevation_risk;
            }
        }
        return out;
    }

private:
    map_options options_;
    Update update_;
    std::vector<map_cell> cells_;
    bool has_risks_ = false;
};

}  // namespace vita::bev
