// vita sam2: the single-image SAM2 from the command line, on the official checkpoints.
//   vita sam2 encode  --checkpoint F [--config C] --image I --out DIR [--size S]
//   vita sam2 predict --checkpoint F [--config C] --image I --point x,y[,label] ... [--box x0,y0,x1,y1] --out DIR
//   vita sam2 pretrain --config C --out RUN [--steps N] ... [--resume]
// `encode` writes the image features and position encodings as .npy, `predict` the masks (PNG),
// their low-resolution logits (.npy) and the scores (JSON), for comparison with the Python
// reference (SAM2ImagePredictor) and for use from scripts; `pretrain` trains a SAM2 image model with
// SAM's interactive promptable-segmentation objective on the synthetic world and writes its
// checkpoint in the official format (docs/nn/sam2.md, "Pretraining").
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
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
#include <vita/nn/checkpoint/sam2_video_parts.hpp>
#include <vita/nn/checkpoint/save.hpp>
#include <vita/nn/checkpoint/state_dict.hpp>
#include <vita/nn/pretrain/pretrainer.hpp>
#include <vita/nn/sam2/config.hpp>
#include <vita/nn/sam2/sam2_image_model.hpp>
#include <vita/nn/sam2/transforms.hpp>
#include <vita/nn/sam2/transforms_opencv.hpp>
#include <vita/train/options.hpp>
#include <vita/version.hpp>

#include "commands.hpp"
#include "compute_threads.hpp"
#include "numeric_option.hpp"
#include "progress.hpp"
#include "registry.hpp"
#include "sam2_config.hpp"
#include "sam2_pretrain.hpp"
#include "training_log.hpp"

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


/// `vita sam2 pretrain`'s options (run.json keeps them for --resume).
struct pretrain_run
{
    std::string config;
    std::string out;
    bool resume = false;
    std::int64_t size = 0;  // 0: the config's (a YAML's image_size; 1024 for a named size)
    std::int64_t steps = 600;
    std::int64_t batch_size = 4;
    std::int64_t masks_per_image = 8;
    std::int64_t corrections = 8;
    std::int64_t mask_only = 2;
    double box_probability = 0.5;
    bool feed_back_mask = true;
    std::string iou_loss = "kl";
    std::int64_t loss_size = 0;
    double lr_encoder = 1e-3, lr_decoder = 1e-3;
    double weight_decay = 0.1;
    double grad_clip = 1.0;
    std::int64_t warmup = 20;
    double final_lr_ratio = 0.05;
    std::uint64_t seed = 0;
    std::int64_t eval_scenes = 8;
    std::int64_t log_every = 10;
    std::int64_t checkpoint_every = 100;
    int threads = 0;

    nlohmann::json to_json() const
    {
        return {{"config", config},           {"size", size},
                {"steps", steps},             {"batch_size", batch_size},
                {"masks_per_image", masks_per_image}, {"corrections", corrections},
                {"mask_only", mask_only},     {"box_probability", box_probability},
                {"feed_back_mask", feed_back_mask},
                {"iou_loss", iou_loss},       {"loss_size", loss_size},
                {"lr_encoder", lr_encoder},
                {"lr_decoder", lr_decoder},   {"weight_decay", weight_decay},
                {"grad_clip", grad_clip},     {"warmup", warmup},
                {"final_lr_ratio", final_lr_ratio}, {"seed", seed},
                {"eval_scenes", eval_scenes}, {"log_every", log_every},
                {"checkpoint_every", checkpoint_every}};
    }

