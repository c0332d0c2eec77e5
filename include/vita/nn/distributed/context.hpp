#pragma once
/// @file
/// One rank's view of a data-parallel job on torch's c10d: the rendezvous store, the process
/// group (Gloo on CPU, NCCL on CUDA) and the few collectives a trainer needs, each of which
/// fails within the timeout with a message naming the rank that did not take part, never a
/// silent hang.
///
/// @code
/// namespace dist = vita::nn::distributed;
/// auto ctx = env ? dist::context::create(*env, {/*backend=*/"gloo"}) : dist::context::single();
/// ctx.broadcast(*model);                        // rank 0's initial weights everywhere
/// @endcode
///
/// Gloo needs its headers (Debian: libgloo-dev, the same source as the libgloo0 that LibTorch
/// links); without them this header still compiles, `single()` works and `create(…, "gloo")`
/// throws saying so. NCCL is compiled in where LibTorch was built with it (`USE_C10D_NCCL`).

#include <chrono>
#include <cstdint>
#include <exception>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include <torch/torch.h>

#include <torch/csrc/distributed/c10d/FileStore.hpp>
#include <torch/csrc/distributed/c10d/Store.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#include <torch/csrc/distributed/c10d/Types.hpp>
#include <torch/csrc/distributed/c10d/Work.hpp>

#if defined(USE_C10D_GLOO) && __has_include(<gloo/context.h>)
#define VITA_DISTRIBUTED_HAS_GLOO 1
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#else
#define VITA_DISTRIBUTED_HAS_GLOO 0
#endif
#if defined(USE_C10D_NCCL)
#define VITA_DISTRIBUTED_HAS_NCCL 1
#include <c10/cuda/CUDAFunctions.h>
#include <torch/csrc/distributed/c10d/ProcessGroupNCCL.hpp>
#else
#define VITA_DISTRIBUTED_HAS_NCCL 0
#endif

#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/nn/distributed/launch_environment.hpp>

namespace vita::nn::distributed {

/// A collective failed: a peer exited, hung past the timeout, or the network broke. `what()`
/// names this rank and, where the store can tell, the rank that did not take part.
class peer_error : public std::runtime_error
{
public:
    explicit peer_error(const std::string& message) : std::runtime_error("vita: " + message) {}
};

/// How to build the process group.
struct process_group_options
{
    /// "gloo" (CPU tensors; every build with distributed support) or "nccl" (CUDA tensors; the
    /// rank uses GPU `local_rank`).
    std::string backend = "gloo";
    /// How long rendezvous and every collective may wait for the slowest rank before throwing
    /// `peer_error`; > 0. torch's default is 30 min; 60 s here, so that a dead peer surfaces soon.
    std::chrono::milliseconds timeout{60000};
    /// Rendezvous: "tcp" (a `c10d::TCPStore` served by rank 0 at MASTER_ADDR:MASTER_PORT) or
    /// "file:<path>" (a `c10d::FileStore` on a file every rank can reach, e.g. on a shared
    /// file system; the file must not exist or be left over from another run).
    std::string store = "tcp";
};

namespace detail {

/// The collectives of one c10d process group, erased of its type: LibTorch 1.13's groups derive
/// from `c10d::ProcessGroup`, 2.x's from `c10d::Backend`; both have these member functions.
struct process_group_calls
{
    std::function<c10::intrusive_ptr<c10d::Work>(std::vector<at::Tensor>&)> all_reduce_sum;
    std::function<c10::intrusive_ptr<c10d::Work>(std::vector<at::Tensor>&)> broadcast_from_0;
    std::function<c10::intrusive_ptr<c10d::Work>()> barrier;
};

template <class Group>
process_group_calls calls_of(c10::intrusive_ptr<Group> group)
{
    process_group_calls c;
    c.all_reduce_sum = [group](std::vector<at::Tensor>& t) { return group->allreduce(t, c10d::AllreduceOptions{}); };
    c.broadcast_from_0 = [group](std::vector<at::Tensor>& t) { return group->broadcast(t, c10d::BroadcastOptions{}); };
    c.barrier = [group] { return group->barrier(c10d::BarrierOptions{}); };
    return c;
}

/// `host` is an IPv4 loopback address or "localhost".
inline bool is_loopback(const std::string& host) { return host == "localhost" || host.rfind("127.", 0) == 0; }

/// The first line of an exception message (c10 errors append a C++ backtrace).
inline std::string first_line(const std::exception& e)
{
    std::string s = e.what();
    return s.substr(0, s.find('\n'));
}

}  // namespace detail

/// One rank's view of a data-parallel job: its rank, the world size and the c10d process group.
///
/// Every collective below is called by every rank in the same order (as with any c10d group).
/// Each one first counts itself in the store under "vita/collectives/<rank>" (one small store
/// round trip), so that when a collective fails — a peer's socket closed, or the backend's
/// timeout passed — the ranks whose count is behind this rank's are the ones that never got
/// there, and the `peer_error` names them: "all_reduce failed on rank 0 of 2: rank 1 did not
/// reach collective call 3 (it made 1) …". When a TCP store is gone, rank 0 (which serves it)
/// is named. Move-only: the count of calls made belongs to one object per rank.
class context
{
public:
    context(context&&) = default;
    context& operator=(context&&) = default;
    context(const context&) = delete;
    context& operator=(const context&) = delete;

