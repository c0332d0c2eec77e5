#pragma once
/// @file
/// Where this process stands in a data-parallel job, read from torchrun's environment variables:
/// `RANK`, `WORLD_SIZE`, `LOCAL_RANK`, `MASTER_ADDR`, `MASTER_PORT` (the names that torchrun,
/// `python -m torch.distributed.launch`, `vita … --nproc-per-node` and a SLURM wrapper script set).
///
/// @code
/// if (auto env = vita::nn::distributed::launch_environment::from_env())   // a rank of a job
///     auto ctx = vita::nn::distributed::context::create(*env, {});
/// @endcode

#include <cerrno>
#include <cstdlib>
#include <optional>
#include <string>

#include <vita/core/error.hpp>

namespace vita::nn::distributed {

/// One rank's launch coordinates.
struct launch_environment
{
    int rank = 0;                         ///< global rank in [0, world_size)
    int world_size = 1;                   ///< number of processes in the job, >= 1
    int local_rank = 0;                   ///< rank on this machine (picks the GPU), in [0, world_size)
    std::string master_addr = "127.0.0.1";  ///< host of rank 0, where the rendezvous store listens
    int master_port = 29500;              ///< its TCP port, in [1, 65535] (torch's default 29500)

    /// The environment of a rank started by a launcher; std::nullopt when neither `RANK` nor
    /// `WORLD_SIZE` is set (a plain, single-process run).
    ///
    /// Once one of them is set, all five variables are required and checked: integers, `RANK`
    /// and `LOCAL_RANK` in [0, `WORLD_SIZE`), `WORLD_SIZE` >= 1, `MASTER_PORT` in [1, 65535],
    /// `MASTER_ADDR` non-empty.
    /// @throws vita::argument_error naming the variable, its value and what was expected.
    static std::optional<launch_environment> from_env();
};

namespace detail {

/// The value of environment variable `name`; throws when it is unset or empty.
inline std::string required_env(const char* name)
{
    const char* v = std::getenv(name);
    if (v == nullptr || *v == '\0')
        throw argument_error(std::string("environment variable '") + name +
                             "' is not set; a distributed launch (torchrun, vita --nproc-per-node) sets RANK, "
                             "WORLD_SIZE, LOCAL_RANK, MASTER_ADDR and MASTER_PORT");
    return v;
}

/// The integer value of environment variable `name`, in [lo, hi].
inline int env_int(const char* name, long lo, long hi, const std::string& range)
{
    const std::string text = required_env(name);
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(text.c_str(), &end, 10);
    if (errno != 0 || end == text.c_str() || *end != '\0' || v < lo || v > hi)
        throw argument_error(std::string("environment variable '") + name + "' is '" + text +
                             "'; expected an integer " + range);
    return static_cast<int>(v);
}

}  // namespace detail

inline std::optional<launch_environment> launch_environment::from_env()
{
    if (std::getenv("RANK") == nullptr && std::getenv("WORLD_SIZE") == nullptr)
        return std::nullopt;
    launch_environment e;
    e.world_size = detail::env_int("WORLD_SIZE", 1, 1 << 20, ">= 1");
    const std::string below_world = "in [0, WORLD_SIZE = " + std::to_string(e.world_size) + ")";
    e.rank = detail::env_int("RANK", 0, e.world_size - 1, below_world);
    e.local_rank = detail::env_int("LOCAL_RANK", 0, e.world_size - 1, below_world);
    e.master_addr = detail::required_env("MASTER_ADDR");
    e.master_port = detail::env_int("MASTER_PORT", 1, 65535, "in [1, 65535]");
    return e;
}

}  // namespace vita::nn::distributed
