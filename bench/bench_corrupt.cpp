// The ImageNet-C corruption suite (vita::corrupt) on one 1920 x 1200 colour frame, one thread:
// each corruption's five severities back to back, all 75 pairs, and two baselines measured in the
// same run: an OpenCV Gaussian blur of the same frame (robust against the noisy machine: compare
// ratios) and NumPy versions of seven corruptions (bench/bench_corrupt.py, run by /usr/bin/python3
// with BLAS pinned to one thread; rows skipped when numpy is absent). Results: docs/performance.md.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <vita/core/memory.hpp>
#include <vita/corrupt/corruption.hpp>
#include <vita/io/npy.hpp>

namespace {

namespace vc = vita::corrupt;

/// A deterministic 1920 x 1200 BGR frame: gradients, an 8-pixel checkerboard, a ripple, fine texture.
const cv::Mat& frame()
{
    static const cv::Mat f = [] {
        cv::Mat m(1200, 1920, CV_8UC3);
        for (int r = 0; r < m.rows; ++r)
            for (int c = 0; c < m.cols; ++c)
                for (int k = 0; k < 3; ++k) {
                    const double v = 60.0 + 60.0 * r / m.rows + 40.0 * c / m.cols + (((r / 8 + c / 8) % 2) ? 50.0 : 0.0) +
                                     20.0 * std::sin(0.3 * c + 0.2 * r + k) + ((r * 31 + c * 17 + k * 7) % 23);
                    m.ptr<std::uint8_t>(r)[3 * c + k] = cv::saturate_cast<std::uint8_t>(v);
                }
        return m;
    }();
    return f;
}

void BM_corruption(benchmark::State& state, vc::corruption c)
{
    const cv::Mat& x = frame();
    for (auto _ : state)
        for (int s = 1; s <= vc::severity_count; ++s)
            benchmark::DoNotOptimize(vc::apply(x, c, s, vc::corruption_seed(0, "frame.png", c, s)).data);
}

void BM_all_75(benchmark::State& state)
{
    const cv::Mat& x = frame();
    for (auto _ : state)
        for (const vc::corruption c : vc::all_corruptions)
            for (int s = 1; s <= vc::severity_count; ++s)
                benchmark::DoNotOptimize(vc::apply(x, c, s, vc::corruption_seed(0, "frame.png", c, s)).data);
}

/// The baseline: OpenCV's Gaussian blur (σ = 2, 13 x 13) of the same 8-bit frame.
void BM_baseline_opencv_gaussian_blur(benchmark::State& state)
{
    const cv::Mat& x = frame();
    cv::Mat out;
    for (auto _ : state) {
        cv::GaussianBlur(x, out, cv::Size(13, 13), 2.0);
        benchmark::DoNotOptimize(out.data);
    }
}

/// The NumPy baseline's best-of-3 times (ms, five severities) by corruption, or nothing when numpy cannot be run.
const std::optional<std::map<std::string, double>>& numpy_times()
{
    static const std::optional<std::map<std::string, double>> times = []() -> std::optional<std::map<std::string, double>> {
        if (!std::filesystem::exists("/usr/bin/python3"))
            return std::nullopt;
        const std::string path = (std::filesystem::temp_directory_path() / "vita_bench_corrupt_frame.npy").string();
        const cv::Mat& x = frame();
        vita::io::write_npy(path, x.ptr<std::uint8_t>(), {x.rows, x.cols, 3});
        const std::string cmd = "OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 /usr/bin/python3 " VITA_SOURCE_DIR
                                "/bench/bench_corrupt.py " + path + " 3 2>/dev/null";
        FILE* pipe = popen(cmd.c_str(), "r");
        if (!pipe)
            return std::nullopt;
        std::map<std::string, double> out;
        char name[64];
        double ms;
        while (std::fscanf(pipe, " %63[a-z_]=%lf", name, &ms) == 2)
            out[name] = ms;
        if (pclose(pipe) != 0 || out.empty())
            return std::nullopt;
        return out;
    }();
    return times;
}

void BM_numpy(benchmark::State& state, vc::corruption c)
{
    const auto& t = numpy_times();
    const std::string key = std::string(vc::name(c)) + "_ms";
    if (!t || !t->count(key)) {
        state.SkipWithError("/usr/bin/python3 with numpy not available");
        return;
    }
    for (auto _ : state)
        state.SetIterationTime(t->at(key) * 1e-3);
}

}  // namespace

int main(int argc, char** argv)
{
    vita::keep_large_allocations_in_heap();  // see <vita/core/memory.hpp>
    cv::setNumThreads(1);                    // one thread: OpenCV's own parallel loops off
    benchmark::RegisterBenchmark("BM_baseline_opencv_gaussian_blur", BM_baseline_opencv_gaussian_blur)->Unit(benchmark::kMillisecond);
    for (const vc::corruption c : vc::all_corruptions)
        benchmark::RegisterBenchmark(("BM_corruption/" + std::string(vc::name(c))).c_str(), BM_corruption, c)
            ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark("BM_all_75", BM_all_75)->Unit(benchmark::kMillisecond)->Iterations(1);
    // The NumPy rows report the script's own best-of-3 timings (manual time, one iteration each).
    for (const vc::corruption c : {vc::corruption::gaussian_noise, vc::corruption::shot_noise, vc::corruption::impulse_noise,
                                   vc::corruption::motion_blur, vc::corruption::fog, vc::corruption::brightness,
                                   vc::corruption::contrast})
        benchmark::RegisterBenchmark(("BM_numpy/" + std::string(vc::name(c))).c_str(), BM_numpy, c)
            ->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
