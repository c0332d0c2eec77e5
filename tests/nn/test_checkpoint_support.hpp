#pragma once
// Helpers of the checkpoint tests: fixture paths, scratch files and Python's torch.
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace vita::test::checkpoint {

/// The committed fixtures: tests/data/checkpoint/ (see its README).
inline std::string fixture_dir() { return std::string(VITA_TEST_DATA_DIR) + "/checkpoint"; }

/// A committed fixture.
inline std::string fixture(const std::string& name) { return fixture_dir() + "/" + name; }

/// The Python interpreter the fixtures were written with; tests that need it are skipped without it.
inline const char* python() { return "/usr/bin/python3"; }

/// True when `python()` runs and imports torch.
inline bool python_has_torch()
{
    static const bool ok = std::system((std::string(python()) + " -c 'import torch' >/dev/null 2>&1").c_str()) == 0;
    return ok;
}

/// A fresh scratch folder, removed with the object.
class scratch_dir
{
public:
    scratch_dir()
    {
        static std::atomic<int> counter{0};
        path_ = std::filesystem::temp_directory_path() /
                ("vita_checkpoint_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
        std::filesystem::create_directories(path_);
    }
    ~scratch_dir() { std::filesystem::remove_all(path_); }
    scratch_dir(const scratch_dir&) = delete;
    scratch_dir& operator=(const scratch_dir&) = delete;

    std::string file(const std::string& name) const { return (path_ / name).string(); }

private:
    std::filesystem::path path_;
};

/// The folders that hold the fixture files: the committed ones and, when Python has torch, a
/// fresh set written by make_fixtures.py with the torch of this machine.
inline std::vector<std::string> fixture_dirs()
{
    static const scratch_dir fresh;
    static const std::vector<std::string> dirs = [] {
        std::vector<std::string> d{fixture_dir()};
        const auto command = std::string(python()) + " " + fixture("make_fixtures.py") + " " + fresh.file("");
        if (python_has_torch() && std::system(command.c_str()) == 0)
            d.push_back(fresh.file(""));
        return d;
    }();
    return dirs;
}

inline std::string read_bytes(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void write_bytes(const std::string& path, const std::string& bytes)
{
    std::ofstream(path, std::ios::binary) << bytes;
}

}  // namespace vita::test::checkpoint
