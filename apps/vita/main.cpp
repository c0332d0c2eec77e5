// vita: the command-line program of the vita toolkit. Its subcommands live in modules that it
// loads (dlopen) only when a command line names one of them, so that `vita --version` and
// `vita --help` start in milliseconds, without OpenCV or LibTorch (commands.hpp lists the
// commands, their modules and descriptions; registry.hpp is how a module's commands register).
// Exit status: 0 on success, 1 when a command fails on its input (a vita:: error) or its module
// cannot be loaded, 2 on a usage error (one line on stderr); commands report a bad option value as
// a usage error by throwing CLI::ValidationError.
#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include <vita/core/memory.hpp>
#include <vita/version.hpp>

#include "commands.hpp"
#include "registry.hpp"

namespace {

/// The exit status of a usage error (an unknown, missing or invalid option or argument).
constexpr int usage_error_status = 2;

/// "vita sam2 predict": the program and the subcommands parsed so far.
std::string command_path(const CLI::App& app)
{
    std::string path = "vita";
    const CLI::App* current = &app;
    while (!current->get_subcommands().empty()) {
        current = current->get_subcommands().front();
        path += " " + current->get_name();
    }
    return path;
}

/// The path of module `m`'s file relative to this program's folder (bin/../lib/vita, in the build
/// tree as installed; set by CMakeLists.txt), or nullptr where this build has no such module.
const char* module_file(vita::app::module m)
{
    switch (m) {
    case vita::app::module::opencv:
        return VITA_APP_OPENCV_MODULE;
    case vita::app::module::torch:
#ifdef VITA_APP_TORCH_MODULE
        return VITA_APP_TORCH_MODULE;
#else
        return nullptr;  // built without LibTorch
#endif
    }
    return nullptr;
}

/// The listed command that the command line names, if this build has its module: the first
/// argument that is not an option (the program's own options, --help and --version, take no value).
const vita::app::listed_command* named_command(int argc, char** argv)
{
    for (int i = 1; i < argc; ++i)
        if (argv[i][0] != '-') {
            const vita::app::listed_command* c = vita::app::find_command(argv[i]);
            return c && module_file(c->in) ? c : nullptr;
        }
    return nullptr;
}

/// Whether the registry holds the command `name`, that is whether its module is loaded.
bool registered(const std::string& name)
{
    const auto& r = vita::app::registry();
    return std::any_of(r.begin(), r.end(), [&](const auto& c) { return c.name == name; });
}

/// Loads module `m`, whose registrars add its commands to the registry, and checks that they are
/// the commands that commands.hpp lists for it.
void load_module(vita::app::module m)
{
    std::string self(4096, '\0');
    const ssize_t n = readlink("/proc/self/exe", self.data(), self.size());
    if (n <= 0 || static_cast<std::size_t>(n) >= self.size())
        throw std::runtime_error("cannot find this program's path (/proc/self/exe) to load its commands");
    self.resize(static_cast<std::size_t>(n));
    const std::string path = self.substr(0, self.rfind('/') + 1) + module_file(m);
    if (!dlopen(path.c_str(), RTLD_NOW | RTLD_GLOBAL))
        throw std::runtime_error("cannot load the commands' module '" + path + "': " + dlerror());
    for (const auto& c : vita::app::commands)
        if (c.in == m && !registered(c.name))
            throw std::runtime_error("'" + path + "' does not register the command '" + c.name + "'");
    for (const auto& c : vita::app::registry()) {
        const vita::app::listed_command* listed = vita::app::find_command(c.name);
        if (!listed || listed->in != m)
            throw std::runtime_error("'" + path + "' registers the command '" + c.name +
                                     "', which apps/vita/commands.hpp does not list for it");
    }
}

/// One OpenBLAS thread unless the environment says otherwise. The modules link OpenBLAS (through
/// LibTorch and OpenCV), whose pthread build starts a thread per core on top of LibTorch's own
/// intra-op threads (`--threads`) and of the commands' workers; on two cores that oversubscription
/// made `vita sam2 pretrain` 2.7x slower (docs/performance.md, "OpenBLAS threads"). OpenBLAS reads
/// the variable when it is loaded, so it is set before any module is.
void one_blas_thread_unless_set()
{
    setenv("OPENBLAS_NUM_THREADS", "1", /*overwrite=*/0);
}

}  // namespace

int main(int argc, char** argv)
{
    vita::keep_large_allocations_in_heap();  // image-sized arrays: see <vita/core/memory.hpp>
    one_blas_thread_unless_set();
    vita::app::program_arguments().assign(argv, argv + argc);
    CLI::App app{"vita: reliable traversability estimation from a single RGB image"};
    app.set_version_flag("--version", vita::version_string);
    app.require_subcommand(1);
    if (const vita::app::listed_command* named = named_command(argc, argv))
        try {
            load_module(named->in);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "vita: error: %s\n", e.what());
            return 1;
        }
    // The loaded module's commands, and the others from the table, for --help to list: a command
    // line that names one of them loads its module instead.
    std::vector<std::pair<std::string, std::function<void(CLI::App&)>>> subcommands;
    for (const auto& c : vita::app::registry())
        subcommands.emplace_back(c.name, c.add);
    for (const auto& c : vita::app::commands)
        if (module_file(c.in) && !registered(c.name))
            subcommands.emplace_back(c.name, [&c](CLI::App& parent) { parent.add_subcommand(c.name, c.description); });
    std::sort(subcommands.begin(), subcommands.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& c : subcommands)
        c.second(app);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0)  // --help, --version
            return app.exit(e);
        // A usage error: one line on stderr and status 2, as getopt-style programs do (CLI11's own
        // codes, 105 to 114, name its exception classes and mean nothing to a calling script).
        std::string message = e.what();
        std::replace(message.begin(), message.end(), '\n', ' ');
        std::fprintf(stderr, "vita: error: %s (see '%s --help')\n", message.c_str(), command_path(app).c_str());
        return usage_error_status;
    } catch (const std::exception& e) {
        // vita's own errors already start with "vita: "
        const std::string message = e.what();
        std::fprintf(stderr, "%s%s\n", message.rfind("vita: ", 0) == 0 ? "" : "vita: error: ", message.c_str());
        return 1;
    }
    return 0;
}
