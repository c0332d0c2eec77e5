// `vita corrupt`: the ImageNet-C corruption suite over a folder of images (the paper's GOOSE-val-C,
// Sec. IV-A): OUT/<corruption>/<severity>/<relative path>, as ImageNet-C lays it out. Each output
// is seeded by (user seed, relative path, corruption, severity) (vita::corrupt::corruption_seed),
// so a run is reproducible bit for bit and the same for any thread count. Work is split into
// (image, corruption) jobs run in parallel; an output that exists is complete (written under a
// temporary name and renamed) and is skipped, so an interrupted run resumes.
#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <vita/core/error.hpp>
#include <vita/corrupt/corruption.hpp>
#include <vita/cv/image_io.hpp>
#include <vita/cv/panel.hpp>

#include "commands.hpp"
#include "corrupt_layout.hpp"
#include "numeric_option.hpp"
#include "parallel.hpp"
#include "progress.hpp"
#include "registry.hpp"

namespace {

namespace fs = std::filesystem;
namespace vc = vita::corrupt;

struct corrupt_args
{
    std::string in_dir, out_dir, contact_sheet;
    std::vector<std::string> types{"all"};
    std::string severities = "1-5";
    std::uint64_t seed = 0;
    unsigned threads = 0;
};

/// "all" or a comma-separated list of corruption names → the corruptions, in ImageNet-C's order.
std::vector<vc::corruption> parse_types(const std::vector<std::string>& names)
{
    std::set<vc::corruption> chosen;
    for (const auto& n : names) {
        if (n == "all")
            chosen.insert(vc::all_corruptions.begin(), vc::all_corruptions.end());
        else
            try {
                chosen.insert(vc::corruption_from_name(n, "--types"));
            } catch (const vita::argument_error& e) {
                throw CLI::ValidationError(std::string(e.what()).substr(6));  // drop "vita: "
            }
    }
    return {chosen.begin(), chosen.end()};
}

/// "1-5", "1,3" or "1,3-5" → the severities, ascending; each in 1..5.
std::vector<int> parse_severities(const std::string& text)
{
    std::set<int> chosen;
    std::size_t start = 0;
    auto bad = [&](const std::string& why) {
        return CLI::ValidationError("--severities: '" + text + "' " + why + "; expected a list such as 1-5 or 1,3");
    };
    while (start <= text.size()) {
        const auto comma = std::min(text.find(',', start), text.size());
        const std::string item = text.substr(start, comma - start);
        const auto dash = item.find('-');
        int lo = 0, hi = 0;
        try {
            std::size_t used = 0;
            lo = std::stoi(item.substr(0, dash), &used);
            if (used != item.substr(0, dash).size())
                throw std::invalid_argument(item);
            hi = lo;
            if (dash != std::string::npos) {
                hi = std::stoi(item.substr(dash + 1), &used);
                if (used != item.size() - dash - 1)
                    throw std::invalid_argument(item);
            }
        } catch (const std::exception&) {
            throw bad("has the item '" + item + "', which is not a number or a range a-b");
        }
        if (lo < 1 || hi > vc::severity_count || lo > hi)
            throw bad("has the item '" + item + "' outside 1..5");
        for (int s = lo; s <= hi; ++s)
            chosen.insert(s);
        start = comma + 1;
    }
    return {chosen.begin(), chosen.end()};
}

/// The images under `dir` (recursively) by relative path with '/' separators, sorted.
std::vector<std::string> list_images(const fs::path& dir)
{
    static const std::set<std::string> extensions{".png", ".jpg", ".jpeg", ".bmp", ".ppm", ".pgm", ".tif", ".tiff", ".webp"};
    std::vector<std::string> out;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
        std::string ext = e.path().extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
        if (e.is_regular_file() && extensions.count(ext))
            out.push_back(fs::relative(e.path(), dir).generic_string());
    }
    std::sort(out.begin(), out.end());
    return out;
}

