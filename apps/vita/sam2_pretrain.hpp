#pragma once
// `vita sam2 pretrain`'s data and reports: the on-the-fly stream of synthetic scenes and their
// segments (every biome, times of day and fog, no traversability label), the held-out prompted
// evaluation per biome, and the contact sheet of prompted masks.
#include <algorithm>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <ATen/CPUGeneratorImpl.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <torch/torch.h>

#include <vita/cv/image_io.hpp>
#include <vita/cv/panel.hpp>
#include <vita/nn/pretrain/evaluate.hpp>
#include <vita/nn/pretrain/pretrainer.hpp>
#include <vita/nn/sam2/sam2_image_model.hpp>
#include <vita/nn/sam2/transforms.hpp>
#include <vita/synth/biome.hpp>
#include <vita/synth/render.hpp>
#include <vita/synth/scene.hpp>
#include <vita/synth/segments.hpp>

namespace vita::app {

/// One rendered scene with its segments, ready for the model.
struct segmented_scene
{
    synth::biome biome;
    torch::Tensor rgb;    ///< (S, S, 3) uint8
    torch::Tensor image;  ///< (1, 3, S, S), preprocessed
    torch::Tensor masks;  ///< (K, S, S) bool, every segment of the scene
};

/// The synthetic world's scenes for pretraining and its held-out evaluation: scene i of a stream
/// has the seed `stream · φ·2⁶⁴ + i` and biome i mod 4 (forest, dry grassland, snow, park), with
/// the world's random times of day and fog (`appearance_options`' defaults: 15 % fog, 15 % dusk
/// light, sun elevations 18–60°). Training reads stream `seed`; the evaluation stream `seed + 1`
/// shares no scene with it, nor with `vita synth --seed` datasets (whose scene seeds come from
/// their own forks).
class scene_stream
{
public:
    scene_stream(std::uint64_t stream, std::int64_t image_size, synth::segment_options segments = {})
        : stream_(stream), size_(image_size), segments_(segments)
    {
    }

