// vita eval: the paper's evaluation protocol (Sec. IV-A) of a ViTA model file on data splits.
//   vita eval --model RUN/best.pt [--data DIR [--split S …]] [--dataset KIND:ROOT[,key=value…] …]
//             [--corruptions all --severities 1-5 --seed S] [--out REPORT] [--panels N] [--device …]
// Per domain (a --data split or a --dataset split, each -C corrupted copy the mean of its pairs):
// micro IoU / precision / recall of T at τ = 0.5, the PR curve of T, AP, the same for P alone. REPORT
// (default: <model folder>/eval): report.json (with model SHA-256, config, data roots, version, seed),
// report.md (Table II's layout), pr_curves.png, corruptions.md, panels/<domain>_<id>.png (Fig. 5).
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <torch/torch.h>

#include <opencv2/imgproc.hpp>

#include <vita/core/error.hpp>
#include <vita/corrupt/corruption.hpp>
#include <vita/cv/colormap.hpp>
#include <vita/cv/image_io.hpp>
#include <vita/cv/panel.hpp>
#include <vita/cv/plot.hpp>
#include <vita/data/read.hpp>
#include <vita/io/sha256.hpp>
#include <vita/metrics/domain_evaluation.hpp>
#include <vita/nn/vita_model/checkpoint.hpp>
#include <vita/version.hpp>

#include "commands.hpp"
#include "corrupt_layout.hpp"
#include "dataset_spec.hpp"
#include "numeric_option.hpp"
#include "registry.hpp"
#include "tiles.hpp"
#include "training_data.hpp"

