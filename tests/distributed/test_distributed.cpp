// The data-parallel primitives in one process: the launch environment, the single-process
// context, bucket planning, and two Gloo ranks on two threads of this process (a FileStore
// rendezvous on 127.0.0.1) for the collectives and the gradient average. The multi-process
// checks (equivalence with one process, a dead or hung peer) are tests/distributed/*.sh.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

#include <torch/torch.h>

#include <vita/nn/distributed/context.hpp>
#include <vita/nn/distributed/gradient_reducer.hpp>
#include <vita/nn/distributed/launch_environment.hpp>

namespace dist = vita::nn::distributed;
using Catch::Matchers::Contains;

namespace {

void set_launch_env(const char* rank, const char* world, const char* local, const char* addr, const char* port)
{
    const char* names[] = {"RANK", "WORLD_SIZE", "LOCAL_RANK", "MASTER_ADDR", "MASTER_PORT"};
    const char* values[] = {rank, world, local, addr, port};
    for (int i = 0; i < 5; ++i) {
        if (values[i] != nullptr)
            setenv(names[i], values[i], 1);
        else
            unsetenv(names[i]);
    }
}

/// Parameters of chosen sizes and dtypes, one frozen, and a buffer.
struct ParamsImpl : torch::nn::Module
{
    ParamsImpl()
    {
        register_parameter("a", torch::zeros({100}));                          // 400 B
        register_parameter("b", torch::zeros({5, 10}));                        // 200 B
        register_parameter("c", torch::zeros({25}));                           // 100 B
        register_parameter("d", torch::zeros({200}, torch::kFloat64));         // 1600 B
        register_parameter("frozen", torch::zeros({1000}), /*requires_grad=*/false);
        register_parameter("e", torch::zeros({10}));                           // 40 B
        register_buffer("running", torch::zeros({3}));
    }
};
TORCH_MODULE(Params);

/// Runs `body(ctx)` on ranks 0 and 1 of a two-rank Gloo job on two threads; rethrows the first failure.
template <class Body>
void on_two_ranks(const std::string& name, Body body)
{
    const std::string store = "file:/tmp/vita_distributed_test_" + name + "_" + std::to_string(getpid());
    std::remove(store.c_str() + 5);
    std::exception_ptr failure[2];
    std::vector<std::thread> ranks;
    for (int r = 0; r < 2; ++r)
        ranks.emplace_back([&, r] {
            try {
                dist::process_group_options o;
                o.store = store;
                o.timeout = std::chrono::milliseconds(20000);
                auto ctx = dist::context::create({r, 2, r, "127.0.0.1", 29500}, o);
                body(ctx);
            } catch (...) {
                failure[r] = std::current_exception();
            }
        });
    for (auto& t : ranks)
        t.join();
    std::remove(store.c_str() + 5);
    for (auto& f : failure)
        if (f)
            std::rethrow_exception(f);
}

}  // namespace

TEST_CASE("launch_environment reads torchrun's variables and names a bad one", "[distributed][launch_environment]")
{
    set_launch_env(nullptr, nullptr, nullptr, nullptr, nullptr);
    REQUIRE_FALSE(dist::launch_environment::from_env().has_value());

    set_launch_env("3", "4", "1", "node0", "12345");
    const auto e = dist::launch_environment::from_env();
    REQUIRE(e.has_value());
    REQUIRE(e->rank == 3);
    REQUIRE(e->world_size == 4);
    REQUIRE(e->local_rank == 1);
    REQUIRE(e->master_addr == "node0");
    REQUIRE(e->master_port == 12345);

    set_launch_env("4", "4", "0", "node0", "12345");
    REQUIRE_THROWS_WITH(dist::launch_environment::from_env(),
                        Contains("'RANK' is '4'; expected an integer in [0, WORLD_SIZE = 4)"));
    set_launch_env("x", "4", "0", "node0", "12345");
    REQUIRE_THROWS_WITH(dist::launch_environment::from_env(), Contains("'RANK' is 'x'"));
    set_launch_env("0", "0", "0", "node0", "12345");
    REQUIRE_THROWS_WITH(dist::launch_environment::from_env(), Contains("'WORLD_SIZE' is '0'; expected an integer >= 1"));
    set_launch_env("0", "2", "0", "node0", "70000");
    REQUIRE_THROWS_WITH(dist::launch_environment::from_env(), Contains("'MASTER_PORT' is '70000'"));
    set_launch_env("0", "2", "0", nullptr, "29500");
    REQUIRE_THROWS_WITH(dist::launch_environment::from_env(), Contains("'MASTER_ADDR' is not set"));
    set_launch_env(nullptr, "2", "0", "node0", "29500");
    REQUIRE_THROWS_WITH(dist::launch_environment::from_env(), Contains("'RANK' is not set"));
    set_launch_env(nullptr, nullptr, nullptr, nullptr, nullptr);
}

TEST_CASE("a single-process context makes every collective a no-op", "[distributed][context]")
{
    auto ctx = dist::context::single();
    REQUIRE(ctx.rank() == 0);
    REQUIRE(ctx.world_size() == 1);
    REQUIRE(ctx.is_main());
    REQUIRE(ctx.all_reduce_mean(2.5) == 2.5);
    std::vector<torch::Tensor> counts{torch::tensor({3, 4}, torch::kLong)};
    ctx.all_reduce_sum(counts);
    REQUIRE(counts[0].equal(torch::tensor({3, 4}, torch::kLong)));
    ctx.barrier();

    Params m;
    dist::gradient_reducer reducer(ctx, *m);
    m->named_parameters()["a"].mutable_grad() = torch::full({100}, 7.0);
    reducer.reduce();
    REQUIRE(m->named_parameters()["a"].grad().equal(torch::full({100}, 7.0)));
}

