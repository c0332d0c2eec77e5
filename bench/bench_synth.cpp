// Cost of the synthetic world per scene, single-threaded: generating a scene, rendering it at
// 128² and 256², and a full dataset sample (render + labels + annotators + teacher). Baseline in
// the same run: a plain pass over 256² pixels that computes each pixel's camera ray and one
// value-noise texture lookup, the least any per-pixel renderer does. Results: docs/performance.md.
#include <benchmark/benchmark.h>

#include <cstdint>

#include <vita/core/noise.hpp>
#include <vita/synth/dataset.hpp>
#include <vita/synth/render.hpp>

namespace {

using namespace vita::synth;

constexpr int seeds = 16;  // the benchmarks cycle through this many scenes of all biomes

scene_options options_for(int size, int k)
{
    scene_options o;
    o.width = o.height = size;
    o.biome = all_biomes[static_cast<std::size_t>(k) % all_biomes.size()];
    return o;
}

void BM_baseline_pixel_pass(benchmark::State& state)
{
    const scene s = generate_scene(1, options_for(256, 0));
    std::vector<float> out(256 * 256);
    for (auto _ : state) {
        for (int v = 0; v < 256; ++v)
            for (int u = 0; u < 256; ++u) {
                const vec3 d = normalize(s.camera.ray(u, v));
                out[static_cast<std::size_t>(v) * 256 + u] = static_cast<float>(vita::value_noise(7, d.x * 40.0, d.y * 40.0) + d.z);
            }
        benchmark::DoNotOptimize(out.data());
        benchmark::ClobberMemory();
    }
}
BENCHMARK(BM_baseline_pixel_pass)->Unit(benchmark::kMillisecond);

void BM_generate_scene(benchmark::State& state)
{
    int k = 0;
    for (auto _ : state) {
        scene s = generate_scene(static_cast<std::uint64_t>(k), options_for(256, k));
        benchmark::DoNotOptimize(s.objects.data());
        k = (k + 1) % seeds;
    }
}
BENCHMARK(BM_generate_scene)->Unit(benchmark::kMillisecond);

/// Rendering alone, over pre-generated scenes; argument: image size.
void BM_render(benchmark::State& state)
{
    const int size = static_cast<int>(state.range(0));
    std::vector<scene> scenes;
    for (int k = 0; k < seeds; ++k)
        scenes.push_back(generate_scene(static_cast<std::uint64_t>(k), options_for(size, k)));
    int k = 0;
    for (auto _ : state) {
        frame f = render(scenes[static_cast<std::size_t>(k)]);
        benchmark::DoNotOptimize(f.rgb.data());
        k = (k + 1) % seeds;
    }
    state.counters["pixels/s"] = benchmark::Counter(double(size) * size, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_render)->Arg(128)->Arg(256)->Unit(benchmark::kMillisecond);

/// Generate + render at 256² (what "a scene renders in ≤ 50 ms" measures).
void BM_generate_and_render(benchmark::State& state)
{
    int k = 0;
    for (auto _ : state) {
        frame f = render(generate_scene(static_cast<std::uint64_t>(k), options_for(256, k)));
        benchmark::DoNotOptimize(f.rgb.data());
        k = (k + 1) % seeds;
    }
}
BENCHMARK(BM_generate_and_render)->Unit(benchmark::kMillisecond);

/// A full dataset sample at 256²: scene, render, class remapping, three annotators, evaluation label, teacher.
void BM_dataset_sample(benchmark::State& state)
{
    dataset_options o;
    o.scenes = seeds;
    const auto plan = plan_splits(o);
    std::vector<scene_ticket> tickets;
    for (const auto& p : plan)
        tickets.insert(tickets.end(), p.scenes.begin(), p.scenes.end());
    std::size_t k = 0;
    for (auto _ : state) {
        sample s = make_sample(o, tickets[k]);
        benchmark::DoNotOptimize(s.evaluation.data());
        k = (k + 1) % tickets.size();
    }
}
BENCHMARK(BM_dataset_sample)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
