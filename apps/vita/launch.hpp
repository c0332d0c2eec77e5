#pragma once
// The single-machine launcher of `vita train --nproc-per-node N` (and of the distributed test
// worker): re-executes this program N times with torchrun's environment (RANK, LOCAL_RANK,
// WORLD_SIZE, MASTER_ADDR, MASTER_PORT), forwards SIGINT/SIGTERM/SIGHUP to the workers, waits for
// them, and when one fails stops the others and names it. Linux only (fork/exec, /proc/self/exe,
// PR_SET_PDEATHSIG).
//
//   if (vita::nn::distributed::launch_environment::from_env()) { /* a worker: train */ }
//   else if (nproc > 1) return vita::app::run_workers(argc, argv, nproc);
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <vita/core/error.hpp>

namespace vita::app {

struct launch_options
{
    std::string master_addr = "127.0.0.1";  ///< where rank 0 serves the rendezvous store
    int master_port = 0;                    ///< 0: a free port of this machine (one node only)
    int nnodes = 1;                         ///< machines in the job, each running this launcher
    int node_rank = 0;                      ///< this machine's index in [0, nnodes)
    /// After the first worker fails, how long the others may take to fail by themselves (a
    /// collective names the dead peer within its timeout) before they get SIGTERM, then, 5 s
    /// later, SIGKILL.
    std::chrono::milliseconds grace{10000};
    /// What each worker executes, with this argv; empty: this program, by `this_program()`.
    std::string program;
};

/// The resolved path of this program (readlink of /proc/self/exe), so that workers started from it
/// show under its name (`vita`) in ps, top and htop, where an exec of /proc/self/exe itself names
/// them `exe`; /proc/self/exe when the link cannot be read or no longer leads to an executable file
/// (the program was replaced or deleted while it ran: the link then reads "<path> (deleted)").
inline std::string this_program()
{
    std::string path(4096, '\0');
    const ssize_t n = readlink("/proc/self/exe", path.data(), path.size());
    if (n <= 0 || static_cast<std::size_t>(n) >= path.size())
        return "/proc/self/exe";
    path.resize(static_cast<std::size_t>(n));
    return access(path.c_str(), X_OK) == 0 ? path : "/proc/self/exe";
}

namespace detail {

inline volatile std::sig_atomic_t launcher_signal = 0;
inline void record_launcher_signal(int sig) { launcher_signal = sig; }

/// A TCP port that was free on this machine a moment ago (bound with port 0, then released).
inline int free_port()
{
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_ANY);
    a.sin_port = 0;
    socklen_t len = sizeof a;
    const bool ok = fd >= 0 && ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
                    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0;
    if (fd >= 0)
        ::close(fd);
    if (!ok)
        throw io_error(std::string("cannot find a free TCP port for the rendezvous: ") + std::strerror(errno));
    return ntohs(a.sin_port);
}

/// "exited with status 3" / "was killed by signal 9 (Killed)".
inline std::string describe_status(int status)
{
    if (WIFEXITED(status))
        return "exited with status " + std::to_string(WEXITSTATUS(status));
    if (WIFSIGNALED(status))
        return "was killed by signal " + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")";
    return "stopped with wait status " + std::to_string(status);
}

struct worker
{
    pid_t pid = -1;
    int rank = 0;
    bool running = false;
};

}  // namespace detail