/// An 8-bit image with 1 or 3 channels (an alpha channel is dropped).
cv::Mat read_input(const std::string& path)
{
    auto r = vita::cv::read_image<std::uint8_t>(path);
    const cv::Mat m(static_cast<int>(r.extent.rows), static_cast<int>(r.extent.cols), CV_8UC(static_cast<int>(r.extent.channels)),
                    r.values.data());
    if (r.extent.channels == 4) {
        cv::Mat bgr;
        cv::cvtColor(m, bgr, cv::COLOR_BGRA2BGR);
        return bgr;
    }
    if (r.extent.channels != 1 && r.extent.channels != 3)
        throw vita::io_error("image '" + path + "' has " + std::to_string(r.extent.channels) + " channels; expected 1, 3 or 4");
    return m.clone();
}

vita::cv::raster<std::uint8_t> to_raster(const cv::Mat& m)
{
    vita::cv::raster<std::uint8_t> r{{m.rows, m.cols, m.channels()}, {}};
    const cv::Mat c = m.isContinuous() ? m : m.clone();
    r.values.assign(c.data, c.data + c.total() * c.channels());
    return r;
}

/// One image under every corruption (rows) at severities 0 (clean) to 5 (columns), captioned.
void write_contact_sheet(const std::string& path, const std::string& relative, const cv::Mat& image, std::uint64_t seed)
{
    const int height = std::min(image.rows, 160);
    std::vector<cv::Mat> rows;
    for (const vc::corruption c : vc::all_corruptions) {
        std::vector<vita::cv::captioned> tiles;
        for (int s = 0; s <= vc::severity_count; ++s) {
            const cv::Mat out = vc::apply(image, c, s, vc::corruption_seed(seed, relative, c, s));
            tiles.push_back({s == 0 ? std::string(vc::name(c)) + " (clean)" : std::string(vc::name(c)) + " " + std::to_string(s),
                             to_raster(out)});
        }
        const auto row = vita::cv::compose_panel(tiles, height, 20);
        rows.push_back(cv::Mat(static_cast<int>(row.extent.rows), static_cast<int>(row.extent.cols), CV_8UC3,
                               const_cast<std::uint8_t*>(row.values.data()))
                           .clone());
    }
    cv::Mat sheet;
    cv::vconcat(rows, sheet);
    const fs::path parent = fs::path(path).parent_path();
    if (!parent.empty())
        fs::create_directories(parent);
    vita::cv::write_image(path, sheet.data, {sheet.rows, sheet.cols, 3});
}

struct failed_output
{
    std::string what, reason;
};

