// The SAM2 base+ image encoder (trunk + FPN neck, the official `ImageEncoder`) at 512x512 on CPU,
// float32, batch 1, inference mode, random weights, with 1 and 2 intra-op threads; and the prompt
// encoder + mask decoder for one click. Baseline in the same binary: the official PyTorch
// `ImageEncoder`, run by /usr/bin/python3 from a local copy of facebookresearch/sam2 named by the
// environment variable VITA_SAM2_PYTHON_SRC (the rows are skipped when it is unset or fails).
// Thread control: the threads argument sets LibTorch's intra-op (OpenMP) threads here and in the
// Python row; a LibTorch built on OpenBLAS (Debian's) also multiplies matrices on OpenBLAS's own
// threads, so set OPENBLAS_NUM_THREADS to the same value (see docs/performance.md).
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

namespace {

namespace sam2 = vita::nn::sam2;

constexpr std::int64_t side = 512;

sam2::Sam2ImageModel& bplus_model()
{
    static sam2::Sam2ImageModel model = [] {
        torch::manual_seed(0);
        sam2::Sam2ImageModel m(sam2::base_plus(sam2::model_version::sam2_1, side));
        m->eval();
        return m;
    }();
    return model;
}

void BM_vita_sam2_bplus_image_encoder_512(benchmark::State& state)
{
    torch::set_num_threads(static_cast<int>(state.range(0)));
    // onednn:0 runs every Linear and conv through LibTorch's default CPU paths (BLAS), for comparison.
    at::globalContext().setUserEnabledMkldnn(state.range(1) != 0);
    auto& model = bplus_model();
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
    auto& model = bplus_model();
    c10::InferenceMode guard;
    const auto features = model->encode_image(torch::randn({1, 3, side, side}));
    const sam2::Prompts click{torch::tensor({{{200.f, 300.f}}}), torch::tensor({{1}}), {}, {}};
    for (auto _ : state)
        benchmark::DoNotOptimize(model->predict(features, click, /*multimask_output=*/true).low_res_masks);
}

/// Builds the official base+ ImageEncoder (sam2.1_hiera_b+.yaml) at 512x512 and prints the wall and
/// process-CPU seconds of each timed forward. Imports only the backbone modules; hydra, iopath and tqdm are not
/// needed for them and are replaced by stand-ins, and torch < 2.0 gets the plain-math stand-in for
/// F.scaled_dot_product_attention.
constexpr const char* python_baseline = R"PY(
import math, sys, time, types
import torch, torch.nn.functional as F
src, threads, reps = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
for name in ["iopath", "iopath.common", "iopath.common.file_io", "tqdm"]:
    if name not in sys.modules:
        try:
            __import__(name)
        except ImportError:
            sys.modules[name] = types.ModuleType(name)
sys.modules["iopath.common.file_io"].g_pathmgr = getattr(sys.modules["iopath.common.file_io"], "g_pathmgr", None)
sys.modules["tqdm"].tqdm = getattr(sys.modules["tqdm"], "tqdm", lambda x, *a, **k: x)
pkg = types.ModuleType("sam2"); pkg.__path__ = [src + "/sam2"]; sys.modules["sam2"] = pkg
if not hasattr(F, "scaled_dot_product_attention"):
    F.scaled_dot_product_attention = lambda q, k, v, dropout_p=0.0, **kw: torch.softmax(
        q @ k.transpose(-2, -1) / math.sqrt(q.size(-1)), dim=-1) @ v
from sam2.modeling.backbones.hieradet import Hiera
from sam2.modeling.backbones.image_encoder import ImageEncoder, FpnNeck
from sam2.modeling.position_encoding import PositionEmbeddingSine
torch.manual_seed(0)
torch.set_num_threads(threads)
enc = ImageEncoder(trunk=Hiera(embed_dim=112, num_heads=2),
                   neck=FpnNeck(position_encoding=PositionEmbeddingSine(num_pos_feats=256, normalize=True,
                                                                        scale=None, temperature=10000),
                                d_model=256, backbone_channel_list=[896, 448, 224, 112],
                                fpn_top_down_levels=[2, 3], fpn_interp_model="nearest"),
                   scalp=1).eval()
x = torch.randn(1, 3, 512, 512)
with torch.no_grad():
    enc(x)
    for _ in range(reps):
        t, c = time.perf_counter(), time.process_time()
        enc(x)
        print(time.perf_counter() - t, time.process_time() - c, flush=True)
)PY";

struct timing
{
    double wall_s;
    double cpu_s;  ///< process CPU time, all threads
};

/// Wall and CPU seconds per forward of the official encoder, or an empty vector when it cannot run.
std::vector<timing> run_python_baseline(int threads, int reps)
{
    const char* src = std::getenv("VITA_SAM2_PYTHON_SRC");
    if (src == nullptr || *src == '\0')
        return {};
    const std::string script = std::string(std::getenv("TMPDIR") ? std::getenv("TMPDIR") : "/tmp") +
                               "/vita_bench_sam2_baseline.py";
    if (FILE* f = std::fopen(script.c_str(), "w")) {
        std::fputs(python_baseline, f);
        std::fclose(f);
    } else {
        return {};
    }
    // The same allocator settings as this process (see main).
    const std::string cmd = "GLIBC_TUNABLES=glibc.malloc.mmap_threshold=268435456:glibc.malloc.trim_threshold=536870912 "
                            "/usr/bin/python3 '" + script + "' '" + src + "' " + std::to_string(threads) + " " +
                            std::to_string(reps) + " 2>/dev/null";
    std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
    std::vector<timing> seconds;
    if (!pipe)
        return seconds;
    std::array<char, 128> line{};
    while (std::fgets(line.data(), static_cast<int>(line.size()), pipe.get()) != nullptr) {
        char* end = nullptr;
        const double wall = std::strtod(line.data(), &end);
        seconds.push_back({wall, std::strtod(end, nullptr)});
    }
    return seconds;
}

void BM_official_python_sam2_bplus_image_encoder_512(benchmark::State& state)
{
    const int reps = 5;
    const auto seconds = run_python_baseline(static_cast<int>(state.range(0)), reps);
    if (static_cast<int>(seconds.size()) != reps) {
        state.SkipWithError("official SAM2 not run: set VITA_SAM2_PYTHON_SRC to a facebookresearch/sam2 checkout "
                            "importable by /usr/bin/python3 with torch");
        for (auto _ : state) {
        }
        return;
    }
    std::size_t i = 0;
    double cpu = 0;
    for (auto _ : state) {
        state.SetIterationTime(seconds[i].wall_s);
        cpu += seconds[i++].cpu_s;
    }
    state.counters["cpu_ms"] = 1e3 * cpu / static_cast<double>(i);  // the CPU column is this process's, ~0
    state.SetItemsProcessed(state.iterations());
}

}  // namespace

BENCHMARK(BM_vita_sam2_bplus_image_encoder_512)->ArgsProduct({{1, 2}, {1, 0}})->ArgNames({"threads", "onednn"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5)->UseRealTime()->MeasureProcessCPUTime();
BENCHMARK(BM_official_python_sam2_bplus_image_encoder_512)->Arg(1)->Arg(2)->ArgName("threads")
    ->Unit(benchmark::kMillisecond)->Iterations(5)->UseManualTime();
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
