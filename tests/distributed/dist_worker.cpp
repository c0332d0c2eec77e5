// dist_worker: the multi-process check and benchmark of vita's data-parallel primitives.
//
//   dist_worker train --out DIR [--nproc N] …   K SGD steps of a small conv + MLP classifier on a
//       fixed random data set, sharded over N ranks (the launcher of apps/vita/launch.hpp starts
//       them on 127.0.0.1, Gloo): each rank writes DIR/initial.rank<r>.npy (its weights after the
//       broadcast), DIR/weights.rank<r>.npy (after K steps); rank 0 writes DIR/confusion.npy (the
//       all-reduced confusion counts of a sharded evaluation). --fail-rank/--fail-after/--fail-how
//       make one rank die or hang after its n-th gradient all-reduce; --bench prints images/s and
//       the all-reduce time per step.
//   dist_worker compare A.npy B.npy [--tolerance T | --differ-by D]   exit 1 unless max |A − B| <= T
//       (T = 0: bit-identical) or, with --differ-by, max |A − B| >= D.
//   dist_worker buckets [--bucket-mb M]   the a5-vita B+ model's gradient bytes and bucket count.
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <torch/torch.h>

#include <vita/io/npy.hpp>
#include <vita/nn/distributed/context.hpp>
#include <vita/nn/distributed/gradient_reducer.hpp>
#include <vita/nn/distributed/launch_environment.hpp>
#include <vita/nn/vita_model/config.hpp>
#include <vita/nn/vita_model/vita_model.hpp>
#include <vita/data/order.hpp>
#include <vita/train/shard.hpp>

#include "launch.hpp"

namespace dist = vita::nn::distributed;

