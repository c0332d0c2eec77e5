// vita sam2: the single-image SAM2 from the command line, on the official checkpoints.
//   vita sam2 encode  --checkpoint F [--config C] --image I --out DIR [--size S]
//   vita sam2 predict --checkpoint F [--config C] --image I --point x,y[,label] ... [--box x0,y0,x1,y1] --out DIR
// `encode` writes the image features and position encodings as .npy, `predict` the masks (PNG),
// their low-resolution logits (.npy) and the scores (JSON), for comparison with the Python
// reference (SAM2ImagePredictor) and for use from scripts.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <torch/torch.h>

#include <vita/core/error.hpp>
#include <vita/io/npy.hpp>
#include <vita/nn/checkpoint/load.hpp>
#include <vita/nn/checkpoint/sam2_video_only.hpp>
#include <vita/nn/checkpoint/state_dict.hpp>
#include <vita/nn/sam2/config.hpp>
#include <vita/nn/sam2/sam2_image_model.hpp>
#include <vita/nn/sam2/transforms.hpp>
#include <vita/nn/sam2/transforms_opencv.hpp>

#include "commands.hpp"
#include "numeric_option.hpp"
#include "registry.hpp"
#include "sam2_config.hpp"

namespace vita::app {
namespace {

/// The options every `vita sam2` subcommand takes.
struct sam2_run
{
    std::string checkpoint;
    std::string config;
    std::string image;
    std::string out;
    std::int64_t size = 1024;
    bool size_given = false;
    int threads = 0;
};

void add_common_options(CLI::App& cmd, sam2_run& run)
{
    cmd.add_option("--checkpoint", run.checkpoint,
                   "SAM2 checkpoint: an official sam2_hiera_*.pt / sam2.1_hiera_*.pt or a file saved by vita")
        ->required()
        ->check(CLI::ExistingFile);
    cmd.add_option("--config", run.config,
                   "model: tiny, small, base+ or large (SAM2.1; prefix sam2- or sam2.1- to choose, e.g. "
                   "sam2-base+), or an official SAM2 YAML config such as sam2.1_hiera_b+.yaml; default: the "
                   "official size recognised from the checkpoint's shapes");
    cmd.add_option("--image", run.image, "input image (any format OpenCV reads; colour or grey)")
        ->required()
        ->check(CLI::ExistingFile);
    cmd.add_option("--out", run.out, "output folder, created if needed")->required();
    cmd.add_option_function<std::int64_t>(
           "--size",
           [&run](std::int64_t s) {
               run.size = s;
               run.size_given = true;
           },
           "network input side S, a multiple of 32 (default: 1024, or the image_size of a YAML config)")
        ->check(vita::app::greater_than(0));
    cmd.add_option("--threads", run.threads, "CPU threads for LibTorch; 0 keeps LibTorch's default")
        ->capture_default_str()
        ->check(vita::app::at_least(0));
}

/// The model options of `run` that need no checkpoint (a named size or a YAML config), checked
/// before the checkpoint is read so that a usage error costs no loading; std::nullopt when the
/// size is to be recognised from the checkpoint (see sam2_config.hpp).
std::optional<nn::sam2::Sam2ImageModelOptions> options_from_arguments(const sam2_run& run)
{
    const auto size = run.size_given ? std::optional<std::int64_t>(run.size) : std::nullopt;
    if (run.config.empty())
        return std::nullopt;
    if (auto named = sam2_named_options(run.config, size.value_or(1024)))
        return named;
    if (std::filesystem::is_regular_file(run.config)) {
#ifdef VITA_APP_WITH_YAML
        return sam2_options_from_yaml(run.config, size);
#else
        throw CLI::ValidationError("--config", "'" + run.config +
                                                   "': this vita was built without yaml-cpp; name a size instead");
#endif
    }
    throw CLI::ValidationError("--config", "'" + run.config +
                                               "' is neither a model size (tiny, small, base+, large, optionally "
                                               "prefixed by sam2- or sam2.1-) nor an existing YAML file");
}

/// Builds the model of `run` and loads its checkpoint strictly, leaving out the video-only tensors.
nn::sam2::Sam2ImageModel load_sam2(const sam2_run& run)
{
    auto options = options_from_arguments(run);
    if (run.threads > 0)
        torch::set_num_threads(run.threads);
    const auto tensors = nn::checkpoint::load_checkpoint(run.checkpoint);
    nn::sam2::Sam2ImageModel model(options ? *options
                                           : sam2_options_from_checkpoint(tensors, run.checkpoint,
                                                                          run.size_given ? run.size : 1024));
    nn::checkpoint::load_state_dict(*model, tensors, {/*strict=*/true, nn::checkpoint::sam2_video_only{}},
                                    "checkpoint '" + run.checkpoint + "'");
    model->eval();
    return model;
}

::cv::Mat read_color_image(const std::string& path)
{
    ::cv::Mat image = ::cv::imread(path, ::cv::IMREAD_COLOR);  // BGR, grey images expanded
    if (image.empty())
        throw io_error("cannot read image '" + path + "'");
    return image;
}

std::filesystem::path output_folder(const std::string& out)
{
    std::filesystem::create_directories(out);
    return out;
}

/// Writes `t` as float32 .npy (C order) to `path`.
void write_tensor(const std::filesystem::path& path, const torch::Tensor& t)
{
    const auto c = t.detach().to(torch::kCPU, torch::kFloat32).contiguous();
    io::write_npy(path.string(), c.data_ptr<float>(), c.sizes().vec());
}

void encode(const sam2_run& run)
{
    auto model = load_sam2(run);
    const auto image = read_color_image(run.image);
    const auto dir = output_folder(run.out);
    c10::InferenceMode inference;
    const auto f = model->encode_image(nn::sam2::preprocess_image(image, model->options.image_size()));
    std::vector<std::string> written;
    const auto put = [&](const std::string& name, const torch::Tensor& t) {
        write_tensor(dir / (name + ".npy"), t);
        written.push_back(name + ".npy");
    };
    for (std::size_t i = 0; i < f.backbone_fpn.size(); ++i) {
        put("backbone_fpn_" + std::to_string(i), f.backbone_fpn[i]);
        put("vision_pos_enc_" + std::to_string(i), f.vision_pos_enc[i]);
    }
    for (std::size_t i = 0; i < f.high_res_feats.size(); ++i)
        put("high_res_feats_" + std::to_string(i), f.high_res_feats[i]);
    put("image_embed", f.image_embed);
    std::printf("vita sam2 encode: wrote %zu arrays to %s:", written.size(), dir.string().c_str());
    for (const auto& w : written)
        std::printf(" %s", w.c_str());
    std::printf("\n");
}

/// The comma-separated numbers of option value `text`, between `least` and `most` of them; a
/// usage error (CLI::ValidationError) otherwise.
std::vector<double> parse_numbers(const std::string& text, const char* option, std::size_t least, std::size_t most)
{
    std::vector<double> v;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ',')) {
        std::size_t used = 0;
        double x = 0;
        try {
            x = std::stod(item, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used == 0 || used != item.size())
            throw CLI::ValidationError(option, "'" + text + "' has the non-number '" + item + "'");
        v.push_back(x);
    }
    if (v.size() < least || v.size() > most)
        throw CLI::ValidationError(option, "'" + text + "' has " + std::to_string(v.size()) + " numbers, expected " +
                                               (least == most ? std::to_string(least)
                                                              : std::to_string(least) + " or " + std::to_string(most)));
    return v;
}

struct predict_prompts
{
    std::vector<std::string> points;
    std::string box;
    bool single_mask = false;
};

void predict(const sam2_run& run, const predict_prompts& prompts)
{
    if (prompts.points.empty() && prompts.box.empty())
        throw CLI::RequiredError("--point or --box");
    const auto image = read_color_image(run.image);
    const nn::sam2::size_hw orig{image.rows, image.cols};
    std::vector<float> coords;
    std::vector<std::int64_t> labels;
    for (const auto& p : prompts.points) {
        const auto v = parse_numbers(p, "--point", 2, 3);
        const auto label = v.size() == 3 ? v[2] : 1.0;
        if (label != 0.0 && label != 1.0)
            throw CLI::ValidationError("--point", "'" + p + "': the label must be 1 (object) or 0 (background)");
        // SAM2 normalises a click by the image's width and height: it must lie on the image
        if (!(v[0] >= 0 && v[0] <= orig.second && v[1] >= 0 && v[1] <= orig.first))
            throw CLI::ValidationError("--point", "'" + p + "' lies outside the " + std::to_string(orig.second) + "x" +
                                                      std::to_string(orig.first) + " image '" + run.image +
                                                      "'; expected 0 <= x <= " + std::to_string(orig.second) +
                                                      " and 0 <= y <= " + std::to_string(orig.first));
        coords.insert(coords.end(), {static_cast<float>(v[0]), static_cast<float>(v[1])});
        labels.push_back(static_cast<std::int64_t>(label));
    }

    const auto box_corners = prompts.box.empty() ? std::vector<double>{} : parse_numbers(prompts.box, "--box", 4, 4);

    auto model = load_sam2(run);
    const auto s = model->options.image_size();
    const auto dir = output_folder(run.out);
    c10::InferenceMode inference;
    nn::sam2::Prompts p;
    if (!coords.empty()) {
        const auto n = static_cast<std::int64_t>(labels.size());
        p.point_coords = nn::sam2::transform_coords(torch::tensor(coords).view({1, n, 2}), orig, s);
        p.point_labels = torch::tensor(labels).view({1, n});
    }
    if (!box_corners.empty()) {
        const auto box = torch::tensor(std::vector<float>(box_corners.begin(), box_corners.end())).view({1, 4});
        p.boxes = nn::sam2::transform_boxes(box, orig, s);
    }
    const auto features = model->encode_image(nn::sam2::preprocess_image(image, s));
    const auto pred = model->predict(features, p, /*multimask_output=*/!prompts.single_mask);
    const auto masks = nn::sam2::postprocess_masks(pred.low_res_masks, orig)[0].gt(0).to(torch::kUInt8).mul(255);
    write_tensor(dir / "low_res_logits.npy", pred.low_res_masks);

    nlohmann::json report;
    report["image"] = run.image;
    report["checkpoint"] = run.checkpoint;
    report["image_size"] = s;
    report["height"] = orig.first;
    report["width"] = orig.second;
    report["multimask_output"] = !prompts.single_mask;
    report["object_score_logit"] = pred.object_score_logits[0][0].item<double>();
    report["masks"] = nlohmann::json::array();
    for (std::int64_t m = 0; m < masks.size(0); ++m) {
        const auto name = "mask_" + std::to_string(m) + ".png";
        const auto mask = masks[m].contiguous();
        const ::cv::Mat png(static_cast<int>(orig.first), static_cast<int>(orig.second), CV_8UC1, mask.data_ptr());
        if (!::cv::imwrite((dir / name).string(), png))
            throw io_error("cannot write mask '" + (dir / name).string() + "'");
        report["masks"].push_back({{"file", name},
                                   {"iou_prediction", pred.iou_predictions[0][m].item<double>()},
                                   {"area", mask.gt(0).sum().item<std::int64_t>()}});
    }
    std::ofstream((dir / "scores.json").string()) << report.dump(2) << "\n";
    std::printf("vita sam2 predict: %lld masks in %s\n", static_cast<long long>(masks.size(0)), dir.string().c_str());
    for (const auto& m : report["masks"])
        std::printf("  %s  iou %.4f  area %lld\n", m["file"].get<std::string>().c_str(),
                    m["iou_prediction"].get<double>(), static_cast<long long>(m["area"].get<std::int64_t>()));
}

void add_sam2(CLI::App& parent)
{
    auto* cmd = parent.add_subcommand("sam2", command_description("sam2"));
    cmd->require_subcommand(1);

    auto run_encode = std::make_shared<sam2_run>();
    auto* enc = cmd->add_subcommand(
        "encode", "write the image features of each FPN level, their position encodings, the projected "
                  "high-resolution features and the image embedding as float32 .npy");
    add_common_options(*enc, *run_encode);
    enc->callback([run_encode] { encode(*run_encode); });

    auto run_predict = std::make_shared<sam2_run>();
    auto prompts = std::make_shared<predict_prompts>();
    auto* pre = cmd->add_subcommand(
        "predict", "segment the object at the prompts: masks (PNG, 255 = object) at the image size, "
                   "low_res_logits.npy and scores.json (predicted IoU, area, object score)");
    add_common_options(*pre, *run_predict);
    pre->add_option("--point", prompts->points,
                    "a click x,y[,label] in image pixels; label 1 = object (default), 0 = background; repeatable");
    pre->add_option("--box", prompts->box, "a box x0,y0,x1,y1 in image pixels");
    pre->add_flag("--single-mask", prompts->single_mask,
                  "one mask instead of three (SAM2's multimask_output=False; default: three masks)");
    pre->callback([run_predict, prompts] { predict(*run_predict, *prompts); });
}

}  // namespace

static const registrar registered_sam2{"sam2", &add_sam2};

}  // namespace vita::app