    /// Joins the job described by `env`: rendezvous through the store, then the process group.
    /// Blocks until all `env.world_size` ranks have joined or `options.timeout` has passed.
    /// @throws vita::argument_error for an unknown backend or store, a timeout <= 0, or a
    ///         backend this LibTorch lacks; `peer_error` when rendezvous fails.
    static context create(const launch_environment& env, const process_group_options& options);

    /// A job of one process without a process group: every collective is a no-op (the mean of
    /// x is x), so a trainer calls them unconditionally.
    static context single() { return context{}; }

    int rank() const { return rank_; }
    int world_size() const { return world_size_; }
    bool is_main() const { return rank_ == 0; }          ///< rank 0 alone writes checkpoints and logs
    const std::string& backend() const { return backend_; }  ///< "gloo", "nccl", or "none" (single)
    /// The device collectives run on: CPU for Gloo, CUDA `local_rank` for NCCL.
    torch::Device device() const { return device_; }

    /// Copies rank 0's parameters and buffers into `m` on every rank (before training, so that
    /// every rank starts from the same weights whatever its seed). `m` must have the same
    /// structure on every rank.
    void broadcast(torch::nn::Module& m)
    {
        if (world_size_ == 1)
            return;
        torch::NoGradGuard no_grad;
        std::vector<torch::Tensor> tensors = m.parameters();
        const auto buffers = m.buffers();
        tensors.insert(tensors.end(), buffers.begin(), buffers.end());
        std::vector<std::vector<at::Tensor>> staged;
        std::vector<c10::intrusive_ptr<c10d::Work>> works;
        count("broadcast");
        try {
            for (auto& t : tensors) {
                staged.push_back({t.to(device_).contiguous()});
                works.push_back(calls_.broadcast_from_0(staged.back()));
            }
            wait_all(works);
        } catch (const std::exception& e) {
            fail("broadcast", e);
        }
        for (std::size_t i = 0; i < tensors.size(); ++i)
            if (!staged[i][0].is_same(tensors[i]))
                tensors[i].copy_(staged[i][0]);
    }

    /// Sums each tensor over the ranks, in place (e.g. confusion counts: int64 sums are exact,
    /// so metrics of a sharded evaluation equal those of one process).
    void all_reduce_sum(std::vector<torch::Tensor>& ts)
    {
        if (world_size_ == 1)
            return;
        std::vector<std::vector<at::Tensor>> staged;
        std::vector<c10::intrusive_ptr<c10d::Work>> works;
        count("all_reduce");
        try {
            // One call per tensor: given several, c10d would also sum them with each other.
            for (auto& t : ts) {
                staged.push_back({t.to(device_).contiguous()});
                works.push_back(calls_.all_reduce_sum(staged.back()));
            }
            wait_all(works);
        } catch (const std::exception& e) {
            fail("all_reduce", e);
        }
        for (std::size_t i = 0; i < ts.size(); ++i)
            if (!staged[i][0].is_same(ts[i]))
                ts[i].copy_(staged[i][0]);
    }

