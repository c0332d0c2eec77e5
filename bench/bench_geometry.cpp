// Geometric pseudo-labels (ViTA Sec. III-E) on one 512x512 image, one core: the plane fit, the
// per-pixel pass (everything else: inverse depth, median, points, normals, both risks) and the
// whole call; baseline in the same run: bench/bench_geometry.py, a vectorised NumPy version of
// the same equations in float32 with the plane from the 3x3 scatter matrix and eigh (BM_numpy_*;
// BM_numpy_svd64_* is its former float64 full-SVD version), run by /usr/bin/python3 with BLAS on
// one thread (rows skipped when numpy is absent).
// Results and commands: docs/performance.md, "Geometric pseudo-labels".
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <vita/core/isa.hpp>
#include <vita/core/memory.hpp>
#include <vita/geometry/pseudo_labels.hpp>
#include <vita/io/npy.hpp>

#include "../tests/geometry/scene.hpp"

namespace {

namespace geo = vita::geometry;

/// A 512x512 view of flat ground with a ramp and a box (sky at the top is invalid), as float depth.
struct scene_512
{
    geo::image<float> depth;
    geo::image<std::uint8_t> ground;

    static const scene_512& get()
    {
        static const scene_512 s = [] {
            vita::test::scene sc;
            sc.cam = sc.cam.scaled(4);
            sc.cam.rows = sc.cam.cols = 512;
            sc.cam.cx = sc.cam.cy = 255.5;
            sc.has_ramp = true;
            sc.slope = {8.0, 0.25};
            sc.boxes.push_back({});
            const auto r = vita::test::render(sc);
            return scene_512{vita::test::as_kind<float>(r.depth, false), r.mask(vita::test::surface::ground)};
        }();
        return s;
    }
};

const geo::paper_pseudo_labeler labeler{geo::depth_kind::depth};

void BM_pseudo_labels_total(benchmark::State& state)
{
    const auto& s = scene_512::get();
    for (auto _ : state)
        benchmark::DoNotOptimize(labeler(s.depth.view(), s.ground.view()));
    state.SetItemsProcessed(state.iterations());
}

/// Everything but the fit: the labeler with the plane it would have fitted given as known.
void BM_pseudo_labels_per_pixel(benchmark::State& state)
{
    const auto& s = scene_512::get();
    geo::pseudo_labeler<geo::pseudo_3d, geo::fixed_plane> known{geo::depth_kind::depth};
    known.plane_fit.plane = labeler(s.depth.view(), s.ground.view()).plane;
    for (auto _ : state)
        benchmark::DoNotOptimize(known(s.depth.view(), s.ground.view()));
}

/// The least-squares fit over the traversable pseudo-3D points, as the labeler passes them.
void BM_pseudo_labels_plane_fit(benchmark::State& state)
{
    const auto& s = scene_512::get();
    const auto rows = s.depth.rows, cols = s.depth.cols;
    std::vector<double> d(s.depth.values.size());
    for (std::size_t i = 0; i < d.size(); ++i)
        d[i] = geo::to_inverse_depth(s.depth.values[i], geo::depth_kind::depth);
    const double m = geo::lower_median_of_positive(d.data(), d.size());
    std::vector<float> px(d.size()), py(d.size()), pz(d.size()), selected(d.size());
    const auto point = geo::pseudo_3d{}.bind(rows, cols);
    for (std::int64_t r = 0; r < rows; ++r)
        for (std::int64_t c = 0; c < cols; ++c) {
            const auto i = static_cast<std::size_t>(r * cols + c);
            const geo::vec3 p = point(r, c, d[i] / m);
            px[i] = static_cast<float>(p.x), py[i] = static_cast<float>(p.y), pz[i] = static_cast<float>(p.z);
            selected[i] = d[i] > 0 && s.ground.values[i] != 0 ? 1.f : 0.f;
        }
    const geo::point_set<float> points{px.data(), py.data(), pz.data(), selected.data(), rows * cols};
    for (auto _ : state)
        benchmark::DoNotOptimize(geo::least_squares{}(points));
}

/// The NumPy baseline's median-of-20 CPU times (ms) by name, or nothing when numpy cannot be run.
const std::optional<std::map<std::string, double>>& numpy_times()
{
    static const std::optional<std::map<std::string, double>> times = []() -> std::optional<std::map<std::string, double>> {
        if (!std::filesystem::exists("/usr/bin/python3"))
            return std::nullopt;
        const auto& s = scene_512::get();
        const auto dir = std::filesystem::temp_directory_path();
        const std::string depth = (dir / "vita_bench_geometry_depth.npy").string();
        const std::string mask = (dir / "vita_bench_geometry_mask.npy").string();
        vita::io::write_npy(depth, s.depth.values.data(), {s.depth.rows, s.depth.cols});
        vita::io::write_npy(mask, s.ground.values.data(), {s.depth.rows, s.depth.cols});
        // one core, as the vita rows: no BLAS threads behind NumPy's SVD
        const std::string cmd = "OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 /usr/bin/python3 " VITA_SOURCE_DIR
                                "/bench/bench_geometry.py " + depth + " " + mask + " 20 2>/dev/null";
        FILE* pipe = popen(cmd.c_str(), "r");
        if (!pipe)
            return std::nullopt;
        std::map<std::string, double> out;
        char name[64];
        double ms;
        while (std::fscanf(pipe, " %63[a-z0-9_]=%lf", name, &ms) == 2)
            out[name] = ms;
        if (pclose(pipe) != 0 || out.size() != 6)
            return std::nullopt;
        return out;
    }();
    return times;
}

void numpy_row(benchmark::State& state, const char* key)
{
    const auto& t = numpy_times();
    if (!t) {
        state.SkipWithError("/usr/bin/python3 with numpy not available");
        return;
    }
    for (auto _ : state)
        state.SetIterationTime(t->at(key) * 1e-3);
}

void BM_numpy_total(benchmark::State& state) { numpy_row(state, "total_ms"); }
void BM_numpy_per_pixel(benchmark::State& state) { numpy_row(state, "per_pixel_ms"); }
void BM_numpy_plane_fit(benchmark::State& state) { numpy_row(state, "plane_fit_ms"); }
void BM_numpy_svd64_total(benchmark::State& state) { numpy_row(state, "svd64_total_ms"); }
void BM_numpy_svd64_per_pixel(benchmark::State& state) { numpy_row(state, "svd64_per_pixel_ms"); }
void BM_numpy_svd64_plane_fit(benchmark::State& state) { numpy_row(state, "svd64_plane_fit_ms"); }

}  // namespace

BENCHMARK(BM_pseudo_labels_plane_fit)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_pseudo_labels_per_pixel)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_pseudo_labels_total)->Unit(benchmark::kMillisecond);
// The NumPy rows report the script's own median-of-20 CPU timings (manual time, one iteration each;
// the script runs once per process, so repetitions repeat its figures).
BENCHMARK(BM_numpy_plane_fit)->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_numpy_per_pixel)->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_numpy_total)->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_numpy_svd64_plane_fit)->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_numpy_svd64_per_pixel)->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_numpy_svd64_total)->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);

int main(int argc, char** argv)
{
    vita::keep_large_allocations_in_heap();  // see <vita/core/memory.hpp>
    benchmark::Initialize(&argc, argv);
    // the instruction set of vita's dispatched loops (this CPU's best, capped by VITA_ISA), in the header
    benchmark::AddCustomContext("vita_isa", vita::isa::to_string(vita::isa::supported()));
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
