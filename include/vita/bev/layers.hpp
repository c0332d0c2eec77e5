#pragma once
/// @file
/// The layers of a bird's-eye map: per cell the traversability T, its confidence C, the slope and
/// elevation risks and the number of observations, with unknown cells kept apart.
///
/// A cell is *known* when at least one pixel fell into it (`count > 0`). Unknown cells hold NaN in
/// every float layer, never 0: an unknown cell is not an untraversable one (T = 0), and every writer
/// keeps the two apart (Nav2's 255, the picture's gray). Layers are row-major (rows, cols), row 0
/// the lowest y (grid.hpp). A risk layer is empty when no risk was given for the frames.
///
/// @code
/// vita::bev::layers map = ...;
/// if (map.known(i) && map.traversability[i] < 0.5f) { /* an obstacle */ }
/// @endcode

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <vita/bev/grid.hpp>

namespace vita::bev {

/// The map layers on `grid` (see the file comment).
struct layers
{
    grid_spec grid;
    std::vector<float> traversability;   ///< T ∈ [0, 1]; NaN where unknown
    std::vector<float> confidence;       ///< C ∈ [0, 1]; NaN where unknown
    std::vector<float> slope_risk;       ///< R_slope ∈ [0, 1]; NaN where unknown; empty when not given
    std::vector<float> elevation_risk;   ///< R_elev ∈ [0, 1]; NaN where unknown; empty when not given
    std::vector<std::uint32_t> count;    ///< observations (pixels, or frames for an accumulated map)

    /// Unknown layers on `g`, with or without the risk layers.
    static layers unknown(const grid_spec& g, bool with_risks)
    {
        constexpr float nan = std::numeric_limits<float>::quiet_NaN();
        const auto n = static_cast<std::size_t>(g.cells());
        layers out{g, std::vector<float>(n, nan), std::vector<float>(n, nan), {}, {}, std::vector<std::uint32_t>(n, 0)};
        if (with_risks) {
            out.slope_risk.assign(n, nan);
            out.elevation_risk.assign(n, nan);
        }
        return out;
    }

    bool has_risks() const { return !slope_risk.empty(); }
    bool known(std::size_t i) const { return count[i] > 0; }
    std::size_t known_cells() const
    {
        std::size_t n = 0;
        for (auto c : count)
            n += c > 0;
        return n;
    }
};

}  // namespace vita::bev
