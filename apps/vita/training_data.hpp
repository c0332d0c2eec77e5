#pragma once
// The data side of `vita train` and `vita eval`: a `--data` folder opened as vita::data datasets
// (the `vita synth` layout, or a plain folder per split), the pseudo-label cache of the geometric
// branch, the `augment.*` configuration keys, and the evaluation of a model over a dataset.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>
#include <torch/torch.h>

#include <vita/core/error.hpp>
#include <vita/data/augment.hpp>
#include <vita/data/dataset.hpp>
#include <vita/data/folder.hpp>
#include <vita/data/label_encoding.hpp>
#include <vita/data/loader.hpp>
#include <vita/data/pseudo_label_cache.hpp>
#include <vita/data/synth_split.hpp>
#include <vita/metrics/domain_evaluation.hpp>
#include <vita/nn/training/samples_opencv.hpp>
#include <vita/nn/vita_model/config.hpp>
#include <vita/nn/vita_model/inference.hpp>
#include <vita/nn/vita_model/vita_model.hpp>

#include "config_file.hpp"
#include "progress.hpp"

namespace vita::app {

/// The `--device` value as a torch device; a usage error for a malformed name, a vita error for
/// CUDA where this LibTorch has none.
inline torch::Device parse_device(const std::string& name)
{
    torch::Device d(torch::kCPU);
    try {
        d = torch::Device(name);
    } catch (const std::exception&) {
        throw CLI::ValidationError("--device", "'" + name + "' is not a device (cpu, cuda, cuda:0, …)");
    }
    if (d.is_cuda() && !torch::cuda::is_available())
        throw argument_error("argument '--device' is '" + name + "' but this LibTorch sees no CUDA device");
    return d;
}

/// Where the samples come from: `root` in the `vita synth` layout (it has a manifest.json) or
/// a plain folder with one sub-folder per split (images/, labels/, depth/).
struct data_source
{
    std::filesystem::path root;
    std::string label_encoding = "binary_0_255";  ///< plain folders: binary_0_1, binary_0_255 or a class-map file
    std::string depth_kind = "inverse_depth";  ///< plain folders: inverse_depth or depth

