// The SAM2 base+ image encoder (trunk + FPN neck, the official `ImageEncoder`) at 512x512 on CPU,
// float32, batch 1, inference mode, random weights, with 1 and 2 intra-op threads; and the prompt
// encoder + mask decoder for one click. Baseline in the same run: the same C++ modules with oneDNN
// switched off (`onednn:0`, every Linear on OpenBLAS). The official PyTorch implementation was timed
// by hand on the same machine for comparison (docs/performance.md says how); this project commits no
// code that runs it.
// Thread control: the threads argument sets LibTorch's intra-op (OpenMP) threads; a LibTorch built
// on OpenBLAS (Debian's) also multiplies matrices on OpenBLAS's own threads, so set
// OPENBLAS_NUM_THREADS to the same value (see docs/performance.md).
// Results and commands: docs/performance.md, "SAM2 image encoder".
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#ifdef __GLIBC__
#endif

#include <torch/torch.h>

#include <vita/core/memory.hpp>
#include <vita/nn/sam2/config.hpp>
#include <vita/nn/sam2/image_encoder.hpp>
#include <vita/nn/sam2/sam2_image_model.hpp>

#include "sam2_bplus_512.hpp"

namespace {

namespace sam2 = vita::nn::sam2;

constexpr std::int64_t side = vita::bench::sam2_side;

void BM_vita_sam2_bplus_image_encoder_512(benchmark::State& state)
{
    torch::set_num_threads(static_cast<int>(state.range(0)));
    // onednn:0 runs every Linear and conv through LibTorch's default CPU paths (BLAS), for comparison.
    at::globalContext().setUserEnabledMkldnn(state.range(1) != 0);
    auto& model = vita::bench::sam2_bplus_512();
    const auto x = torch::randn({1, 3, side, side});
    c10::InferenceMode guard;
    benchmark::DoNotOptimize(model->image_encoder(x));  // warm-up (allocator, oneDNN primitives)
    for (auto _ : state)
        benchmark::DoNotOptimize(model->image_encoder(x).vision_features);
    state.SetItemsProcessed(state.iterations());
    at::globalContext().setUserEnabledMkldnn(true);
}

void BM_vita_sam2_bplus_decoder_512(benchmark::State& state)
{
    torch::set_num_threads(static_cast<int>(state.range(0)));
    auto& model = vita::bench::sam2_bplus_512();
    c10::InferenceMode guard;
    const auto features = model->encode_image(torch::randn({1, 3, side, side}));
    const sam2::Prompts click{torch::tensor({{{200.f, 300.f}}}), torch::tensor({{1}}), {}, {}};
    for (auto _ : state)
        benchmark::DoNotOptimize(model->predict(features, click, /*multimask_output=*/true).low_res_masks);
}

}  // namespace

BENCHMARK(BM_vita_sam2_bplus_image_encoder_512)->ArgsProduct({{1, 2}, {1, 0}})->ArgNames({"threads", "onednn"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5)->UseRealTime()->MeasureProcessCPUTime();
BENCHMARK(BM_vita_sam2_bplus_decoder_512)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond)
    ->UseRealTime()->MeasureProcessCPUTime();

int main(int argc, char** argv)
{
    vita::keep_large_allocations_in_heap();  // see <vita/core/memory.hpp>
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv))
        return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
