// Run-time instruction-set dispatch: which copy of vita's hot loops this CPU runs, how to cap it,
// and a loop of your own compiled the same way. Prints the fused post-processing's time per
// 512×512 frame in each copy this CPU has (see docs/build-options.md).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <vita/core/isa.hpp>
#include <vita/core/memory.hpp>
#include <vita/pipeline/postprocess.hpp>

int main()
{
    vita::keep_large_allocations_in_heap();
    std::printf("this CPU runs vita's loops as: %s\n", vita::isa::to_string(vita::isa::supported()));

    // A loop of your own, compiled for the baseline, AVX2 and AVX-512; the best copy runs.
    std::vector<float> x(1 << 16), y(x.size(), 1.f);
    for (std::size_t i = 0; i < x.size(); ++i)
        x[i] = static_cast<float>(i % 100) * 0.01f;
    vita::isa::run([&]() VITA_INLINE_LAMBDA {
        const float* __restrict in = x.data();
        float* __restrict out = y.data();
        for (std::size_t i = 0; i < x.size(); ++i)
            out[i] = 2.f * in[i] + out[i];
    });
    std::printf("saxpy: y[123] = %.2f (expected %.2f)\n", y[123], 2 * x[123] + 1);

    // The fused post-processing of one 512×512 frame in each copy.
    constexpr std::int64_t H = 512, W = 512;
    std::mt19937 g(1);
    std::uniform_real_distribution<float> logit(-6.f, 6.f);
    std::vector<float> semantic(3 * H * W), geometric(2 * H * W);
    for (auto& v : semantic)
        v = logit(g);
    for (auto& v : geometric)
        v = logit(g);
    const vita::pipeline::postprocess<> post;
    vita::pipeline::postprocess_result<std::vector<float>> out;
    for (const auto level : {vita::isa::level::baseline, vita::isa::level::avx2, vita::isa::level::avx512}) {
        if (level > vita::isa::supported())
            break;
        const vita::isa::scoped_limit limit{level};  // this thread only, until the end of the scope
        out = post.fused(semantic.data(), geometric.data(), {3, H, W}, std::move(out));
        const auto start = std::chrono::steady_clock::now();
        constexpr int frames = 20;
        for (int f = 0; f < frames; ++f)
            out = post.fused(semantic.data(), geometric.data(), {3, H, W}, std::move(out));
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
        std::printf("fused post-processing, %-8s: %6.2f ms per frame (T[0] = %.4f)\n", vita::isa::to_string(level),
                    ms / frames, out.traversability[0]);
    }
    return std::abs(y[123] - (2 * x[123] + 1)) < 1e-6f ? 0 : 1;
}