/// Runs `nproc` workers of this program on this machine and waits for them; returns the exit
/// status for `main`: 0 when every worker exited with 0; 1 (after a line on stderr naming the
/// first worker that failed: rank, pid, exit status or signal) when one failed; 128 + the signal
/// when the launcher was interrupted and forwarded it.
///
/// Worker `l` gets LOCAL_RANK = l, RANK = node_rank · nproc + l, WORLD_SIZE = nnodes · nproc,
/// MASTER_ADDR and MASTER_PORT, and OMP_NUM_THREADS = max(1, cores / nproc) unless already set
/// (torchrun sets 1); it runs in its own process group, so a terminal's Ctrl-C reaches it once,
/// through the launcher, and it gets SIGTERM if the launcher dies.
/// @throws vita::argument_error for nproc < 1 or bad options; vita::io_error when no worker starts.
inline int run_workers(int argc, char** argv, int nproc, const launch_options& options = {})
{
    if (nproc < 1)
        throw argument_error("argument 'nproc' is " + std::to_string(nproc) + "; expected at least 1 worker");
    if (options.nnodes < 1 || options.node_rank < 0 || options.node_rank >= options.nnodes)
        throw argument_error("argument 'node_rank' is " + std::to_string(options.node_rank) +
                             "; expected a node in [0, nnodes = " + std::to_string(options.nnodes) + ")");
    if (options.master_port == 0 && options.nnodes > 1)
        throw argument_error("argument 'master_port' is 0 but a job of several nodes needs one port known to all");
    if (options.master_port < 0 || options.master_port > 65535)
        throw argument_error("argument 'master_port' is " + std::to_string(options.master_port) +
                             "; expected a port in [1, 65535] (or 0: a free one)");
    const int port = options.master_port != 0 ? options.master_port : detail::free_port();
    const std::string program = options.program.empty() ? this_program() : options.program;
    const int world = options.nnodes * nproc;
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    const std::string threads = std::to_string(std::max(1u, cores / static_cast<unsigned>(nproc)));

    struct sigaction on_signal{}, previous[3];
    on_signal.sa_handler = detail::record_launcher_signal;
    sigemptyset(&on_signal.sa_mask);
    const int forwarded[3] = {SIGINT, SIGTERM, SIGHUP};
    detail::launcher_signal = 0;
    for (int i = 0; i < 3; ++i)
        sigaction(forwarded[i], &on_signal, &previous[i]);

    std::vector<char*> args(argv, argv + argc);
    args.push_back(nullptr);
    const pid_t launcher = getpid();
    std::vector<detail::worker> workers(static_cast<std::size_t>(nproc));
    for (int l = 0; l < nproc; ++l) {
        const int rank = options.node_rank * nproc + l;
        const pid_t pid = fork();
        if (pid == 0) {
            setpgid(0, 0);
            prctl(PR_SET_PDEATHSIG, SIGTERM);
            if (getppid() != launcher)
                _exit(1);
            for (int i = 0; i < 3; ++i)
                sigaction(forwarded[i], &previous[i], nullptr);
            setenv("RANK", std::to_string(rank).c_str(), 1);
            setenv("LOCAL_RANK", std::to_string(l).c_str(), 1);
            setenv("WORLD_SIZE", std::to_string(world).c_str(), 1);
            setenv("LOCAL_WORLD_SIZE", std::to_string(nproc).c_str(), 1);
            setenv("MASTER_ADDR", options.master_addr.c_str(), 1);
            setenv("MASTER_PORT", std::to_string(port).c_str(), 1);
            setenv("OMP_NUM_THREADS", threads.c_str(), 0);
            execv(program.c_str(), args.data());
            std::fprintf(stderr, "vita: cannot start worker rank %d: %s: %s\n", rank, program.c_str(),
                         std::strerror(errno));
            _exit(127);
        }
        if (pid < 0) {
            for (auto& w : workers)
                if (w.running)
                    kill(w.pid, SIGTERM);
            throw io_error(std::string("cannot start worker rank ") + std::to_string(rank) + ": " + std::strerror(errno));
        }
        workers[static_cast<std::size_t>(l)] = {pid, rank, true};
    }

    using clock = std::chrono::steady_clock;
    std::string failure;              // the first failure, as a sentence
    clock::time_point terminate_at{};  // when the survivors get SIGTERM (then SIGKILL)
    int escalation = 0;               // signals sent to the survivors so far: 0, SIGTERM, SIGKILL
    int interrupted = 0;
    for (std::size_t running = workers.size(); running > 0;) {
        if (detail::launcher_signal != 0 && interrupted == 0) {
            interrupted = detail::launcher_signal;
            for (auto& w : workers)
                if (w.running)
                    kill(w.pid, interrupted);
        }
        for (auto& w : workers) {
            int status = 0;
            if (!w.running || waitpid(w.pid, &status, WNOHANG) != w.pid)
                continue;
            w.running = false;
            --running;
            const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
            if (!ok && failure.empty()) {
                failure = "worker rank " + std::to_string(w.rank) + " of " + std::to_string(world) + " (pid " +
                          std::to_string(w.pid) + ") " + detail::describe_status(status);
                terminate_at = clock::now() + options.grace;
            }
        }
        if (running > 0 && !failure.empty() && clock::now() >= terminate_at && escalation != SIGKILL) {
            escalation = escalation == 0 ? SIGTERM : SIGKILL;
            for (auto& w : workers)
                if (w.running)
                    kill(w.pid, escalation);
            terminate_at = clock::now() + std::chrono::seconds(5);
        }
        if (running > 0)
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    for (int i = 0; i < 3; ++i)
        sigaction(forwarded[i], &previous[i], nullptr);

    if (interrupted != 0)
        return 128 + interrupted;
    if (failure.empty())
        return 0;
    std::fprintf(stderr, "vita: %s%s\n", failure.c_str(),
                 escalation != 0 ? "; the other workers did not stop within the grace period and were terminated"
                                 : "; the other workers stopped");
    return 1;
}

}  // namespace vita::app
