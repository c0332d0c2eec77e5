#pragma once
/// @file
/// The GPU check's results as data, written as one JSON and one Markdown summary
/// (tools/gpu_check/gpu_check.cpp; the reading of both is in docs/performance.md, section "GPU").

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <vita/core/error.hpp>

namespace vita::gpu_check {

/// What became of one check.
enum class outcome
{
    passed,   ///< ran, every figure within its bound
    failed,   ///< ran, a figure outside its bound (`reason` says which)
    skipped,  ///< could not run on this machine (`reason` says why); its CPU-side figures may still be there
    error,    ///< threw (`reason` holds the message)
};

inline const char* to_string(outcome o)
{
    switch (o) {
    case outcome::passed: return "passed";
    case outcome::failed: return "failed";
    case outcome::skipped: return "skipped";
    case outcome::error: return "error";
    }
    return "unknown";
}

/// One row of a profile: an operator (CPU) or kernel (CUDA), summed over its calls.
struct profile_row
{
    std::string name;
    long long calls = 0;
    double total_ms = 0;
    double share = 0;  ///< of the summed time of all rows of that device
};

/// One check's result. Figure names start with the device they were measured on ("cpu." or
/// "cuda."); a non-finite figure is written as JSON null, so that a reader sees it.
struct check_result
{
    check_result() = default;
    check_result(std::string id_, std::string title_) : id(std::move(id_)), title(std::move(title_)) {}

    std::string id;     ///< "parity", "bf16", "inference", "training", "data_parallel"
    std::string title;  ///< one line saying what it measures
    outcome status = outcome::skipped;
    std::string reason;  ///< why it failed, was skipped or threw; for a passed check a note, or empty
    std::vector<std::pair<std::string, double>> figures;
    std::vector<profile_row> profile;  ///< the top operators or kernels (inference check)

    void add(const std::string& name, double value) { figures.emplace_back(name, value); }
};

/// The whole run.
struct report
{
    std::string date;           ///< UTC, ISO 8601
    std::string torch_version;  ///< e.g. "1.13.1"
    std::string device;         ///< the GPU's name, or "cpu only"
    int cuda_devices = 0;
    std::string model;          ///< "paper" (a5-vita, SAM2.1 Hiera-B+) or "micro" (the test-sized twin)
    std::string command;        ///< how the runner was called
    std::vector<check_result> checks;
};

namespace detail {

inline std::string json_string(const std::string& s)
{
    std::string out = "\"";
    for (const char c : s) {
        switch (c) {
        case '"': out += "\\\""; break;
        case '\\': out += "\\\\"; break;
        case '\n': out += "\\n"; break;
        case '\t': out += "\\t"; break;
        case '\r': out += "\\r"; break;
        default:
            if (static_cast<unsigned char>(c) < 0x20) {
                char buf[8];
                std::snprintf(buf, sizeof buf, "\\u%04x", c);
                out += buf;
            } else {
                out += c;
            }
        }
    }
    return out + "\"";
}

inline std::string json_number(double v)
{
    if (!std::isfinite(v))
        return "null";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

/// A Markdown table cell: '|' would end the cell, a newline the row.
inline std::string md_cell(std::string s)
{
    for (auto& c : s)
        if (c == '|' || c == '\n')
            c = c == '|' ? '/' : ' ';
    return s;
}

inline void write_file(const std::string& path, const std::string& text)
{
    std::ofstream f(path, std::ios::binary);
    f << text;
    if (!f.flush())
        throw io_error("cannot write '" + path + "'");
}

}  // namespace detail

/// The report as JSON: {"date", "torch_version", "device", "cuda_devices", "model", "command",
/// "checks": [{"id", "title", "status", "reason", "figures": {name: number|null}, "profile": [...]}]}.
inline std::string to_json(const report& r)
{
    using detail::json_number;
    using detail::json_string;
    std::string s = "{\n";
    s += "  \"date\": " + json_string(r.date) + ",\n";
    s += "  \"torch_version\": " + json_string(r.torch_version) + ",\n";
    s += "  \"device\": " + json_string(r.device) + ",\n";
    s += "  \"cuda_devices\": " + std::to_string(r.cuda_devices) + ",\n";
    s += "  \"model\": " + json_string(r.model) + ",\n";
    s += "  \"command\": " + json_string(r.command) + ",\n";
    s += "  \"checks\": [";
    for (std::size_t i = 0; i < r.checks.size(); ++i) {
        const auto& c = r.checks[i];
        s += i ? ",\n    {" : "\n    {";
        s += "\"id\": " + json_string(c.id) + ", \"title\": " + json_string(c.title) + ",\n     \"status\": " +
             json_string(to_string(c.status)) + ", \"reason\": " + json_string(c.reason) + ",\n     \"figures\": {";
        for (std::size_t k = 0; k < c.figures.size(); ++k)
            s += (k ? ",\n       " : "\n       ") + json_string(c.figures[k].first) + ": " +
                 json_number(c.figures[k].second);
        s += c.figures.empty() ? "}" : "\n     }";
        s += ",\n     \"profile\": [";
        for (std::size_t k = 0; k < c.profile.size(); ++k) {
            const auto& p = c.profile[k];
            s += (k ? ",\n       " : "\n       ") + std::string("{\"name\": ") + json_string(p.name) +
                 ", \"calls\": " + std::to_string(p.calls) + ", \"total_ms\": " + json_number(p.total_ms) +
                 ", \"share\": " + json_number(p.share) + "}";
        }
        s += c.profile.empty() ? "]}" : "\n     ]}";
    }
    s += "\n  ]\n}\n";
    return s;
}

/// The report as Markdown: a table of the checks, then each check's figures and profile.
inline std::string to_markdown(const report& r)
{
    using detail::md_cell;
    std::string s = "# vita GPU check\n\n";
    s += "- date: " + r.date + "\n- device: " + r.device + " (" + std::to_string(r.cuda_devices) +
         " CUDA device(s))\n- LibTorch: " + r.torch_version + "\n- model: " + r.model + "\n- command: `" + r.command +
         "`\n\n| check | status | reason |\n|---|---|---|\n";
    for (const auto& c : r.checks)
        s += "| " + c.id + ": " + md_cell(c.title) + " | " + to_string(c.status) + " | " + md_cell(c.reason) + " |\n";
    for (const auto& c : r.checks) {
        s += "\n## " + c.id + ": " + c.title + "\n\n" + to_string(c.status) + (c.reason.empty() ? "" : ": " + c.reason) +
             "\n";
        if (!c.figures.empty()) {
            s += "\n| figure | value |\n|---|---|\n";
            for (const auto& [name, v] : c.figures)
                s += "| " + md_cell(name) + " | " + detail::json_number(v) + " |\n";
        }
        if (!c.profile.empty()) {
            s += "\n| operator or kernel | calls | total ms | share |\n|---|---|---|---|\n";
            for (const auto& p : c.profile) {
                char buf[64];
                std::snprintf(buf, sizeof buf, " | %lld | %.3f | %.1f%% |\n", p.calls, p.total_ms, 100 * p.share);
                s += "| " + md_cell(p.name.substr(0, 120)) + buf;
            }
        }
    }
    return s;
}

/// Writes `<dir>/gpu-check.json` and `<dir>/gpu-check.md`.
inline void write_report(const report& r, const std::string& dir)
{
    detail::write_file(dir + "/gpu-check.json", to_json(r));
    detail::write_file(dir + "/gpu-check.md", to_markdown(r));
}

}  // namespace vita::gpu_check