namespace vita::app {
namespace {

namespace vn = nn::vita_model;
using nlohmann::json;

struct eval_run
{
    std::string model;
    data_source data;
    std::vector<std::string> splits;
    std::vector<std::string> datasets;  // --dataset KIND:ROOT[,key=value…]
    std::string out;
    std::size_t panels = 3;
    std::size_t batch = 4;
    std::string device = "cpu";
    int threads = 0;
    unsigned workers = 2;
    std::string corruptions;         // "all" or a comma-separated list; empty: none
    std::string severities = "1-5";
    std::uint64_t seed = 0;
};

/// "all" or "a,b" → the corruptions; "1-5" or "1,3" → the severities.
std::vector<corrupt::corruption> parse_corruptions(const std::string& spec)
{
    if (spec == "all")
        return {corrupt::all_corruptions.begin(), corrupt::all_corruptions.end()};
    std::vector<corrupt::corruption> out;
    std::string item;
    std::istringstream in(spec);
    while (std::getline(in, item, ','))
        out.push_back(corrupt::corruption_from_name(item, "--corruptions"));
    return out;
}

std::vector<int> parse_severities(const std::string& spec)
{
    std::vector<int> out;
    const auto dash = spec.find('-');
    try {
        if (dash != std::string::npos) {
            for (int k = std::stoi(spec.substr(0, dash)); k <= std::stoi(spec.substr(dash + 1)); ++k)
                out.push_back(k);
        } else {
            std::string item;
            std::istringstream in(spec);
            while (std::getline(in, item, ','))
                out.push_back(std::stoi(item));
        }
    } catch (const std::exception&) {
        out.clear();
    }
    if (out.empty())
        throw CLI::ValidationError("--severities", "'" + spec + "' is not a range a-b or a list of severities 1..5");
    for (int k : out)
        corrupt::check_severity(k);
    return out;
}

std::string percent(double v)
{
    char b[16];
    std::snprintf(b, sizeof b, "%.2f", 100 * v);
    return b;
}

json scores_json(const metrics::map_scores& m)
{
    return {{"iou", m.iou}, {"precision", m.precision}, {"recall", m.recall}, {"ap", m.ap}};
}

/// τ of the paper's protocol (Sec. IV-A): a pixel is predicted traversable iff its score ≥ τ
/// (metrics::confusion_options, the default of metrics::domain_evaluation that evaluate_dataset uses).
constexpr double eval_threshold = 0.5;

/// A domain to evaluate: the opened dataset, how it is corrupted ("" none, "yes" on the fly, or
/// the folder of a `vita corrupt` copy of its images) and where it came from (for the report).
struct planned_domain
{
    eval_domain domain;
    std::string corrupt;
    json source;
};

std::vector<planned_domain> plan_domains(const eval_run& run)
{
    std::vector<planned_domain> plan;
    if (!run.data.root.empty()) {
        const auto splits = run.splits.empty() ? test_splits(run.data) : run.splits;
        if (splits.empty())
            throw argument_error("argument '--data': '" + run.data.root.string() + "' has no test split (name one with --split)");
        for (const auto& split : splits) {
            eval_domain d{split, open_split(run.data, split, true), run.data.root / split / "images", split};
            json src{{"kind", run.data.is_synth() ? "synth" : "folders"},
                     {"root", std::filesystem::absolute(run.data.root).lexically_normal().string()},
                     {"splits", {split}}};
            if (!run.data.is_synth())
                src["labels"] = run.data.label_encoding;
            plan.push_back({std::move(d), "", std::move(src)});
        }
    } else if (!run.splits.empty()) {
        throw argument_error("argument '--split' selects splits of --data; with --dataset write KIND:ROOT,split=S");
    }
    for (const auto& text : run.datasets) {
        const auto spec = parse_dataset_spec(text);
        if (!spec.corrupt.empty() && spec.corrupt != "yes" && !std::filesystem::is_directory(spec.corrupt))
            throw argument_error("argument '--dataset' '" + text + "': corrupt= is '" + spec.corrupt +
                                 "', neither 'yes' (on the fly) nor a folder written by vita corrupt");
        for (auto& d : open_domains(spec)) {
            auto src = spec.to_json();
            src["splits"] = {d.split};
            plan.push_back({std::move(d), spec.corrupt, std::move(src)});
        }
    }
    if (plan.empty())
        throw argument_error("no data to evaluate: give --data DIR or one or more --dataset KIND:ROOT");
    for (std::size_t i = 0; i < plan.size(); ++i)
        for (std::size_t j = 0; j < i; ++j)
            if (plan[i].domain.name == plan[j].domain.name)
                throw argument_error("two domains are named '" + plan[i].domain.name + "' (give one of them name=…)");
    // --corruptions without any corrupt=: every domain on the fly (one --data folder's splits).
    const bool marked = std::any_of(plan.begin(), plan.end(), [](const auto& p) { return !p.corrupt.empty(); });
    if (!marked && !run.corruptions.empty())
        for (auto& p : plan)
            p.corrupt = "yes";
    return plan;
}

/// The corruption seed key of every sample of `d` by id: its image path relative to `image_root`
/// (the relative path `vita corrupt --in <image_root>` seeds by).
std::unordered_map<std::string, std::string> seed_keys(const data::dataset& d, const std::filesystem::path& image_root)
{
    std::unordered_map<std::string, std::string> keys;
    for (std::size_t i = 0; i < d.size(); ++i) {
        const auto& f = d.files(i);
        keys[f.id] = std::filesystem::relative(f.image, image_root).generic_string();
    }
    return keys;
}

void evaluate(const eval_run& run)
{
    if (run.threads > 0)
        at::set_num_threads(run.threads);
    const auto device = parse_device(run.device);
    auto plan = plan_domains(run);
    auto [config, model] = vn::load_vita_model(run.model);
    model->to(device);
    const std::filesystem::path out =
        run.out.empty() ? std::filesystem::path(run.model).parent_path() / "eval" : std::filesystem::path(run.out);
    std::filesystem::create_directories(out / "panels");

    // What the report needs to be reproduced: the model file's bytes, its configuration, the data,
    // the program, the seed of the corruptions and the decision rule.
    json model_config = json::object();
    for (const auto& [k, v] : vn::to_key_values(config))
        model_config[k] = v;
    json sources = json::array();
    for (const auto& p : plan)
        sources.push_back(p.source);
    json report{{"vita_version", version_string},
                {"model", run.model},
                {"model_sha256", io::sha256_file(run.model)},
                {"config", config.name},
                {"model_config", model_config},
                {"datasets", sources},
                {"seed", run.seed},
                {"threshold", eval_threshold},
                {"threshold_rule", "a pixel is predicted traversable iff its score >= threshold"},
                {"domains", json::object()}};
    std::vector<std::pair<std::string, metrics::domain_scores>> all;
    // The corrupted copies (<vita/corrupt/corruption.hpp>): each image under each corruption and
    // severity, seeded by (seed, image path relative to the domain's image root, corruption,
    // severity) as `vita corrupt` seeds them, computed on the fly or read from such a copy; the
    // domain "<name>-C" is the mean over the pairs (as GOOSE-val-C).
    const bool any_corrupted = std::any_of(plan.begin(), plan.end(), [](const auto& p) { return !p.corrupt.empty(); });
    const auto corruptions = !any_corrupted ? std::vector<corrupt::corruption>{}
                                            : parse_corruptions(run.corruptions.empty() ? "all" : run.corruptions);
    const auto severities = parse_severities(run.severities);
    if (any_corrupted) {
        json names = json::array();
        for (const auto c : corruptions)
            names.push_back(corrupt::name(c));
        report["corruption_setup"] = {
            {"corruptions", names},
            {"severities", severities},
            {"seed_rule", "corruption_seed(seed, image path relative to the domain's image root, corruption, severity)"}};
    }
    cv::line_chart by_severity;
    by_severity.title = "mean over the corruptions vs severity";
    by_severity.x_label = "severity";
    by_severity.y_label = "IoU / precision of T";
    by_severity.y_range = {0, 1};
    by_severity.integer_x = true;
    std::ofstream corruption_md;
    std::ostringstream breakdown_md;  // per corruption, the mean over severities (report.md)
    if (!corruptions.empty()) {
        corruption_md.open(out / "corruptions.md");
        corruption_md << "# " << config.name << " under corruption (IoU / precision of T at 0.5, %)\n";
    }
    const auto evaluate_corrupted = [&](const planned_domain& p, json& summary) {
        const auto& name = p.domain.name;
        const auto& d = *p.domain.dataset;
        const auto keys = seed_keys(d, p.domain.image_root);
        metrics::domain_scores mean;
        std::vector<double> iou_at(severities.size(), 0), precision_at(severities.size(), 0);
        corruption_md << "\n## " << name << (p.corrupt == "yes" ? " (on the fly)" : " (from " + p.corrupt + ")")
                      << "\n\n| corruption |";
        for (int k : severities)
            corruption_md << " " << k << " |";
        corruption_md << " mean |\n|---|";
        for (std::size_t i = 0; i <= severities.size(); ++i)
            corruption_md << "---:|";
        corruption_md << "\n";
        breakdown_md << "\n### " << name << "-C: per corruption, mean over severities";
        for (int k : severities)
            breakdown_md << " " << k;
        breakdown_md << "\n\n| corruption | IoU | Prec. | Rec. |\n|---|---:|---:|---:|\n";
        json& table = report["corruptions"][name];
        double n_pairs = 0;
        for (const auto c : corruptions) {
            corruption_md << "| " << corrupt::name(c) << " |";
            metrics::map_scores row;
            for (std::size_t j = 0; j < severities.size(); ++j) {
                const int k = severities[j];
                const auto transform = [&](const data::sample& x) {
                    const auto& key = keys.at(x.id);
                    ::cv::Mat rgb;
                    if (p.corrupt == "yes") {
                        ::cv::Mat bgr;
                        ::cv::cvtColor(x.image, bgr, ::cv::COLOR_RGB2BGR);
                        ::cv::cvtColor(corrupt::apply(bgr, c, k, corrupt::corruption_seed(run.seed, key, c, k)), rgb,
                                       ::cv::COLOR_BGR2RGB);
                        return rgb;
                    }
                    const auto file = std::filesystem::path(p.corrupt) / corrupt::name(c) / std::to_string(k) /
                                      corrupted_file_name(key);
                    rgb = data::read_rgb(file);
                    if (rgb.rows != x.image.rows || rgb.cols != x.image.cols)
                        throw argument_error("the corrupted copy '" + file.string() + "' is " + std::to_string(rgb.rows) +
                                             " x " + std::to_string(rgb.cols) + " but its image is " +
                                             std::to_string(x.image.rows) + " x " + std::to_string(x.image.cols));
                    return rgb;
                };
                const auto s = evaluate_dataset(model, config, d, device, run.batch, run.workers, false, 0, {}, nullptr,
                                                transform);
                const auto& t = s.traversability;
                auto cell = scores_json(t);
                cell["counts"] = {{"tp", t.counts.tp}, {"fp", t.counts.fp}, {"fn", t.counts.fn}, {"tn", t.counts.tn}};
                table[corrupt::name(c)][std::to_string(k)] = cell;
                corruption_md << " " << percent(t.iou) << " / " << percent(t.precision) << " |";
                row.iou += t.iou, row.precision += t.precision, row.recall += t.recall, row.ap += t.ap;
                iou_at[j] += t.iou;
                precision_at[j] += t.precision;
                for (auto* m : {&mean.traversability, &mean.semantic}) {
                    const auto& from = m == &mean.traversability ? s.traversability : s.semantic;
                    m->iou += from.iou, m->precision += from.precision, m->recall += from.recall, m->ap += from.ap;
                }
                mean.images = s.images;
                n_pairs += 1;
                std::printf("  %s %-18s severity %d: IoU %.4f  precision %.4f  recall %.4f\n", name.c_str(),
                            corrupt::name(c), k, t.iou, t.precision, t.recall);
                std::fflush(stdout);
            }
            const auto n = static_cast<double>(severities.size());
            row.iou /= n, row.precision /= n, row.recall /= n, row.ap /= n;
            corruption_md << " " << percent(row.iou) << " |\n";
            breakdown_md << "| " << corrupt::name(c) << " | " << percent(row.iou) << " | " << percent(row.precision)
                         << " | " << percent(row.recall) << " |\n";
            summary["per_corruption"][corrupt::name(c)] = scores_json(row);
        }
        for (auto* m : {&mean.traversability, &mean.semantic}) {
            m->iou /= n_pairs, m->precision /= n_pairs, m->recall /= n_pairs, m->ap /= n_pairs;
        }
        cv::chart_series iou{"IoU " + name, {}, {}}, precision{"precision " + name, {}, {}};
        for (std::size_t j = 0; j < severities.size(); ++j) {
            iou.x.push_back(severities[j]);
            iou.y.push_back(iou_at[j] / static_cast<double>(corruptions.size()));
            precision.x.push_back(severities[j]);
            precision.y.push_back(precision_at[j] / static_cast<double>(corruptions.size()));
        }
        by_severity.series.push_back(std::move(iou));
        by_severity.series.push_back(std::move(precision));
        const auto& t = mean.traversability;
        std::printf("%-16s IoU %.4f  precision %.4f  recall %.4f  AP %.4f (mean over %g corruption-severity pairs)\n",
                    (name + "-C").c_str(), t.iou, t.precision, t.recall, t.ap, n_pairs);
        return mean;
    };
    cv::line_chart pr;
    pr.title = "precision-recall: T per domain, then P alone";
    pr.x_label = "recall";
    pr.y_label = "precision";
    pr.x_range = {0, 1};
    pr.y_range = {0, 1};
    std::vector<cv::chart_series> p_curves;
    for (const auto& p : plan) {
        const auto& name = p.domain.name;
        const auto& d = *p.domain.dataset;
        data::validate(d, false);
        const auto s = evaluate_dataset(model, config, d, device, run.batch, run.workers, true, run.panels,
                                        [&](evaluated_image im) {
            const auto& m = im.maps;
            std::vector<cv::captioned> tiles = {{"image", image_tile(im.sample.image)},
                                                {"GT", label_tile(im.sample.label)},
                                                {"P", colour(m.probability)},
                                                {"C", colour(m.confidence)}};
            if (m.r_slope.defined()) {
                tiles.push_back({"R_slope", colour(m.r_slope)});
                tiles.push_back({"R_elev", colour(m.r_elev)});
            }
            tiles.push_back({"T", colour(m.traversability)});
            auto file = im.sample.id;
            std::replace(file.begin(), file.end(), '/', '_');
            cv::write_image((out / "panels" / (name + "_" + file + ".png")).string(), cv::compose_panel(tiles, 256));
        });
        const auto& t = s.traversability;
        std::printf("%-16s IoU %.4f  precision %.4f  recall %.4f  AP %.4f | P only: IoU %.4f  precision %.4f  "
                    "recall %.4f  AP %.4f (%lld images)\n",
                    name.c_str(), t.iou, t.precision, t.recall, t.ap, s.semantic.iou, s.semantic.precision,
                    s.semantic.recall, s.semantic.ap, static_cast<long long>(s.images));
        auto j = scores_json(t);
        j["images"] = s.images;
        j["source"] = p.source;
        j["semantic_only"] = scores_json(s.semantic);
        j["counts"] = {{"tp", t.counts.tp}, {"fp", t.counts.fp}, {"fn", t.counts.fn}, {"tn", t.counts.tn}};
        report["domains"][name] = j;
        const auto curve = [&](const metrics::map_scores& m, const std::string& label) {
            cv::chart_series c{label, {}, {}};
            for (const auto& q : m.curve) {
                c.x.push_back(q.recall);
                c.y.push_back(q.precision);
            }
            return c;
        };
        pr.series.push_back(curve(t, "T " + name));
        p_curves.push_back(curve(s.semantic, "P " + name));
        all.emplace_back(name, s);
        if (!p.corrupt.empty()) {
            json jc;
            const auto c = evaluate_corrupted(p, jc);
            const auto scores = scores_json(c.traversability);
            for (const auto& e : scores.items())
                jc[e.key()] = e.value();
            jc["images"] = c.images;
            jc["semantic_only"] = scores_json(c.semantic);
            jc["pairs"] = corruptions.size() * severities.size();
            jc["corrupted_from"] = p.corrupt == "yes" ? "on the fly" : p.corrupt;
            jc["source"] = p.source;
            report["domains"][name + "-C"] = jc;
            all.emplace_back(name + "-C", c);
        }
    }
    // The mean over the domains (macro over domains, each domain's values micro over its pixels).
    const auto mean = [&](auto pick) {
        double v = 0;
        for (const auto& [n, s] : all)
            v += pick(s);
        return v / static_cast<double>(all.size());
    };
    json m{{"iou", mean([](const auto& s) { return s.traversability.iou; })},
           {"precision", mean([](const auto& s) { return s.traversability.precision; })},
           {"recall", mean([](const auto& s) { return s.traversability.recall; })},
           {"ap", mean([](const auto& s) { return s.traversability.ap; })},
           {"semantic_only",
            {{"iou", mean([](const auto& s) { return s.semantic.iou; })},
             {"precision", mean([](const auto& s) { return s.semantic.precision; })},
             {"recall", mean([](const auto& s) { return s.semantic.recall; })},
             {"ap", mean([](const auto& s) { return s.semantic.ap; })}}}};
    report["mean"] = m;
    std::ofstream(out / "report.json") << report.dump(2) << '\n';

    std::ofstream md(out / "report.md");
    const auto pct = percent;
    md << "# " << config.name << " (" << run.model << ")\n\n"
       << "## Table II layout\n\nIoU / Precision / Recall (%) of T at τ = " << eval_threshold
       << " (a pixel is traversable iff T ≥ τ); a `-C` domain is the mean over its " << corruptions.size() * severities.size()
       << " corruption-severity pairs.\n\n| Method |";
    for (const auto& [n, s] : all)
        md << " " << n << " |";
    md << "\n|---|";
    for (std::size_t i = 0; i < all.size(); ++i)
        md << ":---:|";
    md << "\n| " << config.name << " |";
    for (const auto& [n, s] : all)
        md << " " << pct(s.traversability.iou) << " / " << pct(s.traversability.precision) << " / "
           << pct(s.traversability.recall) << " |";
    md << "\n\n## Per domain\n\nT = fused score at τ = 0.5; P = semantic probability alone. Values in %.\n\n"
       << "| domain | IoU | Prec. | Rec. | AP | IoU (P) | Prec. (P) | Rec. (P) | AP (P) | images |\n"
       << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const auto& [n, s] : all)
        md << "| " << n << " | " << pct(s.traversability.iou) << " | " << pct(s.traversability.precision) << " | "
           << pct(s.traversability.recall) << " | " << pct(s.traversability.ap) << " | " << pct(s.semantic.iou) << " | "
           << pct(s.semantic.precision) << " | " << pct(s.semantic.recall) << " | " << pct(s.semantic.ap) << " | "
           << s.images << " |\n";
    md << "| **mean** | " << pct(m["iou"]) << " | " << pct(m["precision"]) << " | " << pct(m["recall"]) << " | "
       << pct(m["ap"]) << " | " << pct(m["semantic_only"]["iou"]) << " | " << pct(m["semantic_only"]["precision"])
       << " | " << pct(m["semantic_only"]["recall"]) << " | " << pct(m["semantic_only"]["ap"]) << " | |\n";
    if (!corruptions.empty())
        md << "\n## Corruptions\n\nEvery pair in corruptions.md; IoU and precision against severity in "
              "corruption_severity.png.\n"
           << breakdown_md.str();
    md << "\n## Reproduction\n\n"
       << "- vita " << version_string << "\n- model: `" << run.model << "`, SHA-256 `"
       << report["model_sha256"].get<std::string>() << "`, configuration " << config.name
       << " (every key in report.json, model_config)\n- threshold: τ = " << eval_threshold
       << ", a pixel is predicted traversable iff its score ≥ τ\n";
    if (!corruptions.empty())
        md << "- corruptions: seed " << run.seed << ", severities " << run.severities
           << ", each image seeded by (seed, its path under the domain's image root, corruption, severity)\n";
    for (const auto& p : plan)
        md << "- " << p.domain.name << ": " << p.source.dump() << "\n";
    for (auto& c : p_curves)
        pr.series.push_back(std::move(c));
    cv::write_image((out / "pr_curves.png").string(), pr.render());
    if (!corruptions.empty())
        cv::write_image((out / "corruption_severity.png").string(), by_severity.render());
    std::printf("%-16s IoU %.4f  precision %.4f  recall %.4f  AP %.4f\nvita eval: report in %s (report.json, report.md, "
                "pr_curves.png, panels/)\n",
                "mean", m["iou"].get<double>(), m["precision"].get<double>(), m["recall"].get<double>(),
                m["ap"].get<double>(), out.string().c_str());
}

void add_eval(CLI::App& parent)
{
    auto run = std::make_shared<eval_run>();
    auto* cmd = parent.add_subcommand("eval", command_description("eval"));
    cmd->add_option("--model", run->model, "a ViTA model file or training checkpoint (RUN/best.pt)")
        ->required()
        ->check(CLI::ExistingFile);
    cmd->add_option("--data", run->data.root, "a data folder (vita synth layout, or <split>/images,labels[,depth])");
    cmd->add_option("--split", run->splits, "--data: splits to evaluate (default: every split but train and val)");
    cmd->add_option("--dataset", run->datasets,
                    "a dataset in its published layout, repeatable: KIND:ROOT[,split=S][,name=N][,corrupt=yes|DIR] "
                    "with KIND goose (remap=FILE), orfd, cityscapes, acdc (condition=C; default the four pooled), "
                    "folder (labels=binary_0_1|binary_0_255|MAP.json) or synth; corrupt=yes adds the domain "
                    "'<name>-C' under --corruptions on the fly, corrupt=DIR reads it from vita corrupt's output for "
                    "the domain's image folder (docs/data.md)");
    cmd->add_option("--out", run->out, "the report folder (default: <model folder>/eval)");
    cmd->add_option("--label-encoding", run->data.label_encoding,
                    "plain folders: label PNG values: binary_0_1, binary_0_255 or a class-map JSON file (as vita data check --labels)")
        ->capture_default_str();
    cmd->add_option("--panels", run->panels, "qualitative panels per domain")->capture_default_str()
        ->check(vita::app::at_least(0));
    cmd->add_option("--batch", run->batch, "images per forward pass")->capture_default_str()
        ->check(vita::app::greater_than(0));
    cmd->add_option("--device", run->device, "cpu, cuda or cuda:<i>")->capture_default_str();
    cmd->add_option("--threads", run->threads, "intra-op threads (0: LibTorch's default)")
        ->check(vita::app::at_least(0));
    cmd->add_option("--workers", run->workers, "data loader threads")->capture_default_str()
        ->check(vita::app::greater_than(0));
    cmd->add_option("--corruptions", run->corruptions,
                    "the corruptions of the domains marked corrupt= (none marked: of every domain, on the fly): 'all' "
                    "(the 15 of ImageNet-C, the default with corrupt=) or a list (gaussian_noise,fog,…); each "
                    "corrupted domain adds '<name>-C', the mean over corruptions and severities, to the report, "
                    "with corruptions.md and corruption_severity.png");
    cmd->add_option("--severities", run->severities, "with --corruptions: a range 1-5 or a list 1,3")->capture_default_str();
    cmd->add_option("--seed", run->seed, "with --corruptions: the seed of the random corruptions")->capture_default_str();
    cmd->callback([run] { evaluate(*run); });
}

}  // namespace

static const registrar registered_eval{"eval", &add_eval};

}  // namespace vita::app