TEST_CASE("gradient_reducer cuts the trainable parameters, last first, into buckets of one dtype",
          "[distributed][gradient_reducer]")
{
    auto ctx = dist::context::single();
    Params m;
    // Reverse order: e (40 B) | d (float64, 1600 B: alone, over the cap) | c + b (300 B) | a (400 B:
    // c + b + a would be 700 B > 500 B). The frozen parameter is left out.
    dist::gradient_reducer reducer(ctx, *m, 500);
    REQUIRE(reducer.bucket_count() == 4);
    REQUIRE(reducer.bytes_per_step() == 40 + 1600 + 100 + 200 + 400);
    REQUIRE(dist::gradient_reducer(ctx, *m).bucket_count() == 3);  // 25 MiB: e | d | c, b, a (dtype changes cut)
    REQUIRE(dist::gradient_reducer(ctx, *m, 1).bucket_count() == 5);
    REQUIRE_THROWS_WITH(dist::gradient_reducer(ctx, *m, 0), Contains("'bucket_bytes' is 0"));
}

TEST_CASE("context::create rejects an unknown backend, store or timeout", "[distributed][context]")
{
    const dist::launch_environment env{0, 2, 0, "127.0.0.1", 29500};
    dist::process_group_options o;
    o.backend = "mpi";
    REQUIRE_THROWS_WITH(dist::context::create(env, o), Contains("'options.backend' is 'mpi'; expected 'gloo' or 'nccl'"));
    o = {};
    o.store = "etcd";
    REQUIRE_THROWS_WITH(dist::context::create(env, o), Contains("'options.store' is 'etcd'"));
    o = {};
    o.timeout = std::chrono::milliseconds(0);
    REQUIRE_THROWS_WITH(dist::context::create(env, o), Contains("'options.timeout' is 0 ms"));
    REQUIRE_THROWS_WITH(dist::context::create({2, 2, 0, "127.0.0.1", 29500}, {}), Contains("'env.rank' is 2"));
#if !VITA_DISTRIBUTED_HAS_NCCL
    o = {};
    o.backend = "nccl";
    REQUIRE_THROWS_WITH(dist::context::create({0, 1, 0, "127.0.0.1", 29500}, o), Contains("without NCCL"));
#endif
}

#if VITA_DISTRIBUTED_HAS_GLOO
TEST_CASE("two Gloo ranks: broadcast, sums, means and the averaged gradient", "[distributed][gloo]")
{
    struct seen
    {
        torch::Tensor a_grad, d_grad, e_grad, b, running;
        torch::Tensor counts;
        double mean = 0;
        std::size_t buckets = 0;
    } result[2];
    on_two_ranks("collectives", [&](dist::context& ctx) {
        const int r = ctx.rank();
        torch::manual_seed(static_cast<std::uint64_t>(r));
        Params m;
        {
            torch::NoGradGuard no_grad;
            for (auto& p : m->parameters())
                p.uniform_();
            m->named_buffers()["running"].fill_(r + 10.0);
        }
        ctx.broadcast(*m);
        auto params = m->named_parameters();
        dist::gradient_reducer reducer(ctx, *m, 500);  // 4 buckets, as above
        params["a"].mutable_grad() = torch::full({100}, r == 0 ? 1.0 : 2.0);
        params["b"].mutable_grad() = torch::zeros({5, 10});
        params["c"].mutable_grad() = torch::zeros({25});
        params["d"].mutable_grad() = torch::arange(200, torch::kFloat64) * (r + 1);
        if (r == 0)  // e is unused on rank 1: zeros there, so the mean is half of rank 0's
            params["e"].mutable_grad() = torch::full({10}, 4.0);
        reducer.reduce();
        std::vector<torch::Tensor> counts{torch::tensor({3 + r, 40}, torch::kLong)};
        ctx.all_reduce_sum(counts);
        result[r] = {params["a"].grad().clone(), params["d"].grad().clone(), params["e"].grad().clone(),
                     params["b"].detach().clone(), m->named_buffers()["running"].clone(), counts[0],
                     ctx.all_reduce_mean(r == 0 ? 1.0 : 4.0), reducer.bucket_count()};
        ctx.barrier();
    });
    for (const auto& s : result) {
        REQUIRE(s.buckets == 4);
        REQUIRE(s.a_grad.equal(torch::full({100}, 1.5)));
        REQUIRE(s.d_grad.equal(torch::arange(200, torch::kFloat64) * 1.5));
        REQUIRE(s.e_grad.equal(torch::full({10}, 2.0)));
        REQUIRE(s.counts.equal(torch::tensor({7, 80}, torch::kLong)));
        REQUIRE(s.mean == 2.5);
        REQUIRE(s.running.equal(torch::full({3}, 10.0)));  // rank 0's buffer
    }
    REQUIRE(result[0].b.equal(result[1].b));  // rank 0's parameters on both
}
#endif
