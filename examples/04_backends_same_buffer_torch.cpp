// The same buffer seen by LibTorch (torch::from_blob, no copy) and Eigen (TensorMap): the one
// post-processing source gives the same maps, and on LibTorch it stays differentiable.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <vita/backend/eigen.hpp>
#include <vita/backend/torch.hpp>
#include <vita/vita.hpp>

int main()
{
    constexpr std::int64_t K = 3, H = 24, W = 32;
    std::mt19937 rng(11);
    std::normal_distribution<float> logit(0.f, 3.f);
    std::vector<float> semantic(K * H * W), geometric(2 * H * W);
    for (auto& x : semantic)
        x = logit(rng);
    for (auto& x : geometric)
        x = logit(rng);

    const vita::pipeline::postprocess<> post;
    const auto e = post(vita::backend::eigen::view(semantic.data(), std::array<Eigen::Index, 3>{K, H, W}),
                        vita::backend::eigen::view(geometric.data(), std::array<Eigen::Index, 3>{2, H, W}));
    const auto sem_t = vita::backend::torch::view(semantic.data(), {K, H, W});
    const auto geo_t = vita::backend::torch::view(geometric.data(), {2, H, W});
    const auto t = post(sem_t, geo_t);

    const auto host_t = vita::backend::torch::to_host<float>(t.traversability);
    double diff = 0;
    for (std::size_t i = 0; i < host_t.size(); ++i)
        diff = std::max(diff, static_cast<double>(std::abs(host_t[i] - e.traversability.data()[i])));
    std::printf("LibTorch vs Eigen on one buffer: max |dT| = %.2g over %zu pixels\n", diff, host_t.size());

    // Autograd flows through the same algorithm: d(mean T)/d(logits).
    const auto leaf = sem_t.clone().requires_grad_(true);
    post(leaf, geo_t).traversability.mean().backward();
    std::printf("d mean(T) / d logits: |grad| = %.3g, finite: %s\n", leaf.grad().norm().item<double>(),
                vita::backend::torch::all_finite(leaf.grad()) ? "yes" : "no");
    return diff <= 1e-5 ? 0 : 1;
}
