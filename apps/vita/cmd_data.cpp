// `vita data check`: lists and validates a dataset with the vita/data readers (every file opened,
// errors naming the file), then prints per split the sample count, the frequency of every raw
// class id with the value its encoding gives it, the positive rate over labelled pixels (ignore
// excluded), and the class -> value table of a class map or remap.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include <vita/core/error.hpp>
#include <vita/data/acdc.hpp>
#include <vita/data/cityscapes.hpp>
#include <vita/data/folder.hpp>
#include <vita/data/goose.hpp>
#include <vita/data/orfd.hpp>
#include <vita/data/synth_split.hpp>

#include "commands.hpp"
#include "dataset_spec.hpp"
#include "numeric_option.hpp"
#include "parallel.hpp"
#include "progress.hpp"
#include "registry.hpp"

namespace {

namespace fs = std::filesystem;
namespace data = vita::data;

struct check_args
{
    std::string kind, root, split, condition, remap, labels = "binary_0_255", depth_kind, synth_label = "train", name;
    double depth_scale = 1.0;
    bool need_depth = false;
    unsigned threads = 0;
};

/// The splits to check: the one asked for, or every split of the layout that exists.
std::vector<std::unique_ptr<data::file_dataset>> open_splits(const check_args& a)
{
    std::vector<std::unique_ptr<data::file_dataset>> out;
    const fs::path root = a.root;
    const auto take = [&](std::unique_ptr<data::dataset> d) {
        auto* f = dynamic_cast<data::file_dataset*>(d.get());
        if (!f)
            throw vita::argument_error("internal: the reader of '" + a.kind + "' is not a file_dataset");
        d.release();
        out.emplace_back(f);
    };
    const auto splits = [&](std::vector<std::string> all, const fs::path& under) {
        if (!a.split.empty())
            return std::vector<std::string>{a.split};
        std::vector<std::string> found;
        for (const auto& s : all)
            if (fs::is_directory(under / s))
                found.push_back(s);
        if (found.empty())
            throw vita::argument_error("'" + under.string() + "' holds none of the splits of a " + a.kind + " dataset");
        return found;
    };
    if (a.kind == "synth") {
        const auto which = a.synth_label == "eval" ? data::synth_label::eval : data::synth_label::train;
        for (const auto& s : a.split.empty() ? data::synth_splits(root) : std::vector<std::string>{a.split})
            take(data::open_synth_split(root, s, which));
    } else if (a.kind == "folder") {
        data::folder_options o{vita::app::encoding_by_name(a.labels)};
        if (!a.depth_kind.empty())
            o.depth_kind = a.depth_kind == "depth" ? vita::geometry::depth_kind::depth : vita::geometry::depth_kind::inverse_depth;
        o.depth_scale = a.depth_scale;
        o.name = a.name;
        take(data::open_folder(root, o));
    } else if (a.kind == "goose") {
        const fs::path remap = a.remap.empty() ? vita::app::default_goose_remap() : fs::path(a.remap);
        for (const auto& s : splits({"train", "val", "test"}, root / "images"))
            out.push_back(data::open_goose(root, s, remap));
    } else if (a.kind == "cityscapes") {
        for (const auto& s : splits({"train", "val", "test"}, root / "leftImg8bit"))
            out.push_back(data::open_cityscapes(root, s));
    } else if (a.kind == "acdc") {
        const auto conditions = a.condition.empty() ? data::acdc_conditions() : std::vector<std::string>{a.condition};
        for (const auto& c : conditions)
            for (const auto& s : splits({"train", "val"}, root / "rgb_anon" / c))
                out.push_back(data::open_acdc(root, c, s));
    } else {  // orfd
        for (const auto& s : splits({"training", "validation", "testing"}, root))
            out.push_back(data::open_orfd(root, s, a.depth_scale == 1.0 ? 1.0 / 256.0 : a.depth_scale));
    }
    return out;
}

/// Pixel counts per raw label value.
std::map<int, std::int64_t> class_counts(const data::file_dataset& d, unsigned threads)
{
    std::map<int, std::int64_t> counts;
    std::mutex mutex;
    vita::app::progress_bar progress("classes " + d.name(), d.size());
    vita::app::parallel_for(d.size(), threads, [&](std::size_t i) {
        const cv::Mat raw = d.raw_label(i);
        std::map<int, std::int64_t> local;
        for (int r = 0; r < raw.rows; ++r)
            for (int c = 0; c < raw.cols; ++c)
                ++local[raw.depth() == CV_16U ? raw.at<std::uint16_t>(r, c) : raw.at<std::uint8_t>(r, c)];
        {
            std::lock_guard<std::mutex> lock(mutex);
            for (const auto& [v, n] : local)
                counts[v] += n;
        }
        progress.advance();
    });
    return counts;
}

std::string class_name(const data::label_encoding& e, int id)
{
    for (const auto& entry : e.entries())
        if (entry.id == id)
            return entry.name.empty() ? "-" : entry.name;
    return "-";
}

std::string value_name(std::optional<std::uint8_t> v)
{
    if (!v)
        return "unmapped";
    return *v == 1 ? "1 traversable" : *v == 0 ? "0 not" : "255 ignore";
}

void run_check(const check_args& a)
{
    const auto splits = open_splits(a);
    std::printf("vita data check: %s dataset at %s, %zu split(s)\n", a.kind.c_str(), a.root.c_str(), splits.size());
    for (const auto& d : splits) {
        {
            vita::app::progress_bar progress("validate " + d->name(), d->size());
            data::validate(*d, a.need_depth, [&](std::size_t, std::size_t) { progress.advance(); });
        }
        const auto counts = class_counts(*d, a.threads);
        std::int64_t total = 0, positive = 0, ignored = 0;
        for (const auto& [id, n] : counts) {
            total += n;
            const auto v = d->encoding().value_of(id);
            positive += v == data::label_value::traversable ? n : 0;
            ignored += v == data::label_value::ignore ? n : 0;
        }
        const auto kind = d->depth_kind();
        std::printf("\nsplit %s: %zu samples, teacher depth: %s, labels: %s\n", d->name().c_str(), d->size(),
                    kind ? vita::geometry::to_string(*kind) : "none", d->encoding().name().c_str());
        std::printf("  %-22s %6s %-14s %14s %8s\n", "class", "id", "value", "pixels", "share");
        for (const auto& [id, n] : counts)
            std::printf("  %-22s %6d %-14s %14lld %7.3f%%\n", class_name(d->encoding(), id).c_str(), id,
                        value_name(d->encoding().value_of(id)).c_str(), static_cast<long long>(n),
                        100.0 * static_cast<double>(n) / static_cast<double>(total));
        const std::int64_t labelled = total - ignored;
        std::printf("  positive rate over labelled pixels: %.3f%% (%lld of %lld; ignored: %.3f%% of all pixels)\n",
                    labelled ? 100.0 * static_cast<double>(positive) / static_cast<double>(labelled) : 0.0,
                    static_cast<long long>(positive), static_cast<long long>(labelled),
                    total ? 100.0 * static_cast<double>(ignored) / static_cast<double>(total) : 0.0);
    }
    const auto& e = splits.front()->encoding();
    std::printf("\nclass -> value table of %s", e.name().c_str());
    std::printf(e.unmapped() ? " (ids not listed: %s)\n" : " (ids not listed: an error)\n",
                value_name(e.unmapped()).c_str());
    for (const auto& entry : e.entries())
        std::printf("  %6lld  %-22s %s\n", static_cast<long long>(entry.id), entry.name.empty() ? "-" : entry.name.c_str(),
                    value_name(entry.value).c_str());
}

void add_data(CLI::App& parent)
{
    auto* cmd = parent.add_subcommand("data", vita::app::command_description("data"));
    cmd->require_subcommand(1);
    auto args = std::make_shared<check_args>();
    auto& a = *args;
    auto* check = cmd->add_subcommand(
        "check",
        "List and validate a dataset (every file opened; errors name the file), then print per split the sample count,\n"
        "the frequency of each raw class id with its value, the positive rate over labelled pixels (ignore excluded)\n"
        "and the class -> value table of the encoding.");
    check->add_option("--dataset", a.kind, "Layout: goose, orfd, cityscapes, acdc, folder or synth")
        ->required()->check(CLI::IsMember({"goose", "orfd", "cityscapes", "acdc", "folder", "synth"}));
    check->add_option("--root", a.root, "The dataset's root folder")->required()->check(CLI::ExistingDirectory);
    check->add_option("--split", a.split, "One split (default: every split that exists; synth: those of manifest.json)");
    check->add_option("--condition", a.condition, "acdc: one condition (fog, night, rain, snow; default: all)");
    check->add_option("--remap", a.remap, "goose: class remap by name (default: the shipped data/remaps/goose_traversable.json)")
        ->check(CLI::ExistingFile);
    check->add_option("--labels", a.labels,
                      "folder: label encoding, 'binary_0_1', 'binary_0_255' or a JSON class map file")->capture_default_str();
    check->add_option("--depth-kind", a.depth_kind, "folder: what root/depth holds, 'depth' or 'inverse_depth'")
        ->check(CLI::IsMember({"depth", "inverse_depth"}));
    check->add_option("--depth-scale", a.depth_scale, "16-bit PNG depth: stored value x scale (orfd default: 1/256)")
        ->check(vita::app::greater_than(0));
    check->add_option("--name", a.name, "folder: the domain name (default: the folder's name)");
    check->add_option("--synth-label", a.synth_label, "synth: 'train' (traversable/) or 'eval' (eval/)")->capture_default_str()
        ->check(CLI::IsMember({"train", "eval"}));
    check->add_flag("--need-depth", a.need_depth, "Fail unless every sample has a readable teacher depth map");
    check->add_option("--threads", a.threads, "Worker threads for the class counts (0 = all cores)")->capture_default_str()
        ->check(vita::app::at_least(0));
    check->callback([args] { run_check(*args); });
}

const vita::app::registrar registered_data{"data", &add_data};

}  // namespace