    bool is_synth() const { return std::filesystem::exists(root / "manifest.json"); }
};

/// The dataset of `split`; for `vita synth` data, `evaluation` picks the geometry-aware evaluation
/// labels (eval/) instead of the picked annotator's training labels (traversable/).
inline std::unique_ptr<data::dataset> open_split(const data_source& src, const std::string& split, bool evaluation)
{
    if (!std::filesystem::is_directory(src.root))
        throw argument_error("argument '--data' is '" + src.root.string() + "', which is not a folder");
    if (src.is_synth())
        return data::open_synth_split(src.root, split, evaluation ? data::synth_label::eval : data::synth_label::train);
    auto encoding = src.label_encoding == "binary_0_1"     ? data::label_encoding::binary_0_1()
                    : src.label_encoding == "binary_0_255" ? data::label_encoding::binary_0_255()
                                                    : data::label_encoding::class_map_file(src.label_encoding);
    const auto kind = src.depth_kind == "depth" ? geometry::depth_kind::depth : geometry::depth_kind::inverse_depth;
    return data::open_folder(src.root / split, data::folder_options{std::move(encoding), kind, split});
}

/// The splits to evaluate when none is named: every split but train and val.
inline std::vector<std::string> test_splits(const data_source& src)
{
    std::vector<std::string> out;
    if (src.is_synth()) {
        for (const auto& s : data::synth_splits(src.root))
            if (s != "train" && s != "val")
                out.push_back(s);
    } else {
        for (const auto& e : std::filesystem::directory_iterator(src.root))
            if (e.is_directory() && e.path().filename() != "train" && e.path().filename() != "val")
                out.push_back(e.path().filename().string());
        std::sort(out.begin(), out.end());
    }
    return out;
}

/// The `augment.*` keys onto SAM2's default augmentation at the model's input `size`.
inline data::augment_options augment_from_keys(const key_values& kv, int size, const std::string& source)
{
    data::augment_options o;
    o.size = size;
    for (const auto& [key, v] : kv) {
        if (key.rfind("augment.", 0) != 0)
            continue;
        const auto k = key.substr(8);
        double x = 0;
        std::size_t used = 0;
        try {
            x = std::stod(v, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used == 0 || used != v.size())
            throw argument_error(source + ": key '" + key + "' = '" + v + "' is not a number");
        if (k == "flip") o.flip = x;
        else if (k == "rotation_deg") o.rotation_deg = x;
        else if (k == "shear_deg") o.shear_deg = x;
        else if (k == "brightness") o.brightness = x;
        else if (k == "contrast") o.contrast = x;
        else if (k == "saturation") o.saturation = x;
        else if (k == "hue") o.hue = x;
        else if (k == "grayscale") o.grayscale = x;
        else
            throw argument_error(source + ": key '" + key + "' is not an augmentation key (flip, rotation_deg, "
                                 "shear_deg, brightness, contrast, saturation, hue, grayscale)");
    }
    return o;
}

/// A `data::progress_callback` (done, total) that advances `bar`.
inline data::progress_callback advance(progress_bar& bar)
{
    return [&bar](std::size_t done, std::size_t) {
        if (done > bar.done())
            bar.advance(done - bar.done());
    };
}

/// A label map (B, H, W) of {0, 1, 255} as a float tensor from the samples.
inline torch::Tensor labels_of(const std::vector<data::sample>& batch)
{
    std::vector<torch::Tensor> labels;
    for (const auto& s : batch)
        labels.push_back(nn::training::detail::mat_to_tensor(s.label, s.id + " label"));
    return torch::stack(labels);
}

/// The samples of `d` in order, in batches, resized to the model's input `size`; `image_transform`
/// (when set) replaces each image first, at the data's resolution (`vita eval --corruptions`).
/// Call `start_epoch` on the result.
inline data::loader evaluation_loader(const data::dataset& d, int size, std::size_t batch_size, unsigned workers,
                                      const std::function<::cv::Mat(const data::sample&)>& image_transform = {})
{
    data::loader_options lo;
    lo.batch_size = batch_size;
    lo.workers = workers;
    lo.shuffle = false;
    lo.drop_last = false;
    return data::loader(d, lo, [size, image_transform](const data::sample& x, std::uint64_t) {
        if (!image_transform)
            return data::resize_to(x, size);
        auto changed = x;
        changed.image = image_transform(x);
        return data::resize_to(changed, size);
    });
}

/// What one evaluated image looked like (for the qualitative panels).
struct evaluated_image
{
    data::sample sample;                  ///< at the model's input size
    nn::vita_model::VitaInference maps;   ///< (1, H, W) each, on the CPU
};

/// Evaluates `model` on every sample of `d` (resized to the model's input), accumulating T and P
/// against the labels; calls `keep` for the first `keep_first` images (qualitative panels).
/// With `subset` (dataset indices), only those samples are evaluated (a rank's share);
/// `image_transform` replaces each sample's image first (the corruptions of `vita eval --corruptions`).
inline metrics::domain_scores evaluate_dataset(nn::vita_model::VitaModel& model, const nn::vita_model::VitaConfig& config,
                                               const data::dataset& d, torch::Device device, std::size_t batch_size,
                                               unsigned workers, bool show_progress,
                                               std::size_t keep_first = 0,
                                               const std::function<void(evaluated_image)>& keep = {},
                                               const std::vector<std::size_t>* subset = nullptr,
                                               const std::function<::cv::Mat(const data::sample&)>& image_transform = {})
{
    torch::NoGradGuard no_grad;
    model->eval();
    const int s = static_cast<int>(config.model.image_size());
    auto load = evaluation_loader(d, s, batch_size, workers, image_transform);
    if (subset)
        load.start_epoch(*subset, 0);
    else
        load.start_epoch(0);
    metrics::domain_evaluation e;
    std::optional<progress_bar> bar;
    if (show_progress)
        bar.emplace("eval " + d.name(), subset ? subset->size() : d.size());
    std::size_t seen = 0;
    while (auto batch = load.next()) {
        const auto b = nn::training::to_batch(*batch, s, device);
        const auto out = model->forward(b.image);
        auto maps = nn::vita_model::infer(out, s, s, config.uncertainty, config.fusion, config.confidence_alpha);
        const auto label = b.targets.label.to(torch::kCPU);
        const auto t = maps.traversability.to(torch::kCPU), p = maps.probability.to(torch::kCPU);
        e.add(t, p, label);
        for (std::size_t i = 0; i < batch->size(); ++i, ++seen) {
            if (seen >= keep_first || !keep)
                continue;
            const auto k = static_cast<std::int64_t>(i);
            const auto one = [&](const torch::Tensor& m) {
                return m.defined() ? m.slice(0, k, k + 1).to(torch::kCPU).contiguous() : torch::Tensor{};
            };
            nn::vita_model::VitaInference mi{one(maps.probability), one(maps.uncertainty), one(maps.confidence),
                                            one(maps.r_slope),      one(maps.r_elev),      one(maps.traversability)};
            keep({(*batch)[i], std::move(mi)});
        }
        if (bar)
            bar->advance(batch->size());
    }
    return e.scores();
}

}  // namespace vita::app
