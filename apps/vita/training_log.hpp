#pragma once
// The run folder's metrics log (metrics.jsonl, one JSON object per line with a "step") and its
// loss curves, and Ctrl-C as a request to checkpoint and stop, shared by the training commands
// (`vita train`, `vita sam2 pretrain`).
#include <atomic>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include <vita/cv/image_io.hpp>
#include <vita/cv/plot.hpp>

namespace vita::app {

/// True once SIGINT (Ctrl-C) arrived after `catch_interrupt()`: the training loop writes its
/// checkpoint and stops, so that `--resume` continues.
inline std::atomic<bool>& interrupt_requested()
{
    static std::atomic<bool> requested{false};
    return requested;
}

extern "C" inline void vita_app_on_interrupt(int) { interrupt_requested() = true; }

/// Turns SIGINT into `interrupt_requested()`.
inline void catch_interrupt()
{
    interrupt_requested() = false;  // constructs the flag here, not inside the handler
    std::signal(SIGINT, vita_app_on_interrupt);
}

/// Metrics log lines with a step at most `step` (what a resume from that checkpoint keeps).
inline void truncate_log(const std::filesystem::path& log, std::int64_t step)
{
    if (!std::filesystem::exists(log))
        return;
    std::vector<std::string> keep;
    std::ifstream in(log);
    for (std::string line; std::getline(in, line);) {
        const auto j = nlohmann::json::parse(line, nullptr, false);
        if (!j.is_discarded() && j.value("step", std::int64_t{0}) <= step)
            keep.push_back(line);
    }
    in.close();
    std::ofstream out(log, std::ios::trunc);
    for (const auto& l : keep)
        out << l << '\n';
}

/// The curves of the loss terms `names` (the keys of each log line's "loss" object) as a PNG on a
/// log scale; nothing is written when the log has no positive value of any of them.
inline void plot_losses(const std::filesystem::path& log, const std::filesystem::path& png,
                        const std::vector<std::string>& names)
{
    std::ifstream in(log);
    cv::line_chart chart;
    chart.title = "training loss";
    chart.x_label = "optimiser step";
    chart.y_label = "loss";
    chart.log_y = true;
    chart.integer_x = true;
    for (const auto& name : names)
        chart.series.push_back({name, {}, {}});
    for (std::string line; std::getline(in, line);) {
        const auto j = nlohmann::json::parse(line, nullptr, false);
        if (j.is_discarded() || !j.contains("loss"))
            continue;
        const double step = j["step"].get<double>();
        const auto& l = j["loss"];
        for (auto& s : chart.series)
            if (l.contains(s.name) && l[s.name].get<double>() > 0) {
                s.x.push_back(step);
                s.y.push_back(l[s.name].get<double>());
            }
    }
    std::vector<cv::chart_series> used;
    for (auto& s : chart.series)
        if (!s.x.empty())
            used.push_back(std::move(s));
    if (used.empty())
        return;
    chart.series = std::move(used);
    cv::write_image(png.string(), chart.render());
}

}  // namespace vita::app
