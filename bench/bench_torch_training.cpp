// A ViTA training step on CPU (float32, random weights, random batch) against the baseline in the
// same run: one SAM2 training step of vita's Sam2ImageModel at the same size (forward with one click,
// multimask, the mean of the mask logits as loss, backward, torch::optim::AdamW). Issue 11 allows the
// ViTA loss and heads at most 15% over the baseline. Two sizes: the paper's a5-vita (SAM2.1
// Hiera-B+ at 512, batch 1) and the a5-vita-cpu preset (Hiera-T at 256, batch 2).
// Threads: the argument sets LibTorch's intra-op threads; set OPENBLAS_NUM_THREADS to the same value.
// Results and commands: docs/performance.md, "Training step".
#include <benchmark/benchmark.h>

#include <torch/torch.h>

#include <vita/core/memory.hpp>
#include <vita/nn/sam2/config.hpp>
#include <vita/nn/sam2/sam2_image_model.hpp>
#include <vita/nn/training/trainer.hpp>
#include <vita/nn/vita_model/config.hpp>
#include <vita/nn/vita_model/vita_model.hpp>

namespace {

namespace sam2 = vita::nn::sam2;
namespace vn = vita::nn::vita_model;
namespace vt = vita::nn::training;

struct size_case
{
    const char* preset;
    sam2::model_size encoder;
    std::int64_t side;
    std::int64_t batch;
};
constexpr size_case cases[] = {{"a5-vita", sam2::model_size::base_plus, 512, 1},
                               {"a5-vita-cpu", sam2::model_size::tiny, 256, 2}};

vita::train::train_options options(std::int64_t batch)
{
    vita::train::train_options o;
    o.batch_size = batch;
    return o;
}

void BM_sam2_train_step(benchmark::State& state)
{
    torch::set_num_threads(static_cast<int>(state.range(0)));
    const auto& c = cases[state.range(1)];
    torch::manual_seed(0);
    sam2::Sam2ImageModel model(sam2::sam2_options(c.encoder, sam2::model_version::sam2_1, c.side));
    model->train();
    torch::optim::AdamW optimizer(model->parameters(), torch::optim::AdamWOptions(1e-5).weight_decay(0.1));
    const auto x = torch::randn({c.batch, 3, c.side, c.side});
    const auto point = static_cast<float>(c.side / 2);
    const sam2::Prompts click{torch::full({c.batch, 1, 2}, point), torch::ones({c.batch, 1}, torch::kInt64), {}, {}};
    const auto step = [&] {
        optimizer.zero_grad();
        model->forward(x, click).low_res_masks.mean().backward();
        optimizer.step();
    };
    step();  // warm-up: the optimiser's state and the allocator
    for (auto _ : state)
        step();
    state.SetItemsProcessed(state.iterations() * c.batch);
    state.SetLabel(std::string("SAM2 ") + sam2::to_string(c.encoder) + " " + std::to_string(c.side));
}

void BM_vita_train_step(benchmark::State& state)
{
    torch::set_num_threads(static_cast<int>(state.range(0)));
    const auto& c = cases[state.range(1)];
    torch::manual_seed(0);
    const auto config = vn::preset(c.preset);
    vt::Trainer trainer(vn::VitaModel(config.model), config, options(c.batch), 1000);
    vt::VitaBatch batch;
    batch.image = torch::randn({c.batch, 3, c.side, c.side});
    batch.targets.label = (torch::rand({c.batch, c.side, c.side}) > 0.5).to(torch::kFloat32);
    batch.targets.slope = torch::rand({c.batch, c.side, c.side});
    batch.targets.elev = torch::rand({c.batch, c.side, c.side});
    batch.targets.depth = torch::rand({c.batch, c.side, c.side}) + 0.5;
    benchmark::DoNotOptimize(trainer.step({batch}).total);  // warm-up
    for (auto _ : state)
        benchmark::DoNotOptimize(trainer.step({batch}).total);
    state.SetItemsProcessed(state.iterations() * c.batch);
    state.SetLabel(c.preset);
}

BENCHMARK(BM_sam2_train_step)->Args({1, 0})->Args({1, 1})->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
BENCHMARK(BM_vita_train_step)->Args({1, 0})->Args({1, 1})->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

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