    /// The mean of `x` over the ranks, \f$\frac{1}{W}\sum_r x_r\f$, summed in double.
    double all_reduce_mean(double x)
    {
        std::vector<torch::Tensor> t{torch::full({1}, x, torch::TensorOptions().dtype(torch::kFloat64))};
        all_reduce_sum(t);
        return t[0].item<double>() / world_size_;
    }

    /// Waits until every rank has called it.
    void barrier()
    {
        if (world_size_ == 1)
            return;
        count("barrier");
        try {
            std::vector<c10::intrusive_ptr<c10d::Work>> works{calls_.barrier()};
            wait_all(works);
        } catch (const std::exception& e) {
            fail("barrier", e);
        }
    }

    /// Runs `launch(works)` — which starts collectives on the process group and appends their
    /// handles — then waits for them, turning a failure into `peer_error` as above. For
    /// `gradient_reducer`, which launches one all-reduce per bucket.
    template <class Launch>
    void run_all_reduce(Launch&& launch)
    {
        std::vector<c10::intrusive_ptr<c10d::Work>> works;
        count("all_reduce");
        try {
            launch(calls_.all_reduce_sum, works);
            wait_all(works);
        } catch (const std::exception& e) {
            fail("all_reduce", e);
        }
    }

private:
    context() = default;

    void count(const char* what)
    {
        ++calls_made_;
        try {
            store_->add(count_key(rank_), 1);
        } catch (const std::exception& e) {
            fail(what, e);
        }
    }

    void wait_all(std::vector<c10::intrusive_ptr<c10d::Work>>& works) const
    {
        for (auto& w : works)
            w->wait(timeout_);
    }

    static std::string count_key(int rank) { return "vita/collectives/" + std::to_string(rank); }

    /// Throws `peer_error` for a failed collective, naming the ranks whose count is behind ours.
    [[noreturn]] void fail(const char* what, const std::exception& cause) const
    {
        std::string who;
        try {
            for (int r = 0; r < world_size_; ++r) {
                const std::int64_t made = r == rank_ ? calls_made_ : store_->add(count_key(r), 0);
                if (made < calls_made_)
                    who += (who.empty() ? "" : "; ") + std::string("rank ") + std::to_string(r) +
                           " did not reach collective call " + std::to_string(calls_made_) + " (it made " +
                           std::to_string(made) + ")";
            }
            if (who.empty())
                who = "a peer failed during it (every rank reached it)";
        } catch (const std::exception&) {
            who = tcp_store_ ? "the rendezvous store is unreachable, so rank 0 (which serves it) is gone"
                             : "the rendezvous file store is unreachable, so no rank can be named";
        }
        throw peer_error(std::string(what) + " failed on rank " + std::to_string(rank_) + " of " +
                         std::to_string(world_size_) + " (" + backend_ + ", timeout " +
                         std::to_string(timeout_.count()) + " ms): " + who + " [" + detail::first_line(cause) +
                         "]");
    }

