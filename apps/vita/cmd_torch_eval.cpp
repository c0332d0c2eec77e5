// vita eval: the paper's evaluation protocol (Sec. IV-A) of a ViTA model file on data splits.
//   vita eval --model RUN/best.pt --data DIR [--split S …] [--out REPORT] [--panels N] [--device …]
// Per split (domain): micro IoU / precision / recall of T at τ = 0.5, the PR curve of T and its
// AP, and the same for P alone (semantic only). REPORT (default: next to the model, eval/):
// report.json, report.md (the layout of the paper's Tables II/III), pr_curves.png and Fig. 5-style
// panels panels/<domain>_<id>.png (image, GT, P, C, R_slope, R_elev, T).
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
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
#include <vita/metrics/domain_evaluation.hpp>
#include <vita/nn/vita_model/checkpoint.hpp>
#include <vita/version.hpp>

#include "registry.hpp"
#include "torch_commands.hpp"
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

/// A map (1, H, W) in turbo, or the gray label (0 black, 1 white, ignore mid-gray).
cv::raster<std::uint8_t> colour(const torch::Tensor& m)
{
    const auto f = m.to(torch::kFloat32).contiguous();
    return cv::colorize(f.data_ptr<float>(), {f.size(-2), f.size(-1), 1}, 0.0, 1.0);
}

cv::raster<std::uint8_t> label_tile(const ::cv::Mat& label)
{
    cv::raster<std::uint8_t> r;
    r.extent = {label.rows, label.cols, 1};
    r.values.resize(static_cast<std::size_t>(label.total()));
    for (int y = 0; y < label.rows; ++y)
        for (int x = 0; x < label.cols; ++x) {
            const auto v = label.at<std::uint8_t>(y, x);
            r.values[static_cast<std::size_t>(y * label.cols + x)] = v == 1 ? 255 : v == 0 ? 0 : 128;
        }
    return r;
}

cv::raster<std::uint8_t> image_tile(const ::cv::Mat& rgb)
{
    cv::raster<std::uint8_t> r;
    r.extent = {rgb.rows, rgb.cols, 3};
    r.values.resize(static_cast<std::size_t>(rgb.total() * 3));
    for (int y = 0; y < rgb.rows; ++y)
        for (int x = 0; x < rgb.cols; ++x) {
            const auto p = rgb.at<::cv::Vec3b>(y, x);
            auto* o = &r.values[static_cast<std::size_t>((y * rgb.cols + x) * 3)];
            o[0] = p[2], o[1] = p[1], o[2] = p[0];  // RGB sample → BGR tile
        }
    return r;
}