void run_corrupt(const corrupt_args& a)
{
    const auto types = parse_types(a.types);
    const auto severities = parse_severities(a.severities);
    const auto images = list_images(a.in_dir);
    if (images.empty())
        throw vita::io_error("no images (.png, .jpg, .jpeg, .bmp, .ppm, .pgm, .tif, .tiff, .webp) under '" + a.in_dir + "'");
    // The workers run in parallel over images; OpenCV's own threads would only oversubscribe.
    cv::setNumThreads(1);

    if (!a.contact_sheet.empty()) {
        write_contact_sheet(a.contact_sheet, images.front(), read_input((fs::path(a.in_dir) / images.front()).string()), a.seed);
        std::printf("vita corrupt: contact sheet of '%s' written to %s\n", images.front().c_str(), a.contact_sheet.c_str());
    }
    if (a.out_dir.empty())
        return;

    struct job
    {
        std::size_t image;
        vc::corruption type;
    };
    std::vector<job> jobs;
    for (std::size_t i = 0; i < images.size(); ++i)
        for (const vc::corruption c : types)
            jobs.push_back({i, c});
    auto output_path = [&](const job& j, int s) {
        return fs::path(a.out_dir) / vc::name(j.type) / std::to_string(s) / vita::app::corrupted_file_name(images[j.image]);
    };

    std::mutex mutex;
    std::vector<failed_output> failures;
    std::size_t written = 0, skipped = 0;
    vita::app::progress_bar progress("corrupt", jobs.size() * severities.size());
    vita::app::parallel_for(jobs.size(), a.threads, [&](std::size_t k) {
        const job& j = jobs[k];
        const std::string& relative = images[j.image];
        std::size_t done_here = 0, skipped_here = 0, advanced_here = 0;
        std::vector<failed_output> failed_here;
        try {
            std::vector<int> todo;
            for (const int s : severities)
                if (!fs::is_regular_file(output_path(j, s)))
                    todo.push_back(s);
            skipped_here = severities.size() - todo.size();
            if (!todo.empty()) {
                const cv::Mat image = read_input((fs::path(a.in_dir) / relative).string());
                for (const int s : todo) {
                    const fs::path out = output_path(j, s);
                    try {
                        const cv::Mat corrupted = vc::apply(image, j.type, s, vc::corruption_seed(a.seed, relative, j.type, s));
                        fs::create_directories(out.parent_path());
                        vita::cv::write_image(out.string(), corrupted.data, {corrupted.rows, corrupted.cols, corrupted.channels()});
                        ++done_here;
                    } catch (const std::exception& e) {
                        failed_here.push_back({out.string(), e.what()});
                    }
                    progress.advance();
                    ++advanced_here;
                }
            }
        } catch (const std::exception& e) {
            failed_here.push_back({relative + " (" + vc::name(j.type) + ")", e.what()});
        }
        if (advanced_here < severities.size())
            progress.advance(severities.size() - advanced_here);  // the skipped ones, and any left by a failed read
        std::lock_guard<std::mutex> lock(mutex);
        written += done_here;
        skipped += skipped_here;
        failures.insert(failures.end(), failed_here.begin(), failed_here.end());
    });

    const double seconds = progress.elapsed_seconds();
    std::printf("vita corrupt: %zu images x %zu corruptions x %zu severities: %zu written, %zu skipped (exist), %zu failed; "
                "%.2f s, %.1f written/s\n",
                images.size(), types.size(), severities.size(), written, skipped, failures.size(), seconds,
                seconds > 0 ? static_cast<double>(written) / seconds : 0.0);
    std::sort(failures.begin(), failures.end(), [](const auto& x, const auto& y) { return x.what < y.what; });
    for (const auto& f : failures)
        std::printf("failed %s: %s\n", f.what.c_str(), f.reason.c_str());
    if (!failures.empty())
        throw std::runtime_error(std::to_string(failures.size()) + " outputs failed (listed above; the others are done)");
}

void add_corrupt(CLI::App& parent)
{
    auto args = std::make_shared<corrupt_args>();
    auto& a = *args;
    auto* cmd = parent.add_subcommand("corrupt", vita::app::command_description("corrupt"));
    cmd->add_option("--in", a.in_dir, "Folder of 8-bit images (searched recursively; 1, 3 or 4 channels, alpha dropped)")
        ->required()->check(CLI::ExistingDirectory);
    cmd->add_option("--out", a.out_dir, "Output folder (created)");
    cmd->add_option("--types", a.types, "Comma-separated corruption names, or 'all'")
        ->delimiter(',')->capture_default_str();
    cmd->add_option("--severities", a.severities, "Severities: a list of numbers and ranges in 1..5, e.g. 1-5 or 1,3")->capture_default_str();
    cmd->add_option("--seed", a.seed, "User seed; each output's seed is derived from it, the relative path, corruption and severity")
        ->capture_default_str();
    cmd->add_option("--threads", a.threads, "Worker threads (0 = all cores)")->capture_default_str()
        ->check(vita::app::at_least(0));
    cmd->add_option("--contact-sheet", a.contact_sheet,
                    "Also write this PNG: the first image (by relative path) under every corruption (rows) at severities 0-5 (columns)");
    cmd->callback([args] {
        if (args->out_dir.empty() && args->contact_sheet.empty())
            throw CLI::ValidationError("--out or --contact-sheet is required");
        parse_types(args->types);  // usage errors before any work
        parse_severities(args->severities);
        run_corrupt(*args);
    });
}

const vita::app::registrar registered_corrupt{"corrupt", &add_corrupt};

}  // namespace