    int rank_ = 0;
    int world_size_ = 1;
    std::string backend_ = "none";
    torch::Device device_ = torch::kCPU;
    std::chrono::milliseconds timeout_{0};
    c10::intrusive_ptr<c10d::Store> store_;
    bool tcp_store_ = false;  ///< a TCPStore, served by rank 0 (else a FileStore)
    detail::process_group_calls calls_;
    std::int64_t calls_made_ = 0;
};

inline context context::create(const launch_environment& env, const process_group_options& options)
{
    check_arg(env.world_size >= 1, "env.world_size", "is " + std::to_string(env.world_size) + "; expected >= 1");
    check_arg(env.rank >= 0 && env.rank < env.world_size, "env.rank",
              "is " + std::to_string(env.rank) + "; expected a rank in [0, world_size = " +
                  std::to_string(env.world_size) + ")");
    check_arg(env.master_port >= 1 && env.master_port <= 65535, "env.master_port",
              "is " + std::to_string(env.master_port) + "; expected a port in [1, 65535]");
    check_arg(options.timeout.count() > 0, "options.timeout",
              "is " + std::to_string(options.timeout.count()) + " ms; expected > 0");
    const bool file_store = options.store.rfind("file:", 0) == 0;
    check_arg(options.store == "tcp" || (file_store && options.store.size() > 5), "options.store",
              "is '" + options.store + "'; expected 'tcp' or 'file:<path>'");
    check_arg(options.backend == "gloo" || options.backend == "nccl", "options.backend",
              "is '" + options.backend + "'; expected 'gloo' or 'nccl'");

    context c;
    c.rank_ = env.rank;
    c.world_size_ = env.world_size;
    c.backend_ = options.backend;
    c.timeout_ = options.timeout;
    try {
        if (file_store) {
            c.store_ = c10::make_intrusive<c10d::FileStore>(options.store.substr(5), env.world_size);
        } else {
            c10d::TCPStoreOptions o;
            o.port = static_cast<std::uint16_t>(env.master_port);
            o.isServer = env.rank == 0;
            o.numWorkers = static_cast<std::size_t>(env.world_size);
            o.waitWorkers = true;
            o.timeout = options.timeout;
            c.store_ = c10::make_intrusive<c10d::TCPStore>(env.master_addr, o);
            c.tcp_store_ = true;
        }
    } catch (const std::exception& e) {
        throw peer_error("rendezvous failed on rank " + std::to_string(env.rank) + " of " +
                         std::to_string(env.world_size) + " through store '" + options.store + "' at " +
                         env.master_addr + ":" + std::to_string(env.master_port) + " within " +
                         std::to_string(options.timeout.count()) + " ms [" + detail::first_line(e) + "]");
    }
    try {
        if (options.backend == "gloo") {
#if VITA_DISTRIBUTED_HAS_GLOO
            auto o = c10d::ProcessGroupGloo::Options::create(options.timeout);
            // The interface Gloo binds: GLOO_SOCKET_IFNAME as torch does; loopback for a job on
            // 127.0.0.1; otherwise the address this host's name resolves to.
            if (const char* ifname = std::getenv("GLOO_SOCKET_IFNAME"); ifname != nullptr && *ifname != '\0')
                o->devices.push_back(c10d::ProcessGroupGloo::createDeviceForInterface(ifname));
            else if (detail::is_loopback(env.master_addr))
                o->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1"));
            else
                o->devices.push_back(c10d::ProcessGroupGloo::createDefaultDevice());
            c.calls_ = detail::calls_of(
                c10::make_intrusive<c10d::ProcessGroupGloo>(c.store_, env.rank, env.world_size, o));
#else
            throw argument_error("argument 'options.backend' is 'gloo' but vita was compiled without Gloo's "
                                 "headers (install libgloo-dev, the headers of the libgloo LibTorch links)");
#endif
        } else {
#if VITA_DISTRIBUTED_HAS_NCCL
            c.device_ = torch::Device(torch::kCUDA, static_cast<c10::DeviceIndex>(env.local_rank));
            c10::cuda::set_device(static_cast<c10::DeviceIndex>(env.local_rank));
            auto o = c10d::ProcessGroupNCCL::Options::create();
            o->timeout = options.timeout;
            c.calls_ = detail::calls_of(
                c10::make_intrusive<c10d::ProcessGroupNCCL>(c.store_, env.rank, env.world_size, o));
#else
            throw argument_error("argument 'options.backend' is 'nccl' but this LibTorch was built without "
                                 "NCCL (USE_C10D_NCCL); use 'gloo'");
#endif
        }
    } catch (const vita::error&) {
        throw;
    } catch (const std::exception& e) {
        throw peer_error("creating the " + options.backend + " process group failed on rank " +
                         std::to_string(env.rank) + " of " + std::to_string(env.world_size) + " within " +
                         std::to_string(options.timeout.count()) + " ms [" + detail::first_line(e) + "]");
    }
    return c;
}

}  // namespace vita::nn::distributed