void evaluate(const eval_run& run)
{
    if (run.threads > 0)
        at::set_num_threads(run.threads);
    const auto device = parse_device(run.device);
    auto [config, model] = vn::load_vita_model(run.model);
    model->to(device);
    const auto splits = run.splits.empty() ? test_splits(run.data) : run.splits;
    if (splits.empty())
        throw argument_error("argument '--data': '" + run.data.root.string() + "' has no test split (name one with --split)");
    const std::filesystem::path out =
        run.out.empty() ? std::filesystem::path(run.model).parent_path() / "eval" : std::filesystem::path(run.out);
    std::filesystem::create_directories(out / "panels");

    json report{{"vita_version", version_string}, {"model", run.model},  {"config", config.name},
                {"data", run.data.root.string()}, {"threshold", 0.5},    {"domains", json::object()}};
    std::vector<std::pair<std::string, metrics::domain_scores>> all;
    // The corrupted copies of every split, on the fly (<vita/corrupt/corruption.hpp>): each image
    // under each corruption and severity, seeded by (seed, sample id, corruption, severity) as
    // `vita corrupt` writes them; the domain "<split>-C" is the mean over the pairs (as GOOSE-val-C).
    const auto corruptions = run.corruptions.empty() ? std::vector<corrupt::corruption>{} : parse_corruptions(run.corruptions);
    const auto severities = parse_severities(run.severities);
    cv::line_chart by_severity;
    by_severity.title = "mean over the corruptions vs severity";
    by_severity.x_label = "severity";
    by_severity.y_label = "IoU / precision of T";
    by_severity.y_range = {0, 1};
    std::ofstream corruption_md;
    if (!corruptions.empty()) {
        corruption_md.open(out / "corruptions.md");
        corruption_md << "# " << config.name << " under corruption (IoU / precision of T at 0.5, %)\n";
    }
    const auto evaluate_corrupted = [&](const std::string& split, const data::dataset& d) {
        metrics::domain_scores mean;
        std::vector<double> iou_at(severities.size(), 0), precision_at(severities.size(), 0);
        corruption_md << "\n## " << split << "\n\n| corruption |";
        for (int k : severities)
            corruption_md << " " << k << " |";
        corruption_md << " mean |\n|---|";
        for (std::size_t i = 0; i <= severities.size(); ++i)
            corruption_md << "---:|";
        corruption_md << "\n";
        json& table = report["corruptions"][split];
        double n_pairs = 0;
        for (const auto c : corruptions) {
            corruption_md << "| " << corrupt::name(c) << " |";
            double row_iou = 0;
            for (std::size_t j = 0; j < severities.size(); ++j) {
                const int k = severities[j];
                const auto s = evaluate_dataset(model, config, d, device, run.batch, run.workers, false, 0, {}, nullptr,
                                                [&](const data::sample& x) {
                    ::cv::Mat bgr, rgb;
                    ::cv::cvtColor(x.image, bgr, ::cv::COLOR_RGB2BGR);
                    ::cv::cvtColor(corrupt::apply(bgr, c, k, corrupt::corruption_seed(run.seed, x.id, c, k)), rgb,
                                   ::cv::COLOR_BGR2RGB);
                    return rgb;
                });
                const auto& t = s.traversability;
                table[corrupt::name(c)][std::to_string(k)] = scores_json(t);
                corruption_md << " " << percent(t.iou) << " / " << percent(t.precision) << " |";
                row_iou += t.iou;
                iou_at[j] += t.iou;
                precision_at[j] += t.precision;
                for (auto* m : {&mean.traversability, &mean.semantic}) {
                    const auto& from = m == &mean.traversability ? s.traversability : s.semantic;
                    m->iou += from.iou, m->precision += from.precision, m->recall += from.recall, m->ap += from.ap;
                }
                mean.images = s.images;
                n_pairs += 1;
                std::printf("  %s %-18s severity %d: IoU %.4f  precision %.4f  recall %.4f\n", split.c_str(), corrupt::name(c),
                            k, t.iou, t.precision, t.recall);
                std::fflush(stdout);
            }
            corruption_md << " " << percent(row_iou / static_cast<double>(severities.size())) << " |\n";
        }
        for (auto* m : {&mean.traversability, &mean.semantic}) {
            m->iou /= n_pairs, m->precision /= n_pairs, m->recall /= n_pairs, m->ap /= n_pairs;
        }
        cv::chart_series iou{"IoU " + split, {}, {}}, precision{"precision " + split, {}, {}};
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
                    (split + "-C").c_str(), t.iou, t.precision, t.recall, t.ap, n_pairs);
        return mean;
    };
    cv::line_chart pr;
    pr.title = "precision-recall: T per domain, then P alone";
    pr.x_label = "recall";
    pr.y_label = "precision";
    pr.x_range = {0, 1};
    pr.y_range = {0, 1};
    std::vector<cv::chart_series> p_curves;
    for (const auto& split : splits) {
        const auto d = open_split(run.data, split, true);
        data::validate(*d, false);
        std::size_t kept = 0;
        const auto s = evaluate_dataset(model, config, *d, device, run.batch, run.workers, true, run.panels,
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
            auto name = im.sample.id;
            std::replace(name.begin(), name.end(), '/', '_');
            cv::write_image((out / "panels" / (split + "_" + name + ".png")).string(), cv::compose_panel(tiles, 256));
            ++kept;
        });
        const auto& t = s.traversability;
        std::printf("%-16s IoU %.4f  precision %.4f  recall %.4f  AP %.4f | P only: IoU %.4f  precision %.4f  "
                    "recall %.4f  AP %.4f (%lld images)\n",
                    split.c_str(), t.iou, t.precision, t.recall, t.ap, s.semantic.iou, s.semantic.precision,
                    s.semantic.recall, s.semantic.ap, static_cast<long long>(s.images));
        auto j = scores_json(t);
        j["images"] = s.images;
        j["semantic_only"] = scores_json(s.semantic);
        j["counts"] = {{"tp", t.counts.tp}, {"fp", t.counts.fp}, {"fn", t.counts.fn}, {"tn", t.counts.tn}};
        report["domains"][split] = j;
        const auto curve = [&](const metrics::map_scores& m, const std::string& name) {
            cv::chart_series c{name, {}, {}};
            for (const auto& p : m.curve) {
                c.x.push_back(p.recall);
                c.y.push_back(p.precision);
            }
            return c;
        };
        pr.series.push_back(curve(t, "T " + split));
        p_curves.push_back(curve(s.semantic, "P " + split));
        all.emplace_back(split, s);
        if (!corruptions.empty()) {
            const auto c = evaluate_corrupted(split, *d);
            auto jc = scores_json(c.traversability);
            jc["images"] = c.images;
            jc["semantic_only"] = scores_json(c.semantic);
            jc["pairs"] = corruptions.size() * severities.size();
            report["domains"][split + "-C"] = jc;
            all.emplace_back(split + "-C", c);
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
    md << "# " << config.name << " (" << run.model << ")\n\n"
       << "T = fused score at τ = 0.5; P = semantic probability alone. Values in %.\n\n"
       << "| domain | IoU | Prec. | Rec. | AP | IoU (P) | Prec. (P) | Rec. (P) | AP (P) | images |\n"
       << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    const auto pct = percent;
    for (const auto& [n, s] : all)
        md << "| " << n << " | " << pct(s.traversability.iou) << " | " << pct(s.traversability.precision) << " | "
           << pct(s.traversability.recall) << " | " << pct(s.traversability.ap) << " | " << pct(s.semantic.iou) << " | "
           << pct(s.semantic.precision) << " | " << pct(s.semantic.recall) << " | " << pct(s.semantic.ap) << " | "
           << s.images << " |\n";
    md << "| **mean** | " << pct(m["iou"]) << " | " << pct(m["precision"]) << " | " << pct(m["recall"]) << " | "
       << pct(m["ap"]) << " | " << pct(m["semantic_only"]["iou"]) << " | " << pct(m["semantic_only"]["precision"])
       << " | " << pct(m["semantic_only"]["recall"]) << " | " << pct(m["semantic_only"]["ap"]) << " | |\n";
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
    auto* cmd = parent.add_subcommand("eval", torch_command_description("eval"));
    cmd->add_option("--model", run->model, "a ViTA model file or training checkpoint (RUN/best.pt)")
        ->required()
        ->check(CLI::ExistingFile);
    cmd->add_option("--data", run->data.root, "the data folder (vita synth layout, or <split>/images,labels[,depth])")
        ->required();
    cmd->add_option("--split", run->splits, "splits to evaluate (default: every split but train and val)");
    cmd->add_option("--out", run->out, "the report folder (default: <model folder>/eval)");
    cmd->add_option("--label-encoding", run->data.label_encoding,
                    "plain folders: label PNG values: binary_0_1, binary_0_255 or a class-map JSON file (as vita data check --labels)")
        ->capture_default_str();
    cmd->add_option("--panels", run->panels, "qualitative panels per domain")->capture_default_str();
    cmd->add_option("--batch", run->batch, "images per forward pass")->capture_default_str()->check(CLI::PositiveNumber);
    cmd->add_option("--device", run->device, "cpu, cuda or cuda:<i>")->capture_default_str();
    cmd->add_option("--threads", run->threads, "intra-op threads (0: LibTorch's default)")->check(CLI::NonNegativeNumber);
    cmd->add_option("--workers", run->workers, "data loader threads")->capture_default_str()->check(CLI::PositiveNumber);
    cmd->add_option("--corruptions", run->corruptions,
                    "also evaluate every split under these corruptions, on the fly: 'all' (the 15 of ImageNet-C) or "
                    "a list (gaussian_noise,fog,…); each adds a domain '<split>-C', the mean over corruptions and "
                    "severities, and corruptions.md, corruption_severity.png");
    cmd->add_option("--severities", run->severities, "with --corruptions: a range 1-5 or a list 1,3")->capture_default_str();
    cmd->add_option("--seed", run->seed, "with --corruptions: the seed of the random corruptions")->capture_default_str();
    cmd->callback([run] { evaluate(*run); });
}

}  // namespace

static const registrar reg{"eval", &add_eval};

}  // namespace vita::app
