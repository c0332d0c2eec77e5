// The bird's-eye map (vita/bev) on one core: one 512x512 frame (a synthetic drive's view: exact
// depth, T = its evaluation label, C = 0.8) into a 20 m x 20 m robot-centred grid at 5 cm
// (400 x 400 cells) with each cell policy, and the accumulation of that frame into a map (decay
// and update over the grid, and the rolling window's shift). Baseline in the same run:
// BM_pixel_pass, the same loop over the pixels with the back-projection and transform but
// without cells (a checksum of the points): the ratio rasterise / pixel pass is the cost of the
// scatter into cells and of the cell pass. Results and command: docs/performance.md, "Bird's-eye map".
#include <benchmark/benchmark.h>

#include <vector>

#include <vita/bev/accumulate.hpp>
#include <vita/bev/rasterise.hpp>
#include <vita/synth/render.hpp>
#include <vita/synth/sequence.hpp>

namespace {

struct frame_512
{
    std::vector<float> depth, t, c;
    vita::bev::projection projection;

    static const frame_512& get()
    {
        static const frame_512 f = [] {
            vita::synth::scene_options o;
            o.width = o.height = 512;
            o.biome = vita::synth::biome::dry_grassland;
            const auto scene = vita::synth::generate_scene(11, o);
            const auto pose = vita::synth::plan_drive(scene, {1, 0.5}).front();
            const auto rendered = vita::synth::render(vita::synth::at_pose(scene, pose));
            const auto label = vita::synth::evaluation_label(rendered);
            const auto& k = scene.camera.k;
            frame_512 out{rendered.depth, std::vector<float>(label.begin(), label.end()), std::vector<float>(label.size(), 0.8f),
                          {{k.fx, k.fy, k.cx, k.cy}, pose.camera_to_robot, {}, 20.0, 2.0}};
            return out;
        }();
        return f;
    }

    vita::bev::pixel_maps<float> maps() const { return {{depth.data(), 512, 512}, {t.data(), 512, 512}, {c.data(), 512, 512}}; }
};

const vita::bev::grid_spec grid_20m = vita::bev::grid_spec::centred(20, 20, 0.05);

void BM_pixel_pass(benchmark::State& state)
{
    const auto& f = frame_512::get();
    const auto k = f.projection.intrinsics.bind(512, 512);
    for (auto _ : state) {
        double sum = 0;
        for (int r = 0; r < 512; ++r)
            for (int c = 0; c < 512; ++c) {
                const float z = f.depth[static_cast<std::size_t>(r * 512 + c)];
                if (!(z > 0 && z <= 20.0f))
                    continue;
                const auto q = f.projection.camera_to_robot(k.at_depth(r, c, z));
                sum += q.x + q.y + f.t[static_cast<std::size_t>(r * 512 + c)];
            }
        benchmark::DoNotOptimize(sum);
    }
}
BENCHMARK(BM_pixel_pass)->Unit(benchmark::kMillisecond);

template <class Policy>
void BM_rasterise(benchmark::State& state)
{
    const auto& f = frame_512::get();
    std::size_t known = 0;
    for (auto _ : state) {
        const auto layers = vita::bev::rasterise(f.maps(), f.projection, grid_20m, Policy{});
        known = layers.known_cells();
        benchmark::DoNotOptimize(layers.traversability.data());
    }
    state.counters["known_cells"] = static_cast<double>(known);
}
BENCHMARK_TEMPLATE(BM_rasterise, vita::bev::confidence_weighted_mean)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_rasterise, vita::bev::worst_case)->Unit(benchmark::kMillisecond);

template <class Update>
void BM_accumulate(benchmark::State& state)
{
    const auto& f = frame_512::get();
    const auto frame = vita::bev::rasterise(f.maps(), f.projection, grid_20m);
    vita::bev::bev_map<Update> map{{grid_20m, 0.99}};
    for (int i = 0; i < 20; ++i)
        map.add(frame);  // a map whose observed cells decay
    for (auto _ : state)
        map.add(frame);
    benchmark::DoNotOptimize(map.cells().data());
}
BENCHMARK_TEMPLATE(BM_accumulate, vita::bev::confidence_weighted)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_accumulate, vita::bev::log_odds)->Unit(benchmark::kMillisecond);

void BM_recentre(benchmark::State& state)
{
    vita::bev::bev_map<> map{{grid_20m, 0.99}};
    double x = 0;
    for (auto _ : state) {
        x += 0.5;  // half a metre per frame: a 10-cell shift
        map.recentre(x, 0.0);
    }
}
BENCHMARK(BM_recentre)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
