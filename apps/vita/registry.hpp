#pragma once
// Registration of the `vita` subcommands. Each cmd_<name>.cpp registers itself with
//   static const vita::app::registrar registered_name{"name", &add_name};
// when its module is loaded (registered_<name>, not a shared name: a module compiles its commands
// in unity batches, which share one namespace scope); a new subcommand adds its file and its line
// in commands.hpp. The registry lives in the program, which exports its symbols, so that every
// module registers into the same one; main() adds the commands in name order.
#include <algorithm>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace vita::app {

struct command
{
    std::string name;
    void (*add)(CLI::App& parent);  ///< adds the subcommand (options and callback) to `parent`
};

inline std::vector<command>& registry()
{
    static std::vector<command> commands;
    return commands;
}

/// The program's own argc/argv (set by main), for commands that re-execute it (the launcher of
/// `vita train --nproc-per-node`).
inline std::vector<char*>& program_arguments()
{
    static std::vector<char*> args;
    return args;
}

struct registrar
{
    registrar(std::string name, void (*add)(CLI::App&)) { registry().push_back({std::move(name), add}); }
};

}  // namespace vita::app
