#pragma once
// Shared by the libFuzzer targets of fuzz/: the readers under test take file names, so each input
// is written to a file of this process's own scratch folder (in /dev/shm when there is one), and a
// reader may refuse it only with one of vita's error types. Any other exception escapes
// LLVMFuzzerTestOneInput, which libFuzzer reports as a crash ("deadly signal" after the uncaught
// exception's abort), as it does sanitizer reports, leaks, timeouts and allocations over
// -malloc_limit_mb.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include <unistd.h>

#include <vita/core/error.hpp>

namespace vita::fuzz {

/// This process's scratch folder, removed at exit.
inline const std::filesystem::path& scratch()
{
    static const std::filesystem::path dir = [] {
        const char* tmp = std::getenv("VITA_FUZZ_TMP");
        std::filesystem::path base = tmp ? tmp : std::filesystem::exists("/dev/shm") ? "/dev/shm" : "/tmp";
        auto d = base / ("vita-fuzz-" + std::to_string(::getpid()));
        std::filesystem::create_directories(d);
        std::atexit([] {
            std::error_code ec;
            std::filesystem::remove_all(scratch(), ec);
        });
        return d;
    }();
    return dir;
}

/// Writes the input to `scratch()/name` and returns that path.
inline std::string write_input(const std::uint8_t* data, std::size_t size, const std::string& name)
{
    const auto path = (scratch() / name).string();
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    return path;
}

/// Runs `read`, accepting vita's refusals (vita::error and its subclasses, vita::io_error,
/// vita::numeric_error) and letting every other exception escape.
template <class F>
void expect_vita_errors_only(F&& read)
{
    try {
        read();
    } catch (const vita::error&) {
    } catch (const vita::io_error&) {
    } catch (const vita::numeric_error&) {
    }
}

}  // namespace vita::fuzz
