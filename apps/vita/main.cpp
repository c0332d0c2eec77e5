// vita: the command-line program of the vita toolkit. Subcommands register themselves
// (see registry.hpp); `vita --help` lists them and `vita <command> --help` documents each.
// Exit status: 0 on success, 1 when a command fails on its input (a vita:: error), 2 on a usage
// error (one line on stderr); commands report a bad option value as a usage error by throwing
// CLI::ValidationError.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include <vita/core/memory.hpp>
#include <vita/version.hpp>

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

}  // namespace

int main(int argc, char** argv)
{
    vita::keep_large_allocations_in_heap();  // image-sized arrays: see <vita/core/memory.hpp>
    vita::app::program_arguments().assign(argv, argv + argc);
    CLI::App app{"vita: reliable traversability estimation from a single RGB image"};
    app.set_version_flag("--version", vita::version_string);
    app.require_subcommand(1);
    auto commands = vita::app::registry();
    std::sort(commands.begin(), commands.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
    for (const auto& c : commands)
        c.add(app);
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
