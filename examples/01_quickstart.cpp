// Quickstart: ViTA's inference post-processing on a small synthetic scene held in memory.
//
// The scene is a path (traversable, label 1) whose right edge is ambiguous, with a rock on it, and
// off-path terrain (label 0); the top rows are unlabelled (255). Three mask tokens — conservative,
// neutral, aggressive — agree far from the edge and disagree near it, exactly the pattern PDT
// trains for; two geometric maps flag the rock (elevation) and a steep bank (slope). The program
// runs the paper's post-processing (P, variance, C, T), prints statistics per region, a map of T
// and the metrics of P and T against the label, and checks the fused pass against the generic one.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include <vita/backend/eigen.hpp>
#include <vita/vita.hpp>

namespace {

constexpr Eigen::Index H = 48, W = 64, K = 3;
using map_t = Eigen::Tensor<float, 2, Eigen::RowMajor>;
using stack_t = Eigen::Tensor<float, 3, Eigen::RowMajor>;

bool on_rock(Eigen::Index r, Eigen::Index c) { return std::hypot(r - 36.0, c - 14.0) < 5.0; }
bool on_bank(Eigen::Index r, Eigen::Index c) { return r >= 12 && c >= 50; }

struct scene
{
    stack_t semantic{K, H, W};   // mask-token logits M_k
    stack_t geometric{2, H, W};  // slope and elevation risk logits
    map_t label{H, W};           // 1 path, 0 off-path, 255 unlabelled
};

scene make_scene()
{
    scene s;
    const std::array<float, K> perspective{-3.f, 0.f, 3.f};  // con, neu, agg: the tokens' bias
    for (Eigen::Index r = 0; r < H; ++r)
        for (Eigen::Index c = 0; c < W; ++c) {
            const bool path = r >= 12 && c < 40 && !on_rock(r, c);
            s.label(r, c) = r < 6 ? 255.f : path ? 1.f : 0.f;
            // The semantic evidence: +6 deep inside the path, −6 far off it, 0 at its right edge.
            const float evidence = r < 12 ? -6.f : std::clamp(0.75f * static_cast<float>(40 - c), -6.f, 6.f);
            for (Eigen::Index k = 0; k < K; ++k)
                s.semantic(k, r, c) = evidence + perspective[k];
            s.geometric(0, r, c) = on_bank(r, c) ? 2.f : -5.f;  // slope
            s.geometric(1, r, c) = on_rock(r, c) ? 4.f : -5.f;  // elevation
        }
    return s;
}

struct summary
{
    double mean = 0, min = 1e300, max = -1e300;
    int n = 0;
};

template <class Pick>
summary stats(const map_t& m, Pick pick)
{
    summary s;
    for (Eigen::Index r = 0; r < H; ++r)
        for (Eigen::Index c = 0; c < W; ++c)
            if (pick(r, c)) {
                const double v = m(r, c);
                s.mean += v;
                s.min = std::min(s.min, v);
                s.max = std::max(s.max, v);
                ++s.n;
            }
    s.mean /= std::max(s.n, 1);
    return s;
}

void print_metrics(const char* name, const map_t& score, const map_t& label)
{
    vita::metrics::confusion at_half;  // τ = 0.5, ignore 255
    at_half.add(score, label);
    vita::metrics::pr_curve sweep;     // 101 thresholds
    sweep.add(score, label);
    const auto s = at_half.scores();
    std::printf("  %-24s IoU %5.1f%%  precision %5.1f%%  recall %5.1f%%  AP %5.1f%%\n", name, 100 * s.iou,
                100 * s.precision, 100 * s.recall, 100 * sweep.average_precision());
}

}  // namespace

int main()
{
    const scene s = make_scene();
    const vita::pipeline::postprocess<> post;  // variance, ε = 1e-6, α = 0.7, conservative product
    const auto out = post(s.semantic, s.geometric);

    std::printf("ViTA post-processing of a %ldx%ld scene with K = %ld tokens (alpha = %.1f)\n\n", long(H), long(W),
                long(K), post.confidence.alpha);
    std::printf("  %-28s %8s %8s %8s %8s %8s\n", "region", "pixels", "mean P", "mean var", "mean C", "mean T");
    const struct
    {
        const char* name;
        bool (*pick)(Eigen::Index, Eigen::Index);
    } regions[] = {
        {"clear path", [](Eigen::Index r, Eigen::Index c) { return r >= 12 && c < 32 && !on_rock(r, c); }},
        {"ambiguous edge (cols 34-45)", [](Eigen::Index r, Eigen::Index c) { return r >= 12 && c >= 34 && c < 46 && !on_bank(r, c); }},
        {"off-path", [](Eigen::Index r, Eigen::Index c) { return r < 12 || (c >= 46 && !on_bank(r, c)); }},
        {"rock (elevation risk)", [](Eigen::Index r, Eigen::Index c) { return on_rock(r, c); }},
        {"steep bank (slope risk)", [](Eigen::Index r, Eigen::Index c) { return on_bank(r, c); }},
    };
    for (const auto& g : regions) {
        const auto p = stats(out.probability, g.pick), v = stats(out.uncertainty, g.pick);
        const auto c = stats(out.confidence, g.pick), t = stats(out.traversability, g.pick);
        std::printf("  %-28s %8d %8.3f %8.4f %8.3f %8.3f\n", g.name, p.n, p.mean, v.mean, c.mean, t.mean);
    }
    const auto c_all = stats(out.confidence, [](auto, auto) { return true; });
    std::printf("\n  C ranges over [%.3f, %.3f]; the paper's bound is [1 - alpha, 1] = [%.3f, 1]\n", c_all.min, c_all.max,
                1 - post.confidence.alpha);

    std::printf("\nT (rows 0-47 by 4, columns 0-63 by 2; ' ' = 0 ... '@' = 1):\n");
    const char* shades = " .:-=+*#%@";
    for (Eigen::Index r = 0; r < H; r += 4) {
        std::printf("  |");
        for (Eigen::Index c = 0; c < W; c += 2)
            std::putchar(shades[std::min(9, static_cast<int>(out.traversability(r, c) * 10))]);
        std::printf("|\n");
    }

    std::printf("\nMetrics against the label at tau = 0.5 (AP over the continuous score):\n");
    print_metrics("P (semantic mean)", out.probability, s.label);
    print_metrics("T (fused score)", out.traversability, s.label);

    // The fused two-pass host loop runs the same policy objects pixel by pixel.
    const auto fast = post.fused(s.semantic.data(), s.geometric.data(), {K, H, W});
    double diff = 0;
    for (Eigen::Index i = 0; i < H * W; ++i)
        diff = std::max(diff, static_cast<double>(std::abs(fast.traversability[i] - out.traversability.data()[i])));
    std::printf("\nfused pass vs generic: max |dT| = %.2g\n", diff);
    return diff < 1e-5 ? 0 : 1;
}
