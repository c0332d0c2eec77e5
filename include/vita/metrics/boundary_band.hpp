#pragma once
/// @file
/// Where a per-pixel map is high: its mean in a band around the label boundaries against its mean
/// elsewhere. The paper's Fig. 4 argues that PDT's inter-token variance concentrates at ambiguous
/// terrain boundaries while WTA's is unreliable and aMCL's near zero; this is the number behind
/// that picture (`vita diversity` prints it for several models).

#include <cstdint>
#include <optional>
#include <vector>

#include <vita/backend/backend.hpp>
#include <vita/core/check.hpp>
#include <vita/metrics/detail/labelled_pixels.hpp>

namespace vita::metrics {

/// Parameters of `boundary_band`.
struct boundary_band_options
{
    /// Half-width w ≥ 0 of the band in pixels (Chebyshev distance to the nearest boundary pixel;
    /// w = 0 keeps the boundary pixels only). Default 3: at the 128² of the synthetic main job that
    /// is ±2.3 % of the image, about the ±1.2 % boundary shift of its simulated annotators plus the
    /// 1/4-resolution of the mask logits (4 px).
    int width = 3;
    int ignore_label = 255;  ///< labels with this value belong to neither set
};

/// The mean of a map in the boundary band and outside it, and the pixel counts of each set.
struct band_means
{
    double band = 0, elsewhere = 0;
    std::int64_t band_pixels = 0, elsewhere_pixels = 0;
    std::int64_t images = 0;

    /// band / elsewhere; none when a set is empty or the mean elsewhere is 0 (a map that is 0
    /// off the boundaries has no finite ratio).
    std::optional<double> ratio() const
    {
        if (band_pixels == 0 || elsewhere_pixels == 0 || elsewhere == 0)
            return std::nullopt;
        return band / elsewhere;
    }
};

/// The band of one (H, W) label map, row-major: 1 for a labelled pixel whose Chebyshev distance
/// to a boundary pixel is at most `width`. A boundary pixel is a labelled pixel (0 or 1) with a
/// 4-neighbour labelled with the other value; `ignore` pixels are neither boundary nor band (an
/// unlabelled region is not a class edge). Linear in H·W for any width (separable running counts).
inline std::vector<std::uint8_t> boundary_band_mask(const double* label, std::int64_t height, std::int64_t width_px,
                                                    int width, int ignore)
{
    check_arg(width >= 0, "width", "must be >= 0");
    const auto at = [&](std::int64_t y, std::int64_t x) { return label[y * width_px + x]; };
    const auto labelled = [&](double v) { return v != ignore; };
    std::vector<std::int32_t> edge(static_cast<std::size_t>(height * width_px), 0);
    for (std::int64_t y = 0; y < height; ++y)
        for (std::int64_t x = 0; x < width_px; ++x) {
            const double v = at(y, x);
            if (!labelled(v))
                continue;
            const bool differs = (x > 0 && labelled(at(y, x - 1)) && at(y, x - 1) != v) ||
                                 (x + 1 < width_px && labelled(at(y, x + 1)) && at(y, x + 1) != v) ||
                                 (y > 0 && labelled(at(y - 1, x)) && at(y - 1, x) != v) ||
                                 (y + 1 < height && labelled(at(y + 1, x)) && at(y + 1, x) != v);
            edge[static_cast<std::size_t>(y * width_px + x)] = differs ? 1 : 0;
        }
    // A square dilation by w is a dilation of the rows then of the columns, each a window count.
    const auto dilate = [width](std::vector<std::int32_t>& m, std::int64_t lines, std::int64_t length,
                                std::int64_t line_stride, std::int64_t step) {
        std::vector<std::int32_t> prefix(static_cast<std::size_t>(length + 1));
        for (std::int64_t l = 0; l < lines; ++l) {
            const auto idx = [&](std::int64_t i) { return static_cast<std::size_t>(l * line_stride + i * step); };
            for (std::int64_t i = 0; i < length; ++i)
                prefix[static_cast<std::size_t>(i + 1)] = prefix[static_cast<std::size_t>(i)] + m[idx(i)];
            for (std::int64_t i = 0; i < length; ++i) {
                const std::int64_t lo = i - width < 0 ? 0 : i - width;
                const std::int64_t hi = i + width + 1 > length ? length : i + width + 1;
                m[idx(i)] = prefix[static_cast<std::size_t>(hi)] - prefix[static_cast<std::size_t>(lo)] > 0 ? 1 : 0;
            }
        }
    };
    dilate(edge, height, width_px, width_px, 1);
    dilate(edge, width_px, height, 1, width_px);
    std::vector<std::uint8_t> band(edge.size());
    for (std::size_t i = 0; i < band.size(); ++i)
        band[i] = edge[i] != 0 && labelled(label[i]) ? 1 : 0;
    return band;
}

/// Accumulates a map (for example the inter-token variance p_var) against labels, image by image
/// or batch by batch, and gives its mean in the boundary band and elsewhere:
/// \f[ \bar u_{band} = \frac{\sum_{i \in band} u_i}{|band|},\qquad
///     \bar u_{else} = \frac{\sum_{i \notin band,\ y_i \ne ignore} u_i}{|\{i \notin band,\ y_i \ne ignore\}|} \f]
/// pooled over all images (sums in double). Shapes: (H, W) or (B, H, W), map and labels alike, of
/// any backend; labels 0, 1 or `ignore_label`; labelled map values finite (else
/// `vita::argument_error`, as the other metrics).
///
/// @code
/// vita::metrics::boundary_band band({/*width=*/3});
/// band.add(p_var, label);                 // per image or batch
/// auto m = band.means();                  // m.band, m.elsewhere, m.ratio()
/// @endcode
class boundary_band
{
public:
    explicit boundary_band(boundary_band_options options = {}) : options_(options)
    {
        check_arg(options_.width >= 0, "width", "must be >= 0");
    }

    template <class Map, class Target>
    void add(const Map& map, const Target& target)
    {
        const auto in = detail::read_labelled(map, target, options_.ignore_label);
        const shape_t s = backend_for_t<Map>::shape(map);
        const std::int64_t h = s[s.size() - 2], w = s[s.size() - 1];
        for (std::int64_t b = 0; b < in.images; ++b) {
            const auto offset = static_cast<std::size_t>(b * in.pixels);
            const auto band = boundary_band_mask(in.target.data() + offset, h, w, options_.width, options_.ignore_label);
            for (std::size_t i = 0; i < band.size(); ++i) {
                if (in.target[offset + i] == options_.ignore_label)
                    continue;
                if (band[i]) {
                    band_sum_ += in.score[offset + i];
                    ++means_.band_pixels;
                } else {
                    else_sum_ += in.score[offset + i];
                    ++means_.elsewhere_pixels;
                }
            }
            ++means_.images;
        }
    }

    band_means means() const
    {
        band_means m = means_;
        m.band = m.band_pixels > 0 ? band_sum_ / static_cast<double>(m.band_pixels) : 0.0;
        m.elsewhere = m.elsewhere_pixels > 0 ? else_sum_ / static_cast<double>(m.elsewhere_pixels) : 0.0;
        return m;
    }

    const boundary_band_options& options() const { return options_; }

private:
    boundary_band_options options_;
    band_means means_;
    double band_sum_ = 0, else_sum_ = 0;
};

}  // namespace vita::metrics
