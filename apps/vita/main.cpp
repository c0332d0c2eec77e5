// vita: the command-line program of the vita toolkit. Subcommands register themselves
// (see registry.hpp); `vita --help` lists them and `vita <command> --help` documents each.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include <vita/core/memory.hpp>
#include <vita/version.hpp>

#include "registry.hpp"

int main(int argc, char** argv)
{
    vita::keep_large_allocations_in_heap();  // image-sized arrays: see <vita/core/memory.hpp>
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
        return app.exit(e);
    } catch (const std::exception& e) {
        // vita's own errors already start with "vita: "
        const std::string message = e.what();
        std::fprintf(stderr, "%s%s\n", message.rfind("vita: ", 0) == 0 ? "" : "vita: error: ", message.c_str());
        return 1;
    }
    return 0;
}
