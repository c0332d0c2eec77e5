// The inference post-processing at the paper's resolution: 3 semantic + 2 geometric logit maps of
// 512×512 (float) → P, variance, C, T, single-threaded. Rows: the generic algorithm on every
// backend (the same source), a hand-written LibTorch eager baseline, the fused two-pass host loop
// (with and without run-time instruction-set dispatch), and the memory floor: a loop that only
// reads the inputs and writes the outputs. At the end the program prints the speed-ups measured in
// this run (results: docs/performance.md, "Inference post-processing").
#include <benchmark/benchmark.h>

#include <array>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <vita/backend/eigen.hpp>
#include <vita/core/isa.hpp>
#include <vita/core/memory.hpp>
#include <vita/backend/xtensor.hpp>
#include <vita/pipeline/postprocess.hpp>
#ifdef VITA_WITH_TORCH
#include <ATen/Parallel.h>
#include <vita/backend/torch.hpp>
#endif

namespace {

constexpr std::int64_t K = 3, H = 512, W = 512;

std::vector<float> uniform_logits(std::int64_t n, unsigned seed)
{
    std::mt19937 g(seed);
    std::uniform_real_distribution<float> d(-6.f, 6.f);
    std::vector<float> v(static_cast<std::size_t>(n));
    for (auto& x : v)
        x = d(g);
    return v;
}

/// The benchmark's inputs: logits uniform in [−6, 6], generated once.
struct logits
{
    std::vector<float> semantic = uniform_logits(K * H * W, 1);
    std::vector<float> geometric = uniform_logits(2 * H * W, 2);
};

const logits& inputs()
{
    static const logits in;
    return in;
}

const vita::pipeline::postprocess<> post{};  // the paper's configuration

// Zero-copy views of the shared inputs, one per backend.
struct eigen_view
{
    static auto view(const std::vector<float>& v, std::int64_t c)
    {
        return vita::backend::eigen::view(v.data(), std::array<Eigen::Index, 3>{c, H, W});
    }
};
struct xtensor_view
{
    static auto view(const std::vector<float>& v, std::int64_t c) { return vita::backend::xtensor::view(v.data(), {c, H, W}); }
};
#ifdef VITA_WITH_TORCH
struct torch_view
{
    static auto view(const std::vector<float>& v, std::int64_t c) { return vita::backend::torch::view(v.data(), {c, H, W}); }
};
#endif

template <class View>
void generic(benchmark::State& state)
{
    const auto sem = View::view(inputs().semantic, K);
    const auto geo = View::view(inputs().geometric, 2);
    for (auto _ : state) {
        auto out = post(sem, geo);
        benchmark::DoNotOptimize(out);
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(state.iterations() * H * W);
}

/// The fused pass allocating its four output maps at every call, as the generic rows do.
void fused(benchmark::State& state)
{
    for (auto _ : state) {
        auto out = post.fused(inputs().semantic.data(), inputs().geometric.data(), {K, H, W});
        benchmark::DoNotOptimize(out.traversability.data());
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(state.iterations() * H * W);
}

/// The fused pass recycling the previous frame's maps: what a video loop does.
void fused_reuse(benchmark::State& state)
{
    vita::pipeline::postprocess_result<std::vector<float>> out;
    for (auto _ : state) {
        out = post.fused(inputs().semantic.data(), inputs().geometric.data(), {K, H, W}, std::move(out));
        benchmark::DoNotOptimize(out.traversability.data());
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(state.iterations() * H * W);
}

/// The fused pass with the instruction set capped at the translation unit's baseline (SSE2 for
/// plain x86-64): what run-time dispatch (<vita/core/isa.hpp>) adds.
void fused_baseline_isa(benchmark::State& state)
{
    const vita::isa::scoped_limit baseline{vita::isa::level::baseline};
    fused_reuse(state);
}

/// A lower bound for any implementation: read the 5 input maps once and write the 4 output maps
/// once (one add per output value, vectorised for the widest instruction set), into recycled
/// buffers. No post-processing can move less memory.
void memory_floor(benchmark::State& state)
{
    const auto n = static_cast<std::size_t>(H * W);
    std::vector<float> p(n), u(n), c(n), t(n);
    for (auto _ : state) {
        vita::isa::run([&]() VITA_INLINE_LAMBDA {
            const float* __restrict s = inputs().semantic.data();
            const float* __restrict g = inputs().geometric.data();
            float* __restrict p_out = p.data();
            float* __restrict u_out = u.data();
            float* __restrict c_out = c.data();
            float* __restrict t_out = t.data();
            for (std::size_t i = 0; i < n; ++i) {
                p_out[i] = s[i] + s[n + i];
                u_out[i] = s[2 * n + i] + 1.f;
                c_out[i] = g[i] + 1.f;
                t_out[i] = g[n + i] + 1.f;
            }
        });
        benchmark::DoNotOptimize(t.data());
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(state.iterations() * H * W);
}

#ifdef VITA_WITH_TORCH
/// What a LibTorch user writes by hand: the same formulas as eager ATen calls.
void torch_eager(benchmark::State& state)
{
    const auto sem = torch_view::view(inputs().semantic, K);
    const auto geo = torch_view::view(inputs().geometric, 2);
    for (auto _ : state) {
        const auto p = sem.sigmoid();
        const auto mean = p.mean(0);
        const auto var = (p - mean).square().mean(0);
        const auto c = 1 - 0.7 * var / (var.max() + 1e-6);
        const auto r = geo.sigmoid();
        auto t = c * mean * (1 - (r[0] + r[1]) / 2);
        benchmark::DoNotOptimize(t.data_ptr<float>());
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(state.iterations() * H * W);
}
#endif

BENCHMARK_TEMPLATE(generic, eigen_view)->Name("postprocess/generic/eigen")->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(generic, xtensor_view)->Name("postprocess/generic/xtensor")->Unit(benchmark::kMillisecond);
#ifdef VITA_WITH_TORCH
BENCHMARK_TEMPLATE(generic, torch_view)->Name("postprocess/generic/torch")->Unit(benchmark::kMillisecond);
BENCHMARK(torch_eager)->Name("postprocess/torch_eager")->Unit(benchmark::kMillisecond);
#endif
BENCHMARK(fused)->Name("postprocess/fused/host")->Unit(benchmark::kMillisecond);
BENCHMARK(fused_reuse)->Name("postprocess/fused/host_reused_buffers")->Unit(benchmark::kMillisecond);
BENCHMARK(fused_baseline_isa)->Name("postprocess/fused/host_reused_buffers_baseline_isa")->Unit(benchmark::kMillisecond);
BENCHMARK(memory_floor)->Name("floor/read_5_write_4_maps")->Unit(benchmark::kMillisecond);

/// The console output, plus each benchmark's CPU time per iteration for the ratios (the median
/// when repetitions are asked for). CPU time, because every row is single-threaded and the
/// machine may be shared.
class recording_reporter : public benchmark::ConsoleReporter
{
public:
    void ReportRuns(const std::vector<Run>& runs) override
    {
        for (const auto& r : runs) {
            const bool median = r.run_type == Run::RT_Aggregate && r.aggregate_name == "median";
            if (!r.error_occurred && (median || (r.run_type == Run::RT_Iteration && r.repetitions <= 1)))
                seconds[r.run_name.str()] = r.cpu_accumulated_time / static_cast<double>(r.iterations);
        }
        ConsoleReporter::ReportRuns(runs);
    }
    std::map<std::string, double> seconds;
};

}  // namespace

int main(int argc, char** argv)
{
    vita::keep_large_allocations_in_heap();  // see <vita/core/memory.hpp>
#ifdef VITA_WITH_TORCH
    at::set_num_threads(1);  // single thread: the fused loop is single-threaded too
#endif
    benchmark::Initialize(&argc, argv);
    // the instruction set of vita's dispatched loops (this CPU's best, capped by VITA_ISA), in the header
    benchmark::AddCustomContext("vita_isa", vita::isa::to_string(vita::isa::supported()));
    recording_reporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);
    const auto& s = reporter.seconds;
    for (const char* fast : {"postprocess/fused/host", "postprocess/fused/host_reused_buffers"})
        for (const char* baseline : {"postprocess/torch_eager", "postprocess/generic/torch", "postprocess/generic/eigen",
                                     "postprocess/generic/xtensor"})
            if (const auto f = s.find(fast), b = s.find(baseline); f != s.end() && b != s.end())
                std::printf("speed-up of %-38s over %-28s %6.1fx\n", fast, baseline, b->second / f->second);
    const auto ratio = [&](const char* a, const char* b, const char* what) {
        if (const auto x = s.find(a), y = s.find(b); x != s.end() && y != s.end())
            std::printf("%-86s %6.1fx\n", what, x->second / y->second);
    };
    ratio("postprocess/fused/host_reused_buffers_baseline_isa", "postprocess/fused/host_reused_buffers",
          "speed-up of run-time dispatch (baseline instruction set / best)");
    ratio("postprocess/fused/host_reused_buffers", "floor/read_5_write_4_maps",
          "fused pass / memory floor (1 = it moves its data at the speed of a copy)");
    ratio("postprocess/torch_eager", "floor/read_5_write_4_maps",
          "largest speed-up over torch_eager that any implementation can reach (torch_eager / floor)");
    benchmark::Shutdown();
    return 0;
}