    segmented_scene scene(std::uint64_t index) const
    {
        synth::scene_options o;
        o.width = o.height = static_cast<int>(size_);
        o.biome = synth::all_biomes[index % synth::all_biomes.size()];
        const auto s = synth::generate_scene(stream_ * 0x9E3779B97F4A7C15ull + index, o);
        const auto f = synth::render(s);
        const auto seg = synth::segments_of(f, segments_);
        segmented_scene out;
        out.biome = o.biome;
        out.rgb = torch::from_blob(const_cast<std::uint8_t*>(f.rgb.data()), {size_, size_, 3}, torch::kUInt8).clone();
        out.image = nn::sam2::preprocess_image(out.rgb, size_);
        const auto labels = torch::from_blob(const_cast<std::int32_t*>(seg.label.data()), {size_, size_}, torch::kInt32);
        const auto k = static_cast<std::int64_t>(seg.count());
        out.masks = labels.unsqueeze(0).eq(torch::arange(k, torch::kInt32).view({k, 1, 1}));
        return out;
    }

private:
    std::uint64_t stream_;
    std::int64_t size_;
    synth::segment_options segments_;
};

/// The batch of optimiser step `step`: scenes step·B … step·B + B − 1 of the stream, and of each at
/// most `masks_per_image` of its segments drawn without replacement (SAM trains "up to 64 randomly
/// sampled masks per GPU"); a scene without segments contributes its image only.
inline nn::pretrain::PretrainBatch pretrain_batch(const scene_stream& stream, std::int64_t step, std::int64_t images,
                                                  std::int64_t masks_per_image, std::uint64_t seed)
{
    auto gen = at::detail::createCPUGenerator(seed * 0xD1B54A32D192ED03ull + static_cast<std::uint64_t>(step));
    std::vector<torch::Tensor> xs, masks, owner;
    for (std::int64_t b = 0; b < images; ++b) {
        const auto s = stream.scene(static_cast<std::uint64_t>(step * images + b));
        xs.push_back(s.image);
        const auto k = s.masks.size(0);
        if (k == 0)
            continue;
        const auto pick = torch::randperm(k, gen, torch::TensorOptions().dtype(torch::kInt64)).slice(0, 0, masks_per_image);
        masks.push_back(s.masks.index_select(0, pick));
        owner.push_back(torch::full({pick.size(0)}, b, torch::kInt64));
    }
    check_arg(!masks.empty(), "scenes", "of step " + std::to_string(step) + " have no segment to train on");
    return {torch::cat(xs), torch::cat(masks).to(torch::kFloat32), torch::cat(owner)};
}

/// Mean IoU per protocol over the held-out scenes of each biome, and over all.
struct prompted_scores
{
    struct row
    {
        std::string biome;
        double point = 0, point_oracle = 0, box = 0, corrected = 0;
        std::int64_t masks = 0;
    };
    std::vector<row> rows;  ///< one per biome, then "all"
};

/// Evaluates `model` on `per_biome` held-out scenes of each biome (the evaluation stream), every
/// segment of each, with the clicks of a fixed generator (`seed`): the same benchmark for every
/// model and step.
inline prompted_scores evaluate_prompts(nn::sam2::Sam2ImageModelImpl& model, const scene_stream& held_out,
                                        std::int64_t per_biome, std::uint64_t seed)
{
    const auto n_biomes = static_cast<std::int64_t>(synth::all_biomes.size());
    std::vector<prompted_scores::row> sums(static_cast<std::size_t>(n_biomes + 1));
    for (std::int64_t i = 0; i < per_biome * n_biomes; ++i) {
        const auto s = held_out.scene(static_cast<std::uint64_t>(i));
        if (s.masks.size(0) == 0)
            continue;
        auto gen = at::detail::createCPUGenerator(seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(i));
        const auto r = nn::pretrain::prompted_iou(model, s.image, s.masks, gen);
        for (auto* row : {&sums[static_cast<std::size_t>(i % n_biomes)], &sums.back()}) {
            row->point += r.point.sum().item<double>();
            row->point_oracle += r.point_oracle.sum().item<double>();
            row->box += r.box.sum().item<double>();
            row->corrected += r.corrected.sum().item<double>();
            row->masks += r.point.size(0);
        }
    }
    prompted_scores out;
    for (std::int64_t b = 0; b <= n_biomes; ++b) {
        auto row = sums[static_cast<std::size_t>(b)];
        row.biome = b < n_biomes ? std::string(synth::name_of(synth::all_biomes[static_cast<std::size_t>(b)])) : "all";
        const double n = std::max<std::int64_t>(row.masks, 1);
        row.point *= 100 / n;
        row.point_oracle *= 100 / n;
        row.box *= 100 / n;
        row.corrected *= 100 / n;
        out.rows.push_back(row);
    }
    return out;
}

inline nlohmann::json to_json(const prompted_scores& s)
{
    auto j = nlohmann::json::array();
    for (const auto& r : s.rows)
        j.push_back({{"biome", r.biome},
                     {"masks", r.masks},
                     {"point", r.point},
                     {"point_oracle", r.point_oracle},
                     {"box", r.box},
                     {"point_plus_2_corrections", r.corrected}});
    return j;
}

/// The Markdown table of evaluations `rows` (label, scores), e.g. the untrained and the trained model.
inline std::string scores_table(const std::vector<std::pair<std::string, prompted_scores>>& models)
{
    std::string t = "| model | biome | masks | 1 point | 1 point (oracle) | box | 3 points |\n|---|---|---:|---:|---:|---:|---:|\n";
    char buf[256];
    for (const auto& [label, s] : models)
        for (const auto& r : s.rows) {
            std::snprintf(buf, sizeof buf, "| %s | %s | %lld | %.1f | %.1f | %.1f | %.1f |\n", label.c_str(), r.biome.c_str(),
                          static_cast<long long>(r.masks), r.point, r.point_oracle, r.box, r.corrected);
            t += buf;
        }
    return t;
}

/// A copy of the continuous 8-bit BGR image `m` as a raster.
inline cv::raster<std::uint8_t> raster_of(const ::cv::Mat& m)
{
    cv::raster<std::uint8_t> r;
    r.extent = {m.rows, m.cols, 3};
    r.values.assign(m.data, m.data + m.total() * 3);
    return r;
}

/// A contact sheet: for the first held-out scene of each biome, the image and, for up to
/// `per_scene` of its largest segments, the mask predicted from one click (green, the click a
/// white dot) next to the ground truth (outlined in red), captioned with the IoU.
inline cv::raster<std::uint8_t> prompted_contact_sheet(nn::sam2::Sam2ImageModelImpl& model, const scene_stream& held_out,
                                                       std::int64_t per_scene, std::uint64_t seed)
{
    torch::NoGradGuard no_grad;
    const bool was_training = model.is_training();
    model.eval();
    std::vector<::cv::Mat> rows;
    for (std::size_t b = 0; b < synth::all_biomes.size(); ++b) {
        const auto s = held_out.scene(b);
        const auto k = std::min<std::int64_t>(per_scene, s.masks.size(0));
        const auto order = s.masks.flatten(1).sum(1).argsort(0, /*descending=*/true).slice(0, 0, k);
        const auto masks = s.masks.index_select(0, order);
        auto gen = at::detail::createCPUGenerator(seed + b);
        const auto size = model.options.image_size();
        const auto xy = nn::pretrain::sample_points_in(masks, gen);
        nn::pretrain::PromptState click;
        click.add_click(xy.unsqueeze(1) * static_cast<float>(size) / static_cast<float>(masks.size(2)),
                        torch::ones({k, 1}, torch::kInt64));
        const auto owner = torch::zeros({k}, torch::kInt64);
        const auto pred = nn::pretrain::predict_and_select(
            model, nn::pretrain::features_per_mask(model.encode_image(s.image), owner), click, masks.size(1), masks.size(2));
        const auto iou = nn::pretrain::mask_iou(pred.mask, masks);
        std::vector<cv::captioned> tiles;
        ::cv::Mat rgb(static_cast<int>(size), static_cast<int>(size), CV_8UC3, s.rgb.data_ptr());
        ::cv::Mat bgr;
        ::cv::cvtColor(rgb, bgr, ::cv::COLOR_RGB2BGR);
        tiles.push_back({std::string(synth::name_of(s.biome)), raster_of(bgr)});
        for (std::int64_t i = 0; i < k; ++i) {
            ::cv::Mat tile = bgr.clone();
            const auto p = pred.mask[i].to(torch::kUInt8).mul(255).contiguous();
            const auto t = masks[i].to(torch::kUInt8).mul(255).contiguous();
            const ::cv::Mat pm(tile.rows, tile.cols, CV_8UC1, p.data_ptr()), tm(tile.rows, tile.cols, CV_8UC1, t.data_ptr());
            ::cv::Mat green(tile.size(), CV_8UC3, ::cv::Scalar(0, 200, 0));
            ::cv::Mat blended;
            ::cv::addWeighted(tile, 0.45, green, 0.55, 0, blended);
            blended.copyTo(tile, pm);
            std::vector<std::vector<::cv::Point>> contours;
            ::cv::findContours(tm.clone(), contours, ::cv::RETR_EXTERNAL, ::cv::CHAIN_APPROX_NONE);
            ::cv::drawContours(tile, contours, -1, ::cv::Scalar(0, 0, 255), 1);
            ::cv::circle(tile, {static_cast<int>(xy[i][0].item<float>()), static_cast<int>(xy[i][1].item<float>())}, 2,
                         ::cv::Scalar(255, 255, 255), ::cv::FILLED);
            char caption[32];
            std::snprintf(caption, sizeof caption, "IoU %.2f", iou[i].item<double>());
            tiles.push_back({caption, raster_of(tile)});
        }
        const auto panel = cv::compose_panel(tiles, 192);
        rows.push_back(::cv::Mat(static_cast<int>(panel.extent.rows), static_cast<int>(panel.extent.cols), CV_8UC3,
                                 const_cast<std::uint8_t*>(panel.values.data()))
                           .clone());
    }
    model.train(was_training);
    int width = 0, height = 0;
    for (const auto& r : rows) {
        width = std::max(width, r.cols);
        height += r.rows;
    }
    ::cv::Mat sheet(height, width, CV_8UC3, ::cv::Scalar(0, 0, 0));
    int y = 0;
    for (const auto& r : rows) {
        r.copyTo(sheet(::cv::Rect(0, y, r.cols, r.rows)));
        y += r.rows;
    }
    return raster_of(sheet);
}

}  // namespace vita::app
