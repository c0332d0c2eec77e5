#pragma once
/// @file
/// How well a predicted risk map recovers the world's true geometry: the rank correlation of the
/// risk with the true quantity (slope, or height above the local ground) and the IoU of the
/// predicted unsafe region with the true one.
///
/// Pseudo risk maps are on their own scale (the paper's \f$g^{\text{slope}}\f$ and
/// \f$g^{\text{elev}}\f$ of Sec. III-E are unitless), so both measures are invariant to monotone
/// rescaling: Spearman's ρ, and the IoU at the matched rate, where the predicted unsafe region
/// is the top-k risk pixels with k the number of truly unsafe pixels:
/// \f[ \mathrm{IoU} = \frac{|\hat U \cap U|}{|\hat U \cup U|},\quad U = \{p : q(p) \ge q_{\max}\},\quad
///     \hat U = \operatorname{top}_{|U|}(r). \f]
///
/// @code
/// auto a = vita::synth::agreement(slope_risk, truth.slope, 15.0, domain);  // a.spearman, a.iou
/// @endcode

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <vector>

#include <vita/core/check.hpp>

namespace vita::synth {

/// Agreement of a risk map with a true quantity over a domain of pixels.
struct risk_agreement
{
    double spearman = std::numeric_limits<double>::quiet_NaN();  ///< ρ in [−1, 1]; NaN if either side is constant
    double iou = std::numeric_limits<double>::quiet_NaN();       ///< at the matched rate; NaN if nothing is unsafe
    double unsafe_fraction = 0.0;                                ///< |U| / |domain|
    std::size_t pixels = 0;                                      ///< |domain|
};

namespace detail {

/// Ranks 1 … n with ties given their average rank.
inline std::vector<double> average_ranks(const std::vector<double>& v)
{
    std::vector<std::size_t> order(v.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b] || (v[a] == v[b] && a < b); });
    std::vector<double> rank(v.size());
    for (std::size_t i = 0; i < order.size();) {
        std::size_t j = i;
        while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]])
            ++j;
        const double r = 0.5 * static_cast<double>(i + j) + 1.0;
        for (std::size_t k = i; k <= j; ++k)
            rank[order[k]] = r;
        i = j + 1;
    }
    return rank;
}

inline double pearson(const std::vector<double>& a, const std::vector<double>& b)
{
    const double n = static_cast<double>(a.size());
    const double ma = std::accumulate(a.begin(), a.end(), 0.0) / n, mb = std::accumulate(b.begin(), b.end(), 0.0) / n;
    double sab = 0.0, saa = 0.0, sbb = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        sab += (a[i] - ma) * (b[i] - mb);
        saa += (a[i] - ma) * (a[i] - ma);
        sbb += (b[i] - mb) * (b[i] - mb);
    }
    return saa > 0.0 && sbb > 0.0 ? sab / std::sqrt(saa * sbb) : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace detail

/// Spearman's rank correlation of a and b (equal sizes, at least 2).
inline double spearman(const std::vector<double>& a, const std::vector<double>& b)
{
    check_arg(a.size() == b.size() && a.size() >= 2, "a, b", "must have one size of at least 2");
    return detail::pearson(detail::average_ranks(a), detail::average_ranks(b));
}

/// Agreement of `risk` with `truth` over the pixels where `domain` is non-zero and both are
/// finite; a pixel is truly unsafe when truth >= `unsafe_threshold`. All three have one size.
inline risk_agreement agreement(const std::vector<float>& risk, const std::vector<float>& truth, double unsafe_threshold,
                                const std::vector<std::uint8_t>& domain)
{
    check_arg(risk.size() == truth.size() && risk.size() == domain.size(), "risk, truth, domain",
              "must have one size, got " + std::to_string(risk.size()) + ", " + std::to_string(truth.size()) + " and " +
                  std::to_string(domain.size()));
    std::vector<double> r, q;
    for (std::size_t i = 0; i < risk.size(); ++i)
        if (domain[i] && std::isfinite(risk[i]) && std::isfinite(truth[i])) {
            r.push_back(risk[i]);
            q.push_back(truth[i]);
        }
    risk_agreement out;
    out.pixels = r.size();
    if (r.size() < 2)
        return out;
    out.spearman = spearman(r, q);
    std::size_t unsafe = 0;
    for (double v : q)
        unsafe += v >= unsafe_threshold;
    out.unsafe_fraction = static_cast<double>(unsafe) / static_cast<double>(q.size());
    if (unsafe == 0)
        return out;
    std::vector<std::size_t> order(r.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::nth_element(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(unsafe - 1), order.end(),
                     [&](std::size_t a, std::size_t b) { return r[a] > r[b] || (r[a] == r[b] && a < b); });
    std::size_t both = 0;
    for (std::size_t k = 0; k < unsafe; ++k)
        both += q[order[k]] >= unsafe_threshold;
    out.iou = static_cast<double>(both) / static_cast<double>(2 * unsafe - both);
    return out;
}

}  // namespace vita::synth