    void from_json(const nlohmann::json& j)
    {
        const auto get = [&](const char* key, auto& v) {
            if (!j.contains(key))
                throw io_error(std::string("run.json has no '") + key + "' (not written by vita sam2 pretrain)");
            j.at(key).get_to(v);
        };
        get("config", config);
        get("size", size);
        get("steps", steps);
        get("batch_size", batch_size);
        get("masks_per_image", masks_per_image);
        get("corrections", corrections);
        get("mask_only", mask_only);
        get("box_probability", box_probability);
        get("feed_back_mask", feed_back_mask);
        get("iou_loss", iou_loss);
        get("loss_size", loss_size);
        get("lr_encoder", lr_encoder);
        get("lr_decoder", lr_decoder);
        get("weight_decay", weight_decay);
        get("grad_clip", grad_clip);
        get("warmup", warmup);
        get("final_lr_ratio", final_lr_ratio);
        get("seed", seed);
        get("eval_scenes", eval_scenes);
        get("log_every", log_every);
        get("checkpoint_every", checkpoint_every);
    }
};

/// The model options of a pretraining run: a named size at --size (1024 by default) or a YAML config.
nn::sam2::Sam2ImageModelOptions pretrain_model_options(const pretrain_run& run)
{
    sam2_run r;
    r.config = run.config;
    r.size = run.size > 0 ? run.size : 1024;
    r.size_given = run.size > 0;
    auto o = options_from_arguments(r);
    if (!o)
        throw CLI::RequiredError("--config");
    return *o;
}