namespace {

constexpr std::int64_t classes = 4;

/// conv 3×3 (1 → width) · ReLU · 2×2 average pool · linear (→ hidden) · ReLU · linear (→ 4 classes).
struct TinyNetImpl : torch::nn::Module
{
    TinyNetImpl(std::int64_t side, std::int64_t width, std::int64_t hidden)
        : conv(register_module("conv", torch::nn::Conv2d(torch::nn::Conv2dOptions(1, width, 3).padding(1)))),
          fc1(register_module("fc1", torch::nn::Linear(width * (side / 2) * (side / 2), hidden))),
          fc2(register_module("fc2", torch::nn::Linear(hidden, classes)))
    {
    }
    torch::Tensor forward(const torch::Tensor& x)
    {
        auto h = torch::avg_pool2d(torch::relu(conv(x)), 2);
        return fc2(torch::relu(fc1(h.flatten(1))));
    }
    torch::nn::Conv2d conv;
    torch::nn::Linear fc1, fc2;
};
TORCH_MODULE(TinyNet);

struct train_options
{
    std::string out;
    int nproc = 1;
    int steps = 6;
    int global_batch = 8;
    int samples = 48;
    int seed = 1;
    int side = 8;
    int width = 8;
    int hidden = 32;
    std::string optimizer = "sgd";
    int timeout_ms = 60000;
    int grace_ms = 10000;
    std::string store = "tcp";
    double bucket_mb = 25;
    int fail_rank = -1;
    int fail_after = 1;
    std::string fail_how = "kill";
    bool bench = false;
};

/// Every parameter of `m`, flattened in registration order, as float32.
std::vector<float> flat_weights(torch::nn::Module& m)
{
    std::vector<torch::Tensor> flat;
    for (const auto& p : m.parameters())
        flat.push_back(p.detach().reshape({-1}).to(torch::kFloat32));
    const auto all = torch::cat(flat).contiguous();
    return {all.data_ptr<float>(), all.data_ptr<float>() + all.numel()};
}

void write_weights(torch::nn::Module& m, const std::string& path)
{
    const auto w = flat_weights(m);
    vita::io::write_npy(path, w.data(), {static_cast<std::int64_t>(w.size())});
}

void fail_now(const std::string& how)
{
    std::fflush(stdout);
    if (how == "kill")
        std::raise(SIGKILL);
    if (how == "hang")
        std::this_thread::sleep_for(std::chrono::hours(1));
    std::_Exit(3);
}

int train(const train_options& o, int argc, char** argv)
{
    const auto env = dist::launch_environment::from_env();
    if (!env && o.nproc > 1) {
        vita::app::launch_options l;
        l.grace = std::chrono::milliseconds(o.grace_ms);
        return vita::app::run_workers(argc, argv, o.nproc, l);
    }
    dist::process_group_options pg;
    pg.timeout = std::chrono::milliseconds(o.timeout_ms);
    pg.store = o.store;
    auto ctx = env ? dist::context::create(*env, pg) : dist::context::single();
    const auto world = static_cast<std::size_t>(ctx.world_size());
    const auto rank = static_cast<std::size_t>(ctx.rank());
    if (o.global_batch % ctx.world_size() != 0)
        throw CLI::ValidationError("--global-batch", std::to_string(o.global_batch) + " is not a multiple of the " +
                                                         std::to_string(world) + " ranks");
    const auto local_batch = static_cast<std::size_t>(o.global_batch) / world;
    if (env) {  // started by the launcher, which executes this program by its resolved path
        char name[64] = {};
        if (std::FILE* comm = std::fopen("/proc/self/comm", "r")) {
            if (std::fgets(name, sizeof name, comm))
                name[std::strcspn(name, "\n")] = '\0';
            std::fclose(comm);
        }
        std::printf("dist_worker: rank %zu of %zu runs as '%s'\n", rank, world, name);
    }

    // The same data on every rank; different initial weights on every rank (the broadcast must fix them).
    torch::manual_seed(static_cast<std::uint64_t>(o.seed));
    const auto images = torch::randn({o.samples, 1, o.side, o.side});
    const auto labels = torch::randint(classes, {o.samples}, torch::TensorOptions().dtype(torch::kLong));
    torch::manual_seed(static_cast<std::uint64_t>(o.seed) + 1000 + rank);
    TinyNet model(o.side, o.width, o.hidden);
    ctx.broadcast(*model);
    write_weights(*model, o.out + "/initial.rank" + std::to_string(rank) + ".npy");

    dist::gradient_reducer reducer(ctx, *model, static_cast<std::size_t>(o.bucket_mb * (1 << 20)));
    std::unique_ptr<torch::optim::Optimizer> opt;
    if (o.optimizer == "sgd")
        opt = std::make_unique<torch::optim::SGD>(model->parameters(), torch::optim::SGDOptions(0.1).momentum(0.9));
    else
        opt = std::make_unique<torch::optim::AdamW>(model->parameters(), torch::optim::AdamWOptions(1e-3));

    const std::size_t n = static_cast<std::size_t>(o.samples);
    const std::size_t per_rank = vita::train::shard(vita::data::epoch_order(n, o.seed, 0, true), rank, world).size();
    const std::size_t steps_per_epoch = per_rank / local_batch;
    if (steps_per_epoch == 0)
        throw CLI::ValidationError("--global-batch", "is larger than the data set of --samples");
    using clock = std::chrono::steady_clock;
    double reduce_seconds = 0;
    clock::time_point timed_from{};
    int reduces = 0;
    for (int step = 0; step < o.steps; ++step) {
        if (step == 1)
            timed_from = clock::now();  // step 0 warms up allocations and connections
        const std::size_t epoch = static_cast<std::size_t>(step) / steps_per_epoch;
        const std::size_t first = (static_cast<std::size_t>(step) % steps_per_epoch) * local_batch;
        const auto mine = vita::train::shard(vita::data::epoch_order(n, o.seed, epoch, true), rank, world);
        std::vector<std::int64_t> batch(mine.begin() + static_cast<long>(first),
                                        mine.begin() + static_cast<long>(first + local_batch));
        const auto index = torch::tensor(batch, torch::TensorOptions().dtype(torch::kLong));
        opt->zero_grad();
        const auto loss = torch::cross_entropy_loss(model->forward(images.index_select(0, index)),
                                                    labels.index_select(0, index));
        loss.backward();
        const auto t0 = clock::now();
        reducer.reduce();
        if (step >= 1)
            reduce_seconds += std::chrono::duration<double>(clock::now() - t0).count();
        if (++reduces == o.fail_after && ctx.rank() == o.fail_rank)
            fail_now(o.fail_how);
        opt->step();
    }
    const double seconds = o.steps > 1 ? std::chrono::duration<double>(clock::now() - timed_from).count() : 0;
    write_weights(*model, o.out + "/weights.rank" + std::to_string(rank) + ".npy");

    // A sharded evaluation: every rank counts its positions of the (padded) order that are real
    // samples; the all-reduced counts are those of one process.
    torch::NoGradGuard no_grad;
    auto confusion = torch::zeros({classes, classes}, torch::TensorOptions().dtype(torch::kLong));
    const auto order = vita::data::epoch_order(n, o.seed, 0, true);
    const auto mine = vita::train::shard(order, rank, world);
    for (std::size_t i = 0; i < mine.size(); ++i) {
        if (rank + i * world >= n)
            continue;  // a padded repeat
        const auto s = static_cast<std::int64_t>(mine[i]);
        const auto predicted = model->forward(images.narrow(0, s, 1)).argmax(1).item<std::int64_t>();
        confusion[labels[s].item<std::int64_t>()][predicted] += 1;
    }
    std::vector<torch::Tensor> counts{confusion};
    ctx.all_reduce_sum(counts);
    if (ctx.is_main()) {
        const auto c = counts[0].contiguous();
        vita::io::write_npy(o.out + "/confusion.npy", c.data_ptr<std::int64_t>(), {classes, classes});
        std::printf("dist_worker: %zu rank(s), %d steps of global batch %d, %zu bucket(s), %zu bytes all-reduced per step\n",
                    world, o.steps, o.global_batch, reducer.bucket_count(), reducer.bytes_per_step());
        if (o.bench && o.steps > 1)
            std::printf("dist_worker bench: %.1f images/s, all-reduce %.3f ms/step (%.1f%% of the step)\n",
                        (o.steps - 1) * o.global_batch / seconds, 1e3 * reduce_seconds / (o.steps - 1),
                        100 * reduce_seconds / seconds);
    }
    ctx.barrier();
    return 0;
}

int compare(const std::string& a, const std::string& b, double tolerance, double differ_by)
{
    const auto x = vita::io::read_npy<double>(a);
    const auto y = vita::io::read_npy<double>(b);
    if (x.shape != y.shape) {
        std::fprintf(stderr, "compare: '%s' and '%s' differ in shape\n", a.c_str(), b.c_str());
        return 1;
    }
    double worst = 0;
    std::size_t differing = 0;
    for (std::size_t i = 0; i < x.values.size(); ++i) {
        worst = std::max(worst, std::abs(x.values[i] - y.values[i]));
        differing += std::memcmp(&x.values[i], &y.values[i], sizeof(double)) != 0;
    }
    const bool ok = differ_by > 0 ? worst >= differ_by : (tolerance == 0 ? differing == 0 : worst <= tolerance);
    std::printf("compare %s %s: %zu values, %zu differ in their bits, max |a - b| = %.3g (%s %.3g): %s\n", a.c_str(),
                b.c_str(), x.values.size(), differing, worst, differ_by > 0 ? "must be >=" : "must be <=",
                differ_by > 0 ? differ_by : tolerance, ok ? "ok" : "FAILED");
    return ok ? 0 : 1;
}

int buckets(double bucket_mb)
{
    namespace vm = vita::nn::vita_model;
    torch::manual_seed(0);
    vm::VitaModel model(vm::preset("a5-vita").model);
    auto ctx = dist::context::single();
    dist::gradient_reducer reducer(ctx, *model, static_cast<std::size_t>(bucket_mb * (1 << 20)));
    std::int64_t trainable = 0;
    for (const auto& p : model->parameters())
        trainable += p.requires_grad() ? p.numel() : 0;
    std::printf("a5-vita (SAM2.1 Hiera-B+, 512): %lld trainable parameters, %zu bytes all-reduced per step in %zu "
                "bucket(s) of at most %g MiB\n",
                static_cast<long long>(trainable), reducer.bytes_per_step(), reducer.bucket_count(), bucket_mb);
    return 0;
}

}  // namespace

