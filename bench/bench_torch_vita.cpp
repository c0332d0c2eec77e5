// The a5-vita forward at 512x512 on CPU (SAM2.1 Hiera-B+, float32, batch 1, inference mode, random
// weights) against the baseline in the same run: vita's own Sam2ImageModel encode_image + one
// decoder call (one click, multimask). Issue 10 allows the ViTA heads, tokens and fusion at most
// 10% over the baseline (Table IV: +1.31 GFLOPs over 72.27). The post-processing row adds
// `infer` (P, p_var, C, T at 512x512 from the logits) to the ViTA forward.
// Threads: the argument sets LibTorch's intra-op threads; set OPENBLAS_NUM_THREADS to the same value.
// Results and commands: docs/performance.md, "ViTA forward".
#include <benchmark/benchmark.h>

#include <torch/torch.h>

#include <vita/core/memory.hpp>
#include <vita/nn/sam2/config.hpp>
#include <vita/nn/sam2/sam2_image_model.hpp>
#include <vita/nn/vita_model/config.hpp>
#include <vita/nn/vita_model/inference.hpp>
#include <vita/nn/vita_model/vita_model.hpp>

#include "sam2_bplus_512.hpp"

namespace {

namespace sam2 = vita::nn::sam2;
namespace vn = vita::nn::vita_model;

constexpr std::int64_t side = vita::bench::sam2_side;

vn::VitaModel& vita_model()
{
    static vn::VitaModel model = [] {
        torch::manual_seed(0);
        vn::VitaModel m(vn::preset("a5-vita").model);
        m->eval();
        return m;
    }();
    return model;
}

void BM_sam2_bplus_encode_and_decode_512(benchmark::State& state)
{
    torch::set_num_threads(static_cast<int>(state.range(0)));
    auto& model = vita::bench::sam2_bplus_512();
    const auto x = torch::randn({1, 3, side, side});
    const sam2::Prompts click{torch::tensor({{{256.f, 256.f}}}), torch::tensor({{1}}), {}, {}};
    c10::InferenceMode guard;
    benchmark::DoNotOptimize(model->predict(model->encode_image(x), click).low_res_masks);  // warm-up
    for (auto _ : state)
        benchmark::DoNotOptimize(model->predict(model->encode_image(x), click).low_res_masks);
    state.SetItemsProcessed(state.iterations());
}

void BM_vita_a5_forward_512(benchmark::State& state)
{
    torch::set_num_threads(static_cast<int>(state.range(0)));
    auto& model = vita_model();
    const auto x = torch::randn({1, 3, side, side});
    c10::InferenceMode guard;
    benchmark::DoNotOptimize(model->forward(x).semantic_logits);  // warm-up
    for (auto _ : state)
        benchmark::DoNotOptimize(model->forward(x).semantic_logits);
    state.SetItemsProcessed(state.iterations());
}

void BM_vita_a5_forward_and_infer_512(benchmark::State& state)
{
    torch::set_num_threads(static_cast<int>(state.range(0)));
    auto& model = vita_model();
    const auto x = torch::randn({1, 3, side, side});
    c10::InferenceMode guard;
    benchmark::DoNotOptimize(vn::infer(model->forward(x), side, side).traversability);  // warm-up
    for (auto _ : state)
        benchmark::DoNotOptimize(vn::infer(model->forward(x), side, side).traversability);
    state.SetItemsProcessed(state.iterations());
}

BENCHMARK(BM_sam2_bplus_encode_and_decode_512)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_vita_a5_forward_512)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_vita_a5_forward_and_infer_512)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv)
{
    vita::keep_large_allocations_in_heap();
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv))
        return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