void pretrain(pretrain_run run)
{
    const std::filesystem::path out(run.out);
    const auto last = out / "last.pt", log = out / "metrics.jsonl", run_json = out / "run.json";
    if (run.resume) {
        if (!std::filesystem::exists(last))
            throw argument_error("argument '--resume': '" + last.string() + "' does not exist (nothing to resume)");
        std::ifstream in(run_json);
        const auto j = nlohmann::json::parse(in, nullptr, false);
        if (j.is_discarded() || !j.contains("run"))
            throw io_error("'" + run_json.string() + "' is missing or not the run description that vita sam2 pretrain writes");
        const auto threads = run.threads;
        run.from_json(j["run"]);
        run.threads = threads;
    } else {
        if (run.config.empty())
            throw CLI::RequiredError("--config");
        if (std::filesystem::exists(last))
            throw argument_error("argument '--out': '" + out.string() + "' already holds a run (last.pt); pass --resume "
                                 "to continue it or choose another folder");
    }
    if (run.iou_loss != "l1" && run.iou_loss != "mse" && run.iou_loss != "kl")
        throw CLI::ValidationError("--iou-loss", "'" + run.iou_loss + "' is none of l1 (SAM2), mse (SAM), kl");
    if (!run.feed_back_mask && run.mask_only > 0)
        throw CLI::ValidationError("--mask-only", "must be 0 with --feed-back-mask false (it would repeat the previous prediction)");
    const auto model_options = pretrain_model_options(run);
    if (run.threads > 0)
        at::set_num_threads(run.threads);

    ::vita::train::train_options o;
    o.batch_size = run.batch_size;
    o.lr_encoder = run.lr_encoder;
    o.lr_decoder = run.lr_decoder;
    o.weight_decay = run.weight_decay;
    o.grad_clip = run.grad_clip;
    o.warmup_steps = run.warmup;
    o.final_lr_ratio = run.final_lr_ratio;
    o.seed = run.seed;
    o.log_every = run.log_every;
    o.checkpoint_every = run.checkpoint_every;
    o.validate("vita sam2 pretrain");
    nn::pretrain::InteractiveOptions io;
    io.corrections = run.corrections;
    io.mask_only = run.mask_only;
    io.box_probability = run.box_probability;
    io.feed_back_mask = run.feed_back_mask;
    io.box = nn::pretrain::box_prompt::for_image(model_options.image_size());
    nn::pretrain::MaskLoss loss;
    loss.loss_size = run.loss_size;
    loss.iou_loss = run.iou_loss == "l1"    ? nn::pretrain::iou_regression::l1
                    : run.iou_loss == "mse" ? nn::pretrain::iou_regression::mse
                                            : nn::pretrain::iou_regression::kl;

    torch::manual_seed(run.seed);
    nn::pretrain::Sam2Pretrainer trainer(nn::sam2::Sam2ImageModel(model_options), o, run.steps, io, loss);
    const auto size = model_options.image_size();
    const scene_stream stream(run.seed, size), held_out(run.seed + 1, size);
    std::filesystem::create_directories(out);
    std::vector<std::pair<std::string, prompted_scores>> evaluations;
    const auto untrained_json = out / "eval_untrained.json";
    if (run.resume) {
        trainer.load(last.string());
        truncate_log(log, trainer.steps_done());
        std::printf("vita sam2 pretrain: resumed %s at step %lld of %lld\n", last.string().c_str(),
                    static_cast<long long>(trainer.steps_done()), static_cast<long long>(run.steps));
    } else {
        std::ofstream(run_json) << nlohmann::json{{"vita_version", version_string}, {"run", run.to_json()}}.dump(2) << '\n';
        std::ofstream(log, std::ios::trunc);
        std::printf("vita sam2 pretrain: %s at %lld², %lld parameters; %lld steps of %lld images x <= %lld masks, "
                    "%lld predictions per mask (1 + %lld corrections + %lld mask-only)\n",
                    run.config.c_str(), static_cast<long long>(size),
                    static_cast<long long>([&] {
                        std::int64_t n = 0;
                        for (const auto& p : trainer.model()->parameters())
                            n += p.numel();
                        return n;
                    }()),
                    static_cast<long long>(run.steps), static_cast<long long>(run.batch_size),
                    static_cast<long long>(run.masks_per_image), static_cast<long long>(1 + run.corrections + run.mask_only),
                    static_cast<long long>(run.corrections), static_cast<long long>(run.mask_only));
        if (run.eval_scenes > 0) {
            const auto before = evaluate_prompts(*trainer.model(), held_out, run.eval_scenes, run.seed);
            std::ofstream(untrained_json) << to_json(before).dump(2) << '\n';
            std::printf("  untrained, held-out mIoU: 1 point %.1f, box %.1f, 3 points %.1f (%lld masks)\n",
                        before.rows.back().point, before.rows.back().box, before.rows.back().corrected,
                        static_cast<long long>(before.rows.back().masks));
        }
    }
    std::printf("  threads: %s\n", compute_threads().c_str());
    if (run.eval_scenes > 0 && std::filesystem::exists(untrained_json)) {
        std::ifstream in(untrained_json);
        const auto j = nlohmann::json::parse(in, nullptr, false);
        prompted_scores before;
        if (!j.is_discarded())
            for (const auto& r : j)
                before.rows.push_back({r["biome"].get<std::string>(), r["point"].get<double>(), r["point_oracle"].get<double>(),
                                       r["box"].get<double>(), r["point_plus_2_corrections"].get<double>(),
                                       r["masks"].get<std::int64_t>()});
        evaluations.emplace_back("untrained", std::move(before));
    }

    catch_interrupt();
    std::ofstream metrics(log, std::ios::app);
    const auto t0 = std::chrono::steady_clock::now();
    const auto first_step = trainer.steps_done();
    const auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
    const auto checkpoint = [&] { trainer.save(last.string()); };
    progress_bar bar("pretrain", static_cast<std::size_t>(run.steps - first_step));
    while (trainer.steps_done() < run.steps) {
        const auto step = trainer.steps_done();
        const auto r = trainer.step(pretrain_batch(stream, step, run.batch_size, run.masks_per_image, run.seed));
        bar.advance();
        const auto done = trainer.steps_done();
        if (done % run.log_every == 0 || done == run.steps) {
            metrics << nlohmann::json{{"step", done},
                                      {"loss", {{"total", r.total}, {"focal", r.focal}, {"dice", r.dice}, {"iou", r.iou},
                                                {"object", r.object}}},
                                      {"iou_first", r.first_iou},
                                      {"iou_last", r.last_iou},
                                      {"box_start", r.box_start},
                                      {"grad_norm", r.grad_norm},
                                      {"lr_factor", r.lr_factor},
                                      {"seconds", seconds()}}
                           .dump()
                    << std::endl;
            const double rate = static_cast<double>(done - first_step) / std::max(seconds(), 1e-9);
            std::printf("  step %lld/%lld  loss %.4f (focal %.4f dice %.4f iou %.4f obj %.4f)  IoU %.3f -> %.3f  lr x%.3f  "
                        "%.2f steps/s  ETA %s\n",
                        static_cast<long long>(done), static_cast<long long>(run.steps), r.total, r.focal, r.dice, r.iou,
                        r.object, r.first_iou, r.last_iou, r.lr_factor, rate,
                        format_duration(static_cast<double>(run.steps - done) / std::max(rate, 1e-9)).c_str());
            std::fflush(stdout);
        }
        if (interrupt_requested()) {
            checkpoint();
            std::printf("vita sam2 pretrain: interrupted at step %lld; checkpoint %s written; continue with --resume\n",
                        static_cast<long long>(done), last.string().c_str());
            std::fflush(stdout);
            std::_Exit(130);  // as vita train: the shell's status for a run ended by SIGINT
        }
        if (run.checkpoint_every > 0 && done % run.checkpoint_every == 0)
            checkpoint();
    }
    checkpoint();

    // The foundation checkpoint in the official format, and its config.
    const auto video = sam2_video_parts_for(model_options);
    auto tensors = nn::checkpoint::state_dict_of(*trainer.model());
    torch::manual_seed(run.seed);
    for (const auto& item : nn::checkpoint::sam2_video_tensors(video))
        tensors.insert(item.key(), item.value());
    nn::checkpoint::save_checkpoint((out / "sam2.pt").string(), tensors);
    std::ofstream(out / "sam2.yaml") << sam2_yaml_text(model_options, video);
    plot_losses(log, out / "loss_curves.png", {"total", "focal", "dice", "iou", "object"});
    if (run.eval_scenes > 0) {
        const auto after = evaluate_prompts(*trainer.model(), held_out, run.eval_scenes, run.seed);
        std::ofstream(out / "eval.json") << nlohmann::json{{"untrained", evaluations.empty() ? nlohmann::json() : to_json(evaluations.front().second)},
                                                          {"pretrained", to_json(after)}}.dump(2)
                                         << '\n';
        evaluations.emplace_back("pretrained", after);
        const auto table = scores_table(evaluations);
        std::ofstream(out / "eval.md") << "Prompted mIoU (%) on held-out scenes (" << run.eval_scenes
                                       << " per biome, every segment), " << run.config << " at " << size << "², "
                                       << run.steps << " steps, seed " << run.seed << ":\n\n"
                                       << table;
        std::printf("%s", table.c_str());
        cv::write_image((out / "contact_sheet.png").string(), prompted_contact_sheet(*trainer.model(), held_out, 4, run.seed));
    }
    std::printf("vita sam2 pretrain: %lld steps in %s; wrote %s (official format) and %s\n",
                static_cast<long long>(run.steps - first_step), format_duration(seconds()).c_str(),
                (out / "sam2.pt").string().c_str(), (out / "sam2.yaml").string().c_str());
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

    auto run_pretrain = std::make_shared<pretrain_run>();
    auto* pt = cmd->add_subcommand(
        "pretrain", "train a SAM2 image model with SAM's promptable-segmentation objective on the synthetic world's "
                    "segments (every biome; no traversability label): RUN/sam2.pt (official checkpoint format) and "
                    "RUN/sam2.yaml (official config layout), held-out mIoU (eval.md), loss curves, contact sheet");
    auto& p = *run_pretrain;
    pt->add_option("--config", p.config,
                   "model: a size (tiny, small, base+, large; sam2-/sam2.1- prefix) or an official-layout SAM2 YAML "
                   "(e.g. examples/ablations/sam2-micro.yaml); required unless --resume");
    pt->add_option("--out", p.out, "run folder: run.json, metrics.jsonl, last.pt, sam2.pt, sam2.yaml, eval.md, "
                                   "loss_curves.png, contact_sheet.png")->required();
    pt->add_flag("--resume", p.resume, "continue the run in --out from last.pt with its own settings");
    pt->add_option("--size", p.size, "input side S for a named size (default 1024; a YAML gives its own image_size)")
        ->check(vita::app::greater_than(0));
    pt->add_option("--steps", p.steps, "optimiser steps")->capture_default_str()->check(vita::app::greater_than(0));
    pt->add_option("--batch-size", p.batch_size, "scenes per step")->capture_default_str()
        ->check(vita::app::greater_than(0));
    pt->add_option("--masks-per-image", p.masks_per_image, "segments drawn per scene (SAM: up to 64)")
        ->capture_default_str()->check(vita::app::greater_than(0));
    pt->add_option("--corrections", p.corrections, "corrective-click iterations after the first prompt (SAM: 8)")
        ->capture_default_str()->check(vita::app::at_least(0));
    pt->add_option("--mask-only", p.mask_only, "iterations without a new click, the previous mask as prompt (SAM: 2; 0 with --feed-back-mask false)")
        ->capture_default_str()->check(vita::app::at_least(0));
    pt->add_option("--box-probability", p.box_probability, "chance that a step starts from boxes instead of clicks (SAM2: 0.5)")
        ->capture_default_str()->check(vita::app::in_interval({0}, {1}));
    pt->add_option("--feed-back-mask", p.feed_back_mask,
                   "feed each prediction's low-res logits back as the next mask prompt: true = SAM's loop, false = "
                   "SAM2's (clicks only)")
        ->capture_default_str();
    pt->add_option("--iou-loss", p.iou_loss,
                   "IoU-head regression: kl (on the head's logits: does not saturate from random weights), l1 (SAM2) or "
                   "mse (SAM)")
        ->capture_default_str();
    pt->add_option("--loss-size", p.loss_size,
                   "side at which the mask losses are computed, 0 = the image's (SAM2); the decoder's grid S/4 is "
                   "~16x cheaper")
        ->capture_default_str()->check(vita::app::at_least(0));
    pt->add_option("--lr-encoder", p.lr_encoder, "AdamW rate of the image encoder")->capture_default_str()
        ->check(vita::app::at_least(0));
    pt->add_option("--lr-decoder", p.lr_decoder, "AdamW rate of the prompt encoder and mask decoder")->capture_default_str()
        ->check(vita::app::at_least(0));
    pt->add_option("--weight-decay", p.weight_decay, "decoupled weight decay on matrices and kernels (SAM2: 0.1)")
        ->capture_default_str()->check(vita::app::at_least(0));
    pt->add_option("--grad-clip", p.grad_clip, "max global gradient norm, 0 = none")->capture_default_str()
        ->check(vita::app::at_least(0));
    pt->add_option("--warmup", p.warmup, "linear warm-up steps of the cosine schedule")->capture_default_str()
        ->check(vita::app::at_least(0));
    pt->add_option("--final-lr-ratio", p.final_lr_ratio, "cosine end value as a fraction of the rates")
        ->capture_default_str()->check(vita::app::in_interval({0}, {1}));
    pt->add_option("--seed", p.seed, "initialisation, scenes, masks and prompts")->capture_default_str();
    pt->add_option("--eval-scenes", p.eval_scenes, "held-out scenes per biome for eval.md (0: no evaluation)")
        ->capture_default_str()->check(vita::app::at_least(0));
    pt->add_option("--log-every", p.log_every, "steps per progress line")->capture_default_str()
        ->check(vita::app::greater_than(0));
    pt->add_option("--checkpoint-every", p.checkpoint_every, "steps between checkpoints (0: at the end only)")
        ->capture_default_str()->check(vita::app::at_least(0));
    pt->add_option("--threads", p.threads, "CPU threads for LibTorch; 0 keeps LibTorch's default")->capture_default_str()
        ->check(vita::app::at_least(0));
    pt->callback([run_pretrain] { pretrain(*run_pretrain); });
}

}  // namespace

static const registrar registered_sam2{"sam2", &add_sam2};

}  // namespace vita::app
