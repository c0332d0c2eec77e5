// vita: the command-line program of the vita toolkit. Subcommands register themselves
// (see registry.hpp); `vita --help` lists them and `vita <command> --help` documents each.
// Exit status: 0 on success, 1 when a command fails on its input (a vita:: error), 2 on a usage
// error (one line on stderr); commands report a bad option value as a usage error by throwing
// CLI::ValidationError. The commands that need LibTorch live in a module loaded only when one of
// them is named (torch_commands.hpp), so that the others start fast.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include <vita/core/memory.hpp>
#include <vita/version.hpp>

#include "registry.hpp"

#ifdef VITA_APP_TORCH_MODULE
#include <dlfcn.h>
#include <unistd.h>

#include "torch_commands.hpp"
#endif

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

#ifdef VITA_APP_TORCH_MODULE
/// Whether the command line names a torch command: its first argument that is not an option
/// (the program's own options, --help and --version, take no value).
bool names_torch_command(int argc, char** argv)
{
    for (int i = 1; i < argc; ++i)
        if (argv[i][0] != '-') {
            const std::string name = argv[i];
            return std::any_of(std::begin(vita::app::torch_commands), std::end(vita::app::torch_commands),
                               [&](const auto& c) { return name == c.name; });
        }
    return false;
}

/// Loads the torch commands' module, whose registrars add its commands to the registry; it lies
/// at VITA_APP_TORCH_MODULE relative to this program's folder.
void load_torch_commands()
{
    std::string self(4096, '\0');
    const ssize_t n = readlink("/proc/self/exe", self.data(), self.size());
    if (n <= 0 || static_cast<std::size_t>(n) >= self.size())
        throw std::runtime_error("cannot find this program's path (/proc/self/exe) to load its LibTorch commands");
    self.resize(static_cast<std::size_t>(n));
    const std::string path = self.substr(0, self.rfind('/') + 1) + VITA_APP_TORCH_MODULE;
    if (!dlopen(path.c_str(), RTLD_NOW | RTLD_GLOBAL))
        throw std::runtime_error("cannot load the LibTorch commands '" + path + "': " + dlerror());
    for (const auto& c : vita::app::torch_commands)
        if (std::none_of(vita::app::registry().begin(), vita::app::registry().end(),
                         [&](const auto& r) { return r.name == c.name; }))
            throw std::runtime_error("'" + path + "' does not register the command '" + c.name + "'");
}
#endif

}  // namespace

int main(int argc, char** argv)
{
    vita::keep_large_allocations_in_heap();  // image-sized arrays: see <vita/core/memory.hpp>
    vita::app::program_arguments().assign(argv, argv + argc);
    CLI::App app{"vita: reliable traversability estimation from a single RGB image"};
    app.set_version_flag("--version", vita::version_string);
    app.require_subcommand(1);
#ifdef VITA_APP_TORCH_MODULE
    const bool torch = names_torch_command(argc, argv);
    if (torch)
        try {
            load_torch_commands();
        } catch (const std::exception& e) {
            std::fprintf(stderr, "vita: error: %s\n", e.what());
            return 1;
        }
#endif
    std::vector<std::pair<std::string, std::function<void(CLI::App&)>>> commands;
    for (const auto& c : vita::app::registry())
        commands.emplace_back(c.name, c.add);
#ifdef VITA_APP_TORCH_MODULE
    if (!torch)  // listed by --help; a command line that names one loads the module instead
        for (const auto& c : vita::app::torch_commands)
            commands.emplace_back(c.name, [&c](CLI::App& parent) { parent.add_subcommand(c.name, c.description); });
#endif
    std::sort(commands.begin(), commands.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& c : commands)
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
