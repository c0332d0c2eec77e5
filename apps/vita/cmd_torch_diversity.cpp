// vita diversity: the paper's Fig. 4 for models trained with different multi-hypothesis strategies
// (PDT, WTA, aMCL: same data, same seed) — each semantic token's map σ(M_k) and the inter-token
// variance p_var side by side, and where the variance lies: its mean in a band around the label
// boundaries against its mean elsewhere (<vita/metrics/boundary_band.hpp>).
//   vita diversity --model PDT=a.pt --model WTA=b.pt --model aMCL=c.pt --data DIR [--split S]
//                  [--images N] [--band W] [--out DIR]
// Output: DIR/diversity.json, DIR/diversity.md and DIR/diversity_<sample>.png (a row per model).
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <torch/torch.h>

#include <vita/core/error.hpp>
#include <vita/cv/image_io.hpp>
#include <vita/cv/panel.hpp>
#include <vita/metrics/boundary_band.hpp>
#include <vita/nn/vita_model/checkpoint.hpp>
#include <vita/uncertainty/moments.hpp>
#include <vita/version.hpp>

#include "commands.hpp"
#include "numeric_option.hpp"
#include "registry.hpp"
#include "tiles.hpp"
#include "training_data.hpp"

namespace vita::app {
namespace {

namespace vn = nn::vita_model;
using nlohmann::json;

struct diversity_run
{
    std::vector<std::string> models;  // NAME=FILE
    data_source data;
    std::string split;
    std::string out = "diversity";
    std::size_t images = 3;
    int band = metrics::boundary_band_options{}.width;
    std::size_t batch = 4;
    std::string device = "cpu";
    int threads = 0;
    unsigned workers = 2;
};

/// One model's token maps for the figure and its band statistics over the split.
struct model_result
{
    std::string name, file;
    std::int64_t tokens = 0;
    metrics::band_means variance;
    std::vector<double> token_mean;             ///< mean σ(M_k) over labelled pixels, per token
    std::vector<torch::Tensor> figure_tokens;   ///< (K, H, W) per figure image
    std::vector<torch::Tensor> figure_variance; ///< (H, W) per figure image
};

std::pair<std::string, std::string> name_and_file(const std::string& spec)
{
    const auto eq = spec.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
        throw CLI::ValidationError("--model", "'" + spec + "' is not NAME=FILE (for example PDT=runs/pdt/best.pt)");
    return {spec.substr(0, eq), spec.substr(eq + 1)};
}

model_result run_model(const diversity_run& run, const std::string& spec, const data::dataset& d, torch::Device device,
                       std::vector<data::sample>* figure_samples)
{
    model_result r;
    std::tie(r.name, r.file) = name_and_file(spec);
    if (!std::filesystem::is_regular_file(r.file))
        throw argument_error("argument '--model': '" + r.file + "' (model " + r.name + ") is not a file");
    auto [config, model] = vn::load_vita_model(r.file);
    r.tokens = config.model.semantic_tokens();
    if (r.tokens < 2)
        throw argument_error("argument '--model': " + r.name + " (" + r.file + ") has " + std::to_string(r.tokens) +
                             " semantic token; the inter-token variance needs at least 2");
    model->to(device);
    model->eval();
    torch::NoGradGuard no_grad;
    const int s = static_cast<int>(config.model.image_size());
    auto load = evaluation_loader(d, s, run.batch, run.workers);
    load.start_epoch(0);
    metrics::boundary_band band({run.band});
    std::vector<double> token_sum(static_cast<std::size_t>(r.tokens), 0.0);
    double labelled = 0;
    progress_bar bar("diversity " + r.name, d.size());
    while (auto batch = load.next()) {
        const auto b = nn::training::to_batch(*batch, s, device);
        const auto out = model->forward(b.image);
        const auto p = torch::sigmoid(vn::upsample_logits(out.semantic_logits.to(torch::kFloat32), s, s)).to(torch::kCPU);
        const auto moments = uncertainty::moments_of_probabilities(p);  // over the token axis of (B, K, H, W)
        const auto label = b.targets.label.to(torch::kCPU);
        band.add(moments.variance, label);
        const auto mask = (label != 255).to(torch::kFloat64).unsqueeze(1);  // (B, 1, H, W)
        const auto sums = (p.to(torch::kFloat64) * mask).sum({0, 2, 3});
        for (std::int64_t k = 0; k < r.tokens; ++k)
            token_sum[static_cast<std::size_t>(k)] += sums[k].item<double>();
        labelled += mask.sum().item<double>();
        for (std::int64_t i = 0; i < p.size(0) && r.figure_tokens.size() < run.images; ++i) {
            r.figure_tokens.push_back(p[i].contiguous());
            r.figure_variance.push_back(moments.variance[i].contiguous());
            if (figure_samples && figure_samples->size() < run.images)
                figure_samples->push_back((*batch)[static_cast<std::size_t>(i)]);
        }
        bar.advance(batch->size());
    }
    r.variance = band.means();
    for (double v : token_sum)
        r.token_mean.push_back(labelled > 0 ? v / labelled : 0.0);
    return r;
}

void diversity(const diversity_run& run)
{
    if (run.models.size() < 2)
        throw CLI::ValidationError("--model", "give at least two models to compare (NAME=FILE each)");
    if (run.threads > 0)
        at::set_num_threads(run.threads);
    const auto device = parse_device(run.device);
    std::string split = run.split;
    if (split.empty()) {
        const auto splits = test_splits(run.data);
        if (splits.empty())
            throw argument_error("argument '--data': '" + run.data.root.string() + "' has no test split (name one with --split)");
        split = splits.front();
    }
    const auto d = open_split(run.data, split, true);
    if (d->size() == 0)
        throw argument_error("argument '--split': split '" + split + "' of '" + run.data.root.string() + "' is empty");
    const std::filesystem::path out(run.out);
    std::filesystem::create_directories(out);

    std::vector<data::sample> samples;
    std::vector<model_result> results;
    for (const auto& spec : run.models)
        results.push_back(run_model(run, spec, *d, device, samples.empty() ? &samples : nullptr));
    if (std::any_of(results.begin(), results.end(), [&](const auto& r) { return r.figure_tokens.size() != samples.size(); }))
        throw argument_error("argument '--model': the models do not share one input size");

    // One colour scale for every variance tile of the figure (the largest value shown), so that a
    // near-zero variance looks near zero next to a large one (the point of the paper's Fig. 4).
    double variance_max = 1e-12;
    for (const auto& r : results)
        for (const auto& v : r.figure_variance)
            variance_max = std::max(variance_max, v.max().item<double>());
    for (std::size_t i = 0; i < samples.size(); ++i) {
        std::vector<::cv::Mat> rows;
        for (const auto& r : results) {
            std::vector<cv::captioned> tiles = {{r.name + ": image", image_tile(samples[i].image)},
                                                {"GT", label_tile(samples[i].label)}};
            for (std::int64_t k = 0; k < r.tokens; ++k)
                tiles.push_back({r.name + ": token " + std::to_string(k + 1), colour(r.figure_tokens[i][k])});
            char caption[64];
            std::snprintf(caption, sizeof caption, "p_var (0..%.3g)", variance_max);
            tiles.push_back({caption, colour(r.figure_variance[i], 0.0, variance_max)});
            const auto row = cv::compose_panel(tiles, 192);
            rows.push_back(::cv::Mat(static_cast<int>(row.extent.rows), static_cast<int>(row.extent.cols), CV_8UC3,
                                     const_cast<std::uint8_t*>(row.values.data()))
                               .clone());
        }
        int width = 0;
        for (const auto& m : rows)
            width = std::max(width, m.cols);
        for (auto& m : rows)  // models with fewer tokens give shorter rows
            if (m.cols < width)
                ::cv::copyMakeBorder(m, m, 0, 0, 0, width - m.cols, ::cv::BORDER_CONSTANT);
        ::cv::Mat figure;
        ::cv::vconcat(rows, figure);
        cv::raster<std::uint8_t> r;
        r.extent = {figure.rows, figure.cols, 3};
        r.values.assign(figure.data, figure.data + figure.total() * 3);
        auto name = samples[i].id;  // "split/stem"
        std::replace(name.begin(), name.end(), '/', '_');
        cv::write_image((out / ("diversity_" + name + ".png")).string(), r);
    }

    json report{{"vita_version", version_string}, {"data", run.data.root.string()}, {"split", split},
                {"band_width", run.band}, {"images", d->size()}, {"models", json::array()}};
    std::ofstream md(out / "diversity.md");
    md << "# Inter-token variance by training strategy (split " << split << ", " << d->size() << " images)\n\n"
       << "Band: labelled pixels within " << run.band << " px (Chebyshev) of a label boundary.\n\n"
       << "| model | tokens | mean σ(M_k) per token | p_var in band | p_var elsewhere | band / elsewhere |\n"
       << "|---|---:|---|---:|---:|---:|\n";
    std::printf("%-10s %6s  %-26s %12s %12s %10s\n", "model", "tokens", "mean sigma(M_k)", "p_var band", "p_var else",
                "ratio");
    for (const auto& r : results) {
        std::string means;
        for (double m : r.token_mean) {
            char b[16];
            std::snprintf(b, sizeof b, "%s%.3f", means.empty() ? "" : " / ", m);
            means += b;
        }
        const auto ratio = r.variance.ratio();
        char ratio_text[32] = "n/a";
        if (ratio)
            std::snprintf(ratio_text, sizeof ratio_text, "%.2f", *ratio);
        std::printf("%-10s %6lld  %-26s %12.3e %12.3e %10s\n", r.name.c_str(), static_cast<long long>(r.tokens),
                    means.c_str(), r.variance.band, r.variance.elsewhere, ratio_text);
        md << "| " << r.name << " | " << r.tokens << " | " << means << " | " << r.variance.band << " | "
           << r.variance.elsewhere << " | " << ratio_text << " |\n";
        report["models"].push_back({{"name", r.name},
                                    {"file", r.file},
                                    {"tokens", r.tokens},
                                    {"token_mean", r.token_mean},
                                    {"variance_band", r.variance.band},
                                    {"variance_elsewhere", r.variance.elsewhere},
                                    {"band_pixels", r.variance.band_pixels},
                                    {"elsewhere_pixels", r.variance.elsewhere_pixels},
                                    {"ratio", ratio ? json(*ratio) : json(nullptr)}});
    }
    std::ofstream(out / "diversity.json") << report.dump(2) << '\n';
    std::printf("vita diversity: %s (diversity.json, diversity.md, %zu figure(s))\n", out.string().c_str(), samples.size());
}

void add_diversity(CLI::App& parent)
{
    auto run = std::make_shared<diversity_run>();
    auto* cmd = parent.add_subcommand("diversity", command_description("diversity"));
    cmd->add_option("--model", run->models, "NAME=FILE, once per model (at least two; each with >= 2 semantic tokens)")
        ->required();
    cmd->add_option("--data", run->data.root, "the data folder (vita synth layout, or <split>/images,labels[,depth])")
        ->required();
    cmd->add_option("--split", run->split, "the split (default: the first test split)");
    cmd->add_option("--out", run->out, "the output folder")->capture_default_str();
    cmd->add_option("--label-encoding", run->data.label_encoding,
                    "plain folders: label PNG values: binary_0_1, binary_0_255 or a class-map JSON file")
        ->capture_default_str();
    cmd->add_option("--images", run->images, "figure rows: the first N images of the split")->capture_default_str()
        ->check(vita::app::at_least(0));
    cmd->add_option("--band", run->band, "half-width of the boundary band in pixels, at the model's input size")
        ->capture_default_str()
        ->check(vita::app::at_least(0));
    cmd->add_option("--batch", run->batch, "images per forward pass")->capture_default_str()
        ->check(vita::app::greater_than(0));
    cmd->add_option("--device", run->device, "cpu, cuda or cuda:<i>")->capture_default_str();
    cmd->add_option("--threads", run->threads, "intra-op threads (0: LibTorch's default)")
        ->check(vita::app::at_least(0));
    cmd->add_option("--workers", run->workers, "data loader threads")->capture_default_str()
        ->check(vita::app::greater_than(0));
    cmd->callback([run] { diversity(*run); });
}

}  // namespace

static const registrar registered_diversity{"diversity", &add_diversity};

}  // namespace vita::app