int main(int argc, char** argv)
{
    CLI::App app{"dist_worker: multi-process checks and benchmark of vita's data-parallel primitives"};
    app.require_subcommand(1);
    train_options o;
    auto* t = app.add_subcommand("train", "K steps of a small classifier, sharded over the ranks");
    t->add_option("--out", o.out, "folder for the .npy files")->required();
    t->add_option("--nproc", o.nproc, "worker processes to launch")->check(CLI::Range(1, 64));
    t->add_option("--steps", o.steps)->check(CLI::Range(1, 1 << 20));
    t->add_option("--global-batch", o.global_batch)->check(CLI::Range(1, 1 << 20));
    t->add_option("--samples", o.samples)->check(CLI::Range(1, 1 << 24));
    t->add_option("--seed", o.seed);
    t->add_option("--side", o.side, "image side (even)")->check(CLI::Range(2, 1024));
    t->add_option("--width", o.width, "conv channels")->check(CLI::Range(1, 4096));
    t->add_option("--hidden", o.hidden, "MLP width")->check(CLI::Range(1, 1 << 16));
    t->add_option("--optimizer", o.optimizer)->check(CLI::IsMember({"sgd", "adamw"}));
    t->add_option("--timeout-ms", o.timeout_ms)->check(CLI::Range(1, 1 << 30));
    t->add_option("--grace-ms", o.grace_ms, "launcher: grace before stopping the survivors")->check(CLI::Range(0, 1 << 30));
    t->add_option("--store", o.store, "tcp or file:<path>");
    t->add_option("--bucket-mb", o.bucket_mb)->check(CLI::PositiveNumber);
    t->add_option("--fail-rank", o.fail_rank, "this rank fails after --fail-after all-reduces");
    t->add_option("--fail-after", o.fail_after)->check(CLI::Range(1, 1 << 20));
    t->add_option("--fail-how", o.fail_how)->check(CLI::IsMember({"kill", "hang", "exit"}));
    t->add_flag("--bench", o.bench, "print images/s and the all-reduce time per step");
    std::string a, b;
    double tolerance = 0, differ_by = 0;
    auto* c = app.add_subcommand("compare", "compare two .npy files");
    c->add_option("a", a)->required();
    c->add_option("b", b)->required();
    c->add_option("--tolerance", tolerance, "max |a - b| (0: bit-identical)")->check(CLI::NonNegativeNumber);
    c->add_option("--differ-by", differ_by, "require max |a - b| >= this instead")->check(CLI::NonNegativeNumber);
    double bucket_mb = 25;
    auto* k = app.add_subcommand("buckets", "gradient bytes and buckets of the a5-vita B+ model");
    k->add_option("--bucket-mb", bucket_mb)->check(CLI::PositiveNumber);
    try {
        app.parse(argc, argv);
        if (*t)
            return train(o, argc, argv);
        if (*c)
            return compare(a, b, tolerance, differ_by);
        return buckets(bucket_mb);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    }
}
