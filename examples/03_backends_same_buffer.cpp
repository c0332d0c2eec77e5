// One buffer, three views: the same logits seen through Eigen (TensorMap) and xtensor (xt::adapt)
// without a copy, run through the same post-processing source, give the same result; the fused
// host pass reads the raw buffer. (04_backends_same_buffer_torch.cpp adds LibTorch.)
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <vita/backend/eigen.hpp>
#include <vita/backend/xtensor.hpp>
#include <vita/vita.hpp>

int main()
{
    constexpr std::int64_t B = 2, K = 3, H = 32, W = 40;
    std::mt19937 rng(7);
    std::normal_distribution<float> logit(0.f, 3.f);
    std::vector<float> semantic(B * K * H * W), geometric(B * 2 * H * W);
    for (auto& x : semantic)
        x = logit(rng);
    for (auto& x : geometric)
        x = logit(rng);

    // Zero-copy views of the same memory.
    const auto sem_eigen = vita::backend::eigen::view(semantic.data(), std::array<Eigen::Index, 4>{B, K, H, W});
    const auto geo_eigen = vita::backend::eigen::view(geometric.data(), std::array<Eigen::Index, 4>{B, 2, H, W});
    const auto sem_xt = vita::backend::xtensor::view(semantic.data(), {B, K, H, W});
    const auto geo_xt = vita::backend::xtensor::view(geometric.data(), {B, 2, H, W});

    const vita::pipeline::postprocess<> post;
    const auto e = post(sem_eigen, geo_eigen);  // Eigen::Tensor<float, 3, RowMajor> maps
    const auto x = post(sem_xt, geo_xt);        // xt::xarray<float> maps
    const auto f = post.fused(semantic.data(), geometric.data(), {B, K, H, W});

    auto max_diff = [](const float* a, const float* b, std::size_t n) {
        double d = 0;
        for (std::size_t i = 0; i < n; ++i)
            d = std::max(d, static_cast<double>(std::abs(a[i] - b[i])));
        return d;
    };
    const std::size_t n = B * H * W;
    std::printf("%zu pixels in %ld images; max |difference| against Eigen:\n", n, long(B));
    std::printf("  %-8s %10s %10s\n", "map", "xtensor", "fused");
    const struct
    {
        const char* name;
        const float *eigen, *xt, *fused;
    } maps[] = {
        {"P", e.probability.data(), x.probability.data(), f.probability.data()},
        {"var", e.uncertainty.data(), x.uncertainty.data(), f.uncertainty.data()},
        {"C", e.confidence.data(), x.confidence.data(), f.confidence.data()},
        {"T", e.traversability.data(), x.traversability.data(), f.traversability.data()},
    };
    double worst = 0;
    for (const auto& m : maps) {
        const double dx = max_diff(m.xt, m.eigen, n), df = max_diff(m.fused, m.eigen, n);
        std::printf("  %-8s %10.2g %10.2g\n", m.name, dx, df);
        worst = std::max({worst, dx, df});
    }
    std::printf("mean T: %.4f (Eigen)  %.4f (xtensor)\n",
                vita::backend::eigen::item(vita::backend::eigen::mean(e.traversability)),
                vita::backend::xtensor::item(vita::backend::xtensor::mean(x.traversability)));
    return worst <= 1e-5 ? 0 : 1;
}
