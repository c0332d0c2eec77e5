#pragma once
// `vita synth --evaluate`: the geometric pseudo-labels of vita::geometry (paper Sec. III-E) computed
// on each scene's simulated teacher depth, scored against the world's true slope and height
// above the local ground (vita/synth/agreement.hpp), and a figure like the paper's Fig. 3:
// image, semantic label, slope risk, elevation risk and the fused traversability score.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <vita/backend/scalar.hpp>
#include <vita/cv/colormap.hpp>
#include <vita/cv/panel.hpp>
#include <vita/fusion/conservative_product.hpp>
#include <vita/geometry/pseudo_labels.hpp>
#include <vita/synth/agreement.hpp>
#include <vita/synth/dataset.hpp>

#include "synth_io.hpp"

namespace vita::app {

/// Pseudo risk maps of one scene and the traversability score fused from them.
struct geometry_maps
{
    std::vector<float> slope, elevation, valid;  ///< (H, W), as vita::geometry returns them
    std::vector<float> score;                    ///< conservative_product(C = 1, P = class remapping, R_slope, R_elev)
};

/// The paper's pseudo-labels (pseudo-3D points, least-squares ground plane over the class
/// remapping's traversable pixels, β = 3) on the teacher's relative inverse depth.
inline geometry_maps pseudo_geometry(const synth::sample& s)
{
    const synth::frame& f = s.truth;
    const geometry::paper_pseudo_labeler labeler{geometry::depth_kind::inverse_depth};
    const auto r = labeler(geometry::image_view<const float>{s.teacher.inverse_depth.data(), f.height, f.width},
                           geometry::image_view<const std::uint8_t>{s.traversable.data(), f.height, f.width});
    geometry_maps m{r.slope.values, r.elevation.values, r.valid.values, std::vector<float>(f.pixels())};
    const fusion::conservative_product fuse;
    for (std::size_t i = 0; i < f.pixels(); ++i)
        m.score[i] = fuse(1.0f, static_cast<float>(s.traversable[i]), m.slope[i], m.elevation[i]);
    return m;
}

/// How well one scene's pseudo risk maps recover its true geometry.
struct scene_evaluation
{
    std::string split;
    synth::risk_agreement slope, elevation;
};

/// Scores the maps over the pixels with a surface (not sky) and valid pseudo-labels; unsafe means
/// slope >= max_slope_deg, or height above the local ground >= max_elevation.
inline scene_evaluation evaluate(const synth::sample& s, const geometry_maps& m, const synth::evaluation_policy& policy)
{
    std::vector<std::uint8_t> domain(s.truth.pixels());
    for (std::size_t i = 0; i < domain.size(); ++i)
        domain[i] = s.truth.depth[i] > 0.0f && m.valid[i] > 0.5f;
    return {s.record.ticket.split, synth::agreement(m.slope, s.truth.slope, policy.max_slope_deg, domain),
            synth::agreement(m.elevation, s.truth.elevation, policy.max_elevation, domain)};
}

/// One row per scene: image, semantic label, slope risk, elevation risk, traversability score
/// (risks and score in turbo over [0, 1]; the slope risk over [0, its 98th percentile]).
inline bgr_image geometry_figure(const std::vector<std::pair<const synth::sample*, const geometry_maps*>>& rows)
{
    std::vector<bgr_image> panels;
    for (const auto& [s, m] : rows) {
        const synth::frame& f = s->truth;
        const cv::image_extent e{f.height, f.width, 1};
        panels.push_back(cv::compose_panel({{scene_caption(s->record), rgb_tile(f)},
                                            {"semantic label", semantic_tile(f)},
                                            {"slope risk (pseudo)", stretched_tile(m->slope, f.width, f.height)},
                                            {"elevation risk (pseudo)", cv::colorize(m->elevation.data(), e, 0.0, 1.0)},
                                            {"traversability score", cv::colorize(m->score.data(), e, 0.0, 1.0)},
                                            {"evaluation label", mask_tile(f, s->evaluation)}},
                                           0, std::max(18, f.height / 12)));
    }
    return stack_rows(panels);
}

}  // namespace vita::app
