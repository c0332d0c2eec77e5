// A user-defined fusion policy plugged into the post-processing without touching the library.
//
// A fusion policy is any struct with a const call operator T = f(confidence, p, r_slope, r_elev)
// written with the backend's primitives (B = vita::backend_for_t<...>). Written once, it runs on
// Eigen, xtensor and LibTorch tensors and, through the scalar backend, pixel by pixel inside the
// fused host pass. This one is a hard hazard veto: any risk above a limit makes the pixel
// non-traversable, otherwise the paper's semantic score C·P is kept.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include <vita/backend/eigen.hpp>
#include <vita/vita.hpp>

namespace my_robot {

/// T = C·P where max(R_slope, R_elev) <= max_risk, else 0.
struct hazard_veto
{
    double max_risk = 0.3;  ///< the largest tolerated geometric risk, in [0, 1]

    template <class C, class P, class S, class E>
    auto operator()(const C& confidence, const P& p, const S& r_slope, const E& r_elev) const
    {
        using B = vita::backend_for_t<C>;
        const auto vetoed = B::greater(B::maximum(r_slope, r_elev), max_risk);  // 1 where too risky
        return B::mul(B::mul(confidence, p), B::sub(1.0, vetoed));
    }
};

}  // namespace my_robot

int main()
{
    constexpr Eigen::Index K = 3, H = 4, W = 6;
    // Every pixel confidently traversable; the geometric risk rises from left to right.
    Eigen::Tensor<double, 3, Eigen::RowMajor> semantic(K, H, W), geometric(2, H, W);
    semantic.setConstant(4.0);
    for (Eigen::Index r = 0; r < H; ++r)
        for (Eigen::Index c = 0; c < W; ++c) {
            geometric(0, r, c) = -4.0 + 1.2 * static_cast<double>(c);  // slope risk σ(·): 0.02 … 0.83
            geometric(1, r, c) = -6.0;                                 // flat ground
        }

    const vita::pipeline::postprocess<> paper;                                             // conservative product
    const vita::pipeline::postprocess<vita::uncertainty::variance, my_robot::hazard_veto> mine;  // the same, with the veto
    const auto a = paper(semantic, geometric);
    const auto b = mine(semantic, geometric);
    const auto fused = mine.fused(semantic.data(), geometric.data(), {K, H, W});

    std::printf("slope risk   paper T   veto T   veto T (fused)\n");
    bool same = true;
    for (Eigen::Index c = 0; c < W; ++c) {
        const double risk = 1 / (1 + std::exp(-geometric(0, 0, c)));
        std::printf("  %6.3f     %6.3f   %6.3f   %6.3f\n", risk, a.traversability(0, c), b.traversability(0, c),
                    fused.traversability[c]);
        same = same && std::abs(fused.traversability[c] - b.traversability(0, c)) < 1e-12;
    }
    // The policy is an ordinary value: its parameter is read at every call.
    my_robot::hazard_veto strict{0.1};
    std::printf("\none pixel, C = 0.9, P = 0.8, R_slope = 0.2: veto(0.3) = %.2f, veto(0.1) = %.2f\n",
                my_robot::hazard_veto{}(0.9, 0.8, 0.2, 0.0), strict(0.9, 0.8, 0.2, 0.0));
    std::printf("fused pass %s the generic one\n", same ? "matches" : "DIFFERS FROM");
    return same ? 0 : 1;
}
