// The PDT training loss (3 hypotheses, focal + Tversky each) at the paper's resolution: value and
// gradient with respect to (1, 3, 512, 512) float logits, single-threaded. Rows: the analytic
// value_and_grad on every backend (one generic source) and LibTorch autograd through the same
// generic forward. At the end the program prints each row's time relative to LibTorch autograd,
// measured in this run (results: docs/performance.md, "PDT loss").
#include <benchmark/benchmark.h>

#include <array>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <vita/backend/eigen.hpp>
#include <vita/core/memory.hpp>
#include <vita/backend/xtensor.hpp>
#include <vita/loss/pdt.hpp>
#include <vita/strategy/independent.hpp>
#ifdef VITA_WITH_TORCH
#include <ATen/Parallel.h>
#include <vita/backend/torch.hpp>
#endif

namespace {

constexpr std::int64_t K = 3, H = 512, W = 512;

struct inputs
{
    std::vector<float> logits, target;
    inputs() : logits(K * H * W), target(H * W)
    {
        std::mt19937 g(7);
        std::normal_distribution<float> n(0.f, 3.f);
        for (auto& x : logits)
            x = n(g);
        std::bernoulli_distribution b(0.4);
        for (auto& y : target)
            y = b(g) ? 1.f : 0.f;
    }
};

const inputs& data()
{
    static const inputs in;
    return in;
}

void eigen_analytic(benchmark::State& state)
{
    const auto& d = data();
    const auto x = vita::backend::eigen::view(d.logits.data(), std::array<Eigen::Index, 4>{1, K, H, W});
    const auto y = vita::backend::eigen::view(d.target.data(), std::array<Eigen::Index, 3>{1, H, W});
    const vita::loss::pdt pdt;
    for (auto _ : state)
        benchmark::DoNotOptimize(vita::strategy::independent{}.value_and_grad(pdt, x, y));
}

void xtensor_analytic(benchmark::State& state)
{
    const auto& d = data();
    const auto x = vita::backend::xtensor::view(d.logits.data(), {1, K, H, W});
    const auto y = vita::backend::xtensor::view(d.target.data(), {1, H, W});
    const vita::loss::pdt pdt;
    for (auto _ : state)
        benchmark::DoNotOptimize(vita::strategy::independent{}.value_and_grad(pdt, x, y));
}

#ifdef VITA_WITH_TORCH
void torch_analytic(benchmark::State& state)
{
    at::set_num_threads(1);
    const auto& d = data();
    const auto x = vita::backend::torch::view(d.logits.data(), {1, K, H, W});
    const auto y = vita::backend::torch::view(d.target.data(), {1, H, W});
    const vita::loss::pdt pdt;
    torch::NoGradGuard no_grad;
    for (auto _ : state)
        benchmark::DoNotOptimize(vita::strategy::independent{}.value_and_grad(pdt, x, y));
}

void torch_autograd(benchmark::State& state)
{
    at::set_num_threads(1);
    const auto& d = data();
    const auto y = vita::backend::torch::view(d.target.data(), {1, H, W});
    const vita::loss::pdt pdt;
    for (auto _ : state) {
        auto x = vita::backend::torch::view(d.logits.data(), {1, K, H, W}).clone().set_requires_grad(true);
        vita::strategy::independent{}(pdt, x, y).backward();
        benchmark::DoNotOptimize(x.grad());
    }
}
#endif

/// Prints every row's CPU time relative to the LibTorch autograd row of this run (the median over
/// repetitions when there are several).
class ratio_reporter : public benchmark::ConsoleReporter
{
public:
    void ReportRuns(const std::vector<Run>& runs) override
    {
        ConsoleReporter::ReportRuns(runs);
        for (const auto& r : runs)
            if (r.aggregate_name.empty() || r.aggregate_name == "median")
                (r.aggregate_name.empty() ? single_ : median_)[r.run_name.function_name] = r.GetAdjustedCPUTime();
    }
    void Finalize() override
    {
        ConsoleReporter::Finalize();
        const auto& times = median_.empty() ? single_ : median_;
        const auto base = times.find("torch_autograd");
        if (base == times.end())
            return;
        std::printf("\nCPU-time speed-up over LibTorch autograd (same run, single thread):\n");
        for (const auto& [name, t] : times)
            std::printf("  %-18s %6.2fx\n", name.c_str(), base->second / t);
    }

private:
    std::map<std::string, double> single_, median_;
};

}  // namespace

BENCHMARK(eigen_analytic)->Unit(benchmark::kMillisecond);
BENCHMARK(xtensor_analytic)->Unit(benchmark::kMillisecond);
#ifdef VITA_WITH_TORCH
BENCHMARK(torch_analytic)->Unit(benchmark::kMillisecond);
BENCHMARK(torch_autograd)->Unit(benchmark::kMillisecond);
#endif

int main(int argc, char** argv)
{
    vita::keep_large_allocations_in_heap();  // see <vita/core/memory.hpp>
    benchmark::Initialize(&argc, argv);
    ratio_reporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::Shutdown();
    return 0;
}
