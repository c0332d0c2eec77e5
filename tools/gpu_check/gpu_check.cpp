// vita_gpu_check: the CUDA path of the model and its training, run and measured in one program
// (scripts/gpu-check.sh builds and runs it; docs/performance.md, section "GPU", reads its output).
//
//   vita_gpu_check --out DIR [--model paper|micro] [--warmup N] [--iterations N]
//                  [--batches 1,8,32] [--train-batch N] [--sam2-size S] [--seed N] [--device-name NAME]
//                  [--require-cuda 1] [--data-parallel gloo|off]
//
// The checks (each one entry of DIR/gpu-check.json and a section of DIR/gpu-check.md):
//  1. parity         CUDA vs CPU, fp32 with TF32 off, same random weights: SAM2's image path
//                    (encoder + prompted decoder) and the a5-vita forward: max |CUDA − CPU| per output
//  2. bf16           a5-vita under bfloat16 autocast: the forward, and one Trainer step with every
//                    loss term: finite terms, the gradient's relative difference against fp32
//  3. inference      images/s of model forward + `infer` (P, C, R, T) at each batch, fp32 and bf16,
//                    CUDA events after warm-up, peak memory, the top kernels of one profiled call
//  4. training       images/s of a bf16 Trainer step at the training batch (train_options' 4)
//  5. data_parallel  2 ranks (this program again, NCCL, one GPU each) take a Trainer step on halves
//                    of the global batch with gradient_reducer; 1 process takes it on the whole:
//                    the weights must agree. Needs 2+ GPUs (skipped with the count on fewer);
//                    `--data-parallel gloo` runs it with 2 Gloo ranks on the CPU (a ctest does)
// Without CUDA each check runs its CPU side (the CPU reference, an fp32 step, CPU throughput and
// profile) and reports the CUDA part as skipped with the reason. `--model micro` is the
// test-sized twin (the micro Hiera trunk at 64², D = 32) that ctest runs in seconds.
// Exit status: 0 when no check failed or threw, 1 otherwise, 2 on a usage error.

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <exception>
#include <filesystem>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

#include <torch/torch.h>
#include <torch/version.h>

#include <vita/core/error.hpp>
#include <vita/nn/sam2/sam2_image_model.hpp>
#include <vita/nn/training/autocast.hpp>
#include <vita/nn/training/trainer.hpp>
#include <vita/nn/vita_model/config.hpp>
#include <vita/nn/vita_model/inference.hpp>
#include <vita/nn/vita_model/loss.hpp>
#include <vita/nn/vita_model/vita_model.hpp>
#include <vita/train/options.hpp>

#include "report.hpp"
#include "timing.hpp"

// The data-parallel check: c10d (Gloo, and NCCL where built with USE_C10D_NCCL) and the launcher
// of the `vita` program. VITA_GPU_CHECK_NO_DATA_PARALLEL builds without them (scripts/gpu-check.sh
// retries so if they do not compile against the LibTorch at hand).
#if !defined(VITA_GPU_CHECK_NO_DATA_PARALLEL)
#define VITA_GPU_CHECK_DATA_PARALLEL 1
#include <vita/nn/distributed/context.hpp>
#include <vita/nn/distributed/gradient_reducer.hpp>
#include <vita/nn/distributed/launch_environment.hpp>

#include "launch.hpp"  // apps/vita/launch.hpp: run_workers
#else
#define VITA_GPU_CHECK_DATA_PARALLEL 0
#endif

namespace {

namespace gc = vita::gpu_check;
namespace vm = vita::nn::vita_model;
namespace vt = vita::nn::training;
namespace s2 = vita::nn::sam2;

struct options
{
    std::string out;
    std::string model = "paper";
    int warmup = 3;
    int iterations = 10;
    std::vector<std::int64_t> batches{1, 8, 32};
    std::int64_t train_batch = vita::train::train_options{}.batch_size;  // the training default (4)
    std::int64_t sam2_size = 0;  // 0: 1024 (SAM2's own input) for paper, the model's size for micro
    std::uint64_t seed = 0;
    std::string device_name;  // the GPU's name for the report (nvidia-smi's)
    bool require_cuda = false;  // a GPU is there (nvidia-smi says so): no CUDA is a failure, not a skip
    std::string data_parallel;  // "" (auto: NCCL with 2+ GPUs), "gloo" (2 CPU ranks: the CPU test), "off"
    std::string dp_worker;      // set in the ranks that check 5 starts: their output folder
    double dp_tolerance = 1e-5;  // max |2 ranks − 1 process| / max |1 process| over the weights, fp32
    double parity_tolerance = 1e-3;  // max |CUDA − CPU| / max |CPU| per output, fp32 without TF32
    // ‖g_bf16 − g_fp32‖ / ‖g_fp32‖: bf16 keeps 8 significant bits (a relative 4e-3 per rounding), and
    // the backward pass of the B+ trunk chains some 30 blocks of them: a few 1e-2 is bf16, 1e-1 a fault
    double bf16_tolerance = 1e-1;
    std::string command;
};

/// Everything a check needs: the options, the configuration and the device.
struct context
{
    options o;
    vm::VitaConfig config;
    bool cuda = false;
    int cuda_devices = 0;
    torch::Device device = torch::kCPU;  // where the checks run: CUDA:0 when there is one, else the CPU
    std::string no_cuda_reason;
};

/// a5-vita on the micro Hiera trunk (4 stages, 5 blocks, width 8) at 64², D = 32, depth head
/// width 8: the same modules and loss terms as the paper's model, at a size the CPU runs in ms.
vm::VitaConfig micro_config()
{
    return vm::config_from_key_values({{"preset", "a5-vita"},
                                       {"image_size", "64"},
                                       {"trunk.embed_dim", "8"},
                                       {"trunk.num_heads", "1"},
                                       {"trunk.stages", "1,1,1,2"},
                                       {"trunk.global_att_blocks", "4"},
                                       {"trunk.window_spec", "4,2,2,1"},
                                       {"trunk.pos_embed_size", "4,4"},
                                       {"hidden_dim", "32"},
                                       {"cmt.num_heads", "2"},
                                       {"cmt.mlp_dim", "64"},
                                       {"aux_depth_channels", "8"}},
                                      "the micro configuration");
}

/// Random targets at (b, s, s) with every supervised term active: labels with an ignored band,
/// pseudo-labels with invalid pixels, teacher depth with NaN holes (the loss must mask them).
vm::VitaTargets random_targets(std::int64_t b, std::int64_t s, const torch::Device& device)
{
    vm::VitaTargets t;
    t.label = (torch::rand({b, s, s}) > 0.5).to(torch::kFloat32);
    t.label.slice(1, 0, s / 16).fill_(255.0);
    t.slope = torch::rand({b, s, s});
    t.elev = torch::rand({b, s, s});
    t.geometry_valid = (torch::rand({b, s, s}) > 0.1).to(torch::kFloat32);
    t.depth = torch::rand({b, s, s}) + 0.5;
    t.depth.slice(2, 0, s / 16).fill_(std::nan(""));
    for (auto* x : {&t.label, &t.slope, &t.elev, &t.geometry_valid, &t.depth})
        *x = x->to(device);
    return t;
}

/// A fresh a5-vita of the configuration (seeded by `seed`) on the check's device (CUDA:0, else the CPU).
vm::VitaModel model_on_device(const context& ctx, std::uint64_t seed)
{
    torch::manual_seed(seed);
    vm::VitaModel model(ctx.config.model);
    model->to(ctx.device);
    return model;
}

/// A random training batch of `b` images with every target, on the check's device.
vt::VitaBatch random_batch(const context& ctx, std::int64_t b)
{
    const auto s = ctx.config.model.image_size();
    return {torch::randn({b, 3, s, s}).to(ctx.device), random_targets(b, s, ctx.device)};
}

double max_abs(const torch::Tensor& t) { return t.abs().max().item<double>(); }

double max_abs_diff(const torch::Tensor& a, const torch::Tensor& b)
{
    return (a.to(torch::kCPU, torch::kFloat64) - b.to(torch::kCPU, torch::kFloat64)).abs().max().item<double>();
}

/// Records max |CPU| of every output, and with `cuda_out` max |CUDA − CPU| and its ratio to max |CPU|;
/// returns the worst ratio.
double compare_outputs(gc::check_result& r, const std::string& prefix,
                       const std::vector<std::pair<std::string, torch::Tensor>>& cpu_out,
                       const std::vector<std::pair<std::string, torch::Tensor>>* cuda_out)
{
    double worst = 0;
    for (std::size_t i = 0; i < cpu_out.size(); ++i) {
        const auto& [name, ref] = cpu_out[i];
        const double scale = max_abs(ref);
        r.add("cpu." + prefix + name + ".max_abs", scale);
        if (!cuda_out)
            continue;
        const double diff = max_abs_diff((*cuda_out)[i].second, ref);
        const double ratio = diff / std::max(scale, 1e-30);
        r.add("cuda." + prefix + name + ".max_abs_diff", diff);
        r.add("cuda." + prefix + name + ".relative", ratio);
        worst = std::isfinite(ratio) ? std::max(worst, ratio) : INFINITY;
    }
    return worst;
}

// ---------------------------------------------------------------------------------------------
// 1. CUDA vs CPU parity
// ---------------------------------------------------------------------------------------------
gc::check_result check_parity(const context& ctx)
{
    gc::check_result r{"parity", "CUDA vs CPU, fp32 (TF32 off), same random weights: max |CUDA - CPU| per output"};
    torch::NoGradGuard no_grad;
    using outputs = std::vector<std::pair<std::string, torch::Tensor>>;

    // SAM2's image path: encoder, then the decoder prompted with one click and one box.
    torch::manual_seed(ctx.o.seed);
    const auto size = ctx.o.sam2_size;
    // SAM2 itself (its decoder as build_sam2 makes it) on the configuration's trunk and width:
    // SAM2.1 Hiera-B+ for the paper's model.
    s2::Sam2ImageModel sam2(s2::sam2_options_for_trunk(ctx.config.model.trunk(), ctx.config.model.hidden_dim(), size));
    sam2->eval();
    const auto image = torch::randn({1, 3, size, size});
    const auto f = static_cast<float>(size);
    const s2::Prompts prompts{torch::tensor({0.5f * f, 0.4f * f}).view({1, 1, 2}), torch::ones({1, 1}, torch::kLong),
                              torch::tensor({0.2f * f, 0.2f * f, 0.7f * f, 0.8f * f}).view({1, 4}), {}};
    const auto run_sam2 = [&](const torch::Device& d) {
        const auto feats = sam2->encode_image(image.to(d));
        const auto pred = sam2->predict(feats, {prompts.point_coords.to(d), prompts.point_labels.to(d),
                                                prompts.boxes.to(d), {}});
        return outputs{{"image_embed", feats.image_embed},
                       {"high_res_feats.0", feats.high_res_feats[0]},
                       {"high_res_feats.1", feats.high_res_feats[1]},
                       {"low_res_masks", pred.low_res_masks},
                       {"iou_predictions", pred.iou_predictions},
                       {"object_score_logits", pred.object_score_logits}};
    };

    // The a5-vita forward: eval mode (semantic and geometric logits), training mode (+ aux depth).
    torch::manual_seed(ctx.o.seed + 1);
    vm::VitaModel model(ctx.config.model);
    const auto s = ctx.config.model.image_size();
    const auto x = torch::randn({2, 3, s, s});
    const auto run_vita = [&](const torch::Device& d) {
        model->eval();
        const auto e = model->forward(x.to(d));
        model->train();
        const auto t = model->forward(x.to(d));
        model->eval();
        return outputs{{"semantic_logits", e.semantic_logits},
                       {"geometric_logits", e.geometric_logits},
                       {"train.semantic_logits", t.semantic_logits},
                       {"train.aux_depth", t.aux_depth}};
    };

    const auto sam2_cpu = run_sam2(torch::kCPU);
    const auto vita_cpu = run_vita(torch::kCPU);
    if (!ctx.cuda) {
        compare_outputs(r, "sam2.", sam2_cpu, nullptr);
        compare_outputs(r, "vita.", vita_cpu, nullptr);
        r.status = gc::outcome::skipped;
        r.reason = ctx.no_cuda_reason + "; the CPU reference ran";
        return r;
    }
    sam2->to(ctx.device);
    model->to(ctx.device);
    const auto sam2_cuda = run_sam2(ctx.device);
    const auto vita_cuda = run_vita(ctx.device);
    const double worst = std::max(compare_outputs(r, "sam2.", sam2_cpu, &sam2_cuda),
                                  compare_outputs(r, "vita.", vita_cpu, &vita_cuda));
    r.add("cuda.worst_relative", worst);
    r.status = worst <= ctx.o.parity_tolerance ? gc::outcome::passed : gc::outcome::failed;
    if (r.status == gc::outcome::failed)
        r.reason = "worst max |CUDA - CPU| / max |CPU| is " + std::to_string(worst) + " > " +
                   std::to_string(ctx.o.parity_tolerance);
    return r;
}

// ---------------------------------------------------------------------------------------------
// 2. bfloat16 autocast: forward and one training step
// ---------------------------------------------------------------------------------------------

/// Training options for one comparable step: the defaults, no clipping (so that the gradients
/// are compared as computed), at `precision`.
vita::train::train_options step_options(std::int64_t batch, vita::train::precision precision)
{
    vita::train::train_options t;
    t.batch_size = batch;
    t.grad_clip = 0;
    t.arithmetic = precision;
    return t;
}

/// One Trainer step on `batch`, returning its report; `grads` receives every parameter's gradient
/// (in the optimiser's group order, as float64 on the CPU) and `groups` each group's name and size.
vt::StepReport trainer_step(vm::VitaModel& model, const vm::VitaConfig& config, const vita::train::train_options& t,
                            const vt::VitaBatch& batch, std::vector<torch::Tensor>* grads = nullptr,
                            std::vector<std::pair<std::string, std::size_t>>* groups = nullptr)
{
    vt::Trainer trainer(model, config, t, 1);
    const auto report = trainer.step({batch});
    if (grads) {
        for (const auto& g : trainer.optimizer().groups()) {
            if (groups)
                groups->emplace_back(g.name, g.params.size());
            for (const auto& p : g.params)
                grads->push_back(p.grad().defined() ? p.grad().to(torch::kCPU, torch::kFloat64)
                                                    : torch::zeros(p.sizes(), torch::kFloat64));
        }
    }
    return report;
}

void add_terms(gc::check_result& r, const std::string& prefix, const vt::StepReport& s)
{
    r.add(prefix + "loss.total", s.total);
    r.add(prefix + "loss.semantic", s.semantic);
    r.add(prefix + "loss.geometric", s.geometric);
    r.add(prefix + "loss.slope", s.slope);
    r.add(prefix + "loss.elev", s.elev);
    r.add(prefix + "loss.distill", s.distill);
    r.add(prefix + "grad_norm", s.grad_norm);
}

bool all_finite(const vt::StepReport& s)
{
    for (const double v : {s.total, s.semantic, s.geometric, s.slope, s.elev, s.distill, s.grad_norm})
        if (!std::isfinite(v))
            return false;
    return true;
}

/// ‖a − b‖ / ‖b‖ over the tensors [first, last) of two gradient lists.
double relative_l2(const std::vector<torch::Tensor>& a, const std::vector<torch::Tensor>& b, std::size_t first,
                   std::size_t last)
{
    double diff = 0, ref = 0;
    for (std::size_t i = first; i < last; ++i) {
        diff += (a[i] - b[i]).pow(2).sum().item<double>();
        ref += b[i].pow(2).sum().item<double>();
    }
    return std::sqrt(diff) / std::max(std::sqrt(ref), 1e-30);
}

gc::check_result check_bf16(const context& ctx)
{
    gc::check_result r{"bf16",
                       "a5-vita under bf16 autocast: forward, and one training step with every loss term vs fp32"};
    const auto b = ctx.o.train_batch;
    auto model = model_on_device(ctx, ctx.o.seed + 2);
    const auto batch = random_batch(ctx, b);

    if (!ctx.cuda) {  // the fp32 step on the CPU, for its figures
        add_terms(r, "cpu.fp32.", trainer_step(model, ctx.config, step_options(b, vita::train::precision::float32), batch));
        r.status = gc::outcome::skipped;
        r.reason = ctx.no_cuda_reason + " (bf16 autocast is CUDA-only); the fp32 step ran on the CPU";
        return r;
    }

    // The forward in eval mode, fp32 vs bf16 autocast.
    {
        torch::NoGradGuard no_grad;
        model->eval();
        const auto ref = model->forward(batch.image);
        vm::VitaOutput low;
        {
            vt::CudaBf16Autocast autocast(true);
            low = model->forward(batch.image);
        }
        r.add("cuda.forward.semantic_logits.is_bf16", low.semantic_logits.scalar_type() == torch::kBFloat16);
        const auto compare = [&](const std::string& name, const torch::Tensor& a, const torch::Tensor& e) {
            const auto a64 = a.to(torch::kFloat64), e64 = e.to(torch::kFloat64);
            r.add("cuda.forward." + name + ".relative_l2", ((a64 - e64).norm() / e64.norm().clamp_min(1e-30)).item<double>());
            r.add("cuda.forward." + name + ".finite", torch::isfinite(a).all().item<bool>());
        };
        compare("semantic_logits", low.semantic_logits, ref.semantic_logits);
        compare("geometric_logits", low.geometric_logits, ref.geometric_logits);
    }

    // One step each from the same weights: fp32, then (weights restored) bf16.
    std::vector<torch::Tensor> initial;
    for (const auto& p : model->parameters())
        initial.push_back(p.detach().clone());
    std::vector<torch::Tensor> g32, g16;
    std::vector<std::pair<std::string, std::size_t>> groups;
    const auto fp32 = trainer_step(model, ctx.config, step_options(b, vita::train::precision::float32), batch, &g32, &groups);
    {
        torch::NoGradGuard no_grad;
        auto params = model->parameters();
        for (std::size_t i = 0; i < params.size(); ++i)
            params[i].copy_(initial[i]);
    }
    const auto bf16 = trainer_step(model, ctx.config, step_options(b, vita::train::precision::bfloat16), batch, &g16);
    add_terms(r, "cuda.fp32.", fp32);
    add_terms(r, "cuda.bf16.", bf16);
    const double total = relative_l2(g16, g32, 0, g32.size());
    r.add("cuda.grad.relative_l2", total);
    std::size_t first = 0;
    for (const auto& [name, n] : groups) {
        r.add("cuda.grad." + name + ".relative_l2", relative_l2(g16, g32, first, first + n));
        first += n;
    }
    const bool finite = all_finite(fp32) && all_finite(bf16);
    r.status = finite && total <= ctx.o.bf16_tolerance ? gc::outcome::passed : gc::outcome::failed;
    if (!finite)
        r.reason = "a loss term or gradient norm is not finite";
    else if (total > ctx.o.bf16_tolerance)
        r.reason = "the bf16 gradient differs from fp32 by " + std::to_string(total) + " > " +
                   std::to_string(ctx.o.bf16_tolerance) + " (relative L2)";
    return r;
}

// ---------------------------------------------------------------------------------------------
// 3. Inference throughput
// ---------------------------------------------------------------------------------------------
gc::check_result check_inference(const context& ctx)
{
    gc::check_result r{"inference", "images/s of forward + infer (P, C, R, T), CUDA events after warm-up, peak memory"};
    const auto s = ctx.config.model.image_size();
    const auto& device = ctx.device;
    auto model = model_on_device(ctx, ctx.o.seed + 3);
    model->eval();
    const std::string where = ctx.cuda ? "cuda." : "cpu.";
    if (ctx.cuda)
        r.add("cuda.timed_with_events", gc::timed_with_events());

    const auto call = [&](const torch::Tensor& x, bool bf16) {
        return [&, x, bf16] {
            c10::InferenceMode guard;
            vm::VitaOutput out;
            {
                vt::CudaBf16Autocast autocast(bf16);
                out = model->forward(x);
            }
            const auto maps = vm::infer(out, s, s, ctx.config.uncertainty, ctx.config.fusion, ctx.config.confidence_alpha);
            (void)maps.traversability.sum().item<float>();  // one value back, as a deployment reads its map
        };
    };
    // On the CPU: fp32 at the smallest batch (the CPU side of the figures, not a GPU stand-in).
    const std::vector<bool> precisions = ctx.cuda ? std::vector<bool>{false, true} : std::vector<bool>{false};
    const std::vector<std::int64_t> batches = ctx.cuda ? ctx.o.batches : std::vector<std::int64_t>{ctx.o.batches.front()};
    for (const bool bf16 : precisions)
        for (const auto b : batches) {
            const auto x = torch::randn({b, 3, s, s}).to(device);
            const std::string key = where + (bf16 ? "bf16" : "fp32") + ".batch" + std::to_string(b);
            gc::reset_peak_memory(device);
            const double sec = gc::seconds_per_call(device, ctx.o.warmup, ctx.o.iterations, call(x, bf16));
            r.add(key + ".images_per_s", static_cast<double>(b) / sec);
            r.add(key + ".ms_per_batch", 1e3 * sec);
            if (ctx.cuda && gc::has_peak_memory())
                r.add(key + ".peak_mib", gc::peak_memory_mib(device));
        }

    // What bounds it: one profiled call at the middle batch (bf16 on CUDA), its top kernels, and
    // how much of the call's time the device was busy (kernel time / event time).
    const auto pb = ctx.cuda ? ctx.o.batches[ctx.o.batches.size() / 2] : ctx.o.batches.front();
    const auto x = torch::randn({pb, 3, s, s}).to(device);
    const auto f = call(x, ctx.cuda);
    const double sec = gc::seconds_per_call(device, 1, 3, f);
    try {
        const auto p = gc::profile(device, 15, f);
        r.profile = p.rows;
        const std::string key = where + "profile." + (ctx.cuda ? "bf16" : "fp32") + ".batch" + std::to_string(pb);
        r.add(key + (ctx.cuda ? ".kernels" : ".operators"), static_cast<double>(p.events));
        r.add(key + ".event_ms", p.total_ms);
        r.add(key + ".call_ms", 1e3 * sec);
        if (ctx.cuda)
            r.add(key + ".busy_fraction", p.total_ms / (1e3 * sec));
    } catch (const std::exception& e) {
        r.reason = std::string("the profiler failed: ") + e.what();
    }
    if (!ctx.cuda) {
        r.status = gc::outcome::skipped;
        r.reason = ctx.no_cuda_reason + "; fp32 on the CPU at batch " + std::to_string(batches.front()) + " ran" +
                   (r.reason.empty() ? "" : "; " + r.reason);
        return r;
    }
    // The aim, reported rather than enforced (it is an H100 figure; the status is about running).
    double best = 0;
    std::int64_t best_batch = 0;
    for (const auto& [name, v] : r.figures)
        for (const auto b : ctx.o.batches)
            if (name == "cuda.bf16.batch" + std::to_string(b) + ".images_per_s" && v > best) {
                best = v;
                best_batch = b;
            }
    r.reason = (r.reason.empty() ? "" : r.reason + "; ") + "best bf16: " + std::to_string(static_cast<long long>(best)) +
               " images/s at batch " + std::to_string(best_batch) + " (the aim on an H100: >= 200)";
    r.status = gc::outcome::passed;
    return r;
}

// ---------------------------------------------------------------------------------------------
// 4. Training-step throughput
// ---------------------------------------------------------------------------------------------
gc::check_result check_training(const context& ctx)
{
    gc::check_result r{"training", "images/s of a Trainer step (bf16 autocast on CUDA) at the training batch"};
    const auto b = ctx.o.train_batch;
    auto model = model_on_device(ctx, ctx.o.seed + 4);
    const auto precision = ctx.cuda ? vita::train::precision::bfloat16 : vita::train::precision::float32;
    auto t = step_options(b, precision);
    t.grad_clip = vita::train::train_options{}.grad_clip;  // as in training
    vt::Trainer trainer(model, ctx.config, t, 1000);
    const auto batch = random_batch(ctx, b);
    gc::reset_peak_memory(ctx.device);
    vt::StepReport last;
    const double sec = gc::seconds_per_call(ctx.device, std::min(ctx.o.warmup, 2), ctx.o.iterations,
                                            [&] { last = trainer.step({batch}); });
    const std::string key = std::string(ctx.cuda ? "cuda.bf16" : "cpu.fp32") + ".batch" + std::to_string(b);
    r.add(key + ".images_per_s", static_cast<double>(b) / sec);
    r.add(key + ".ms_per_step", 1e3 * sec);
    r.add(key + ".last_loss", last.total);
    if (ctx.cuda && gc::has_peak_memory())
        r.add(key + ".peak_mib", gc::peak_memory_mib(ctx.device));
    if (!ctx.cuda) {
        r.status = gc::outcome::skipped;
        r.reason = ctx.no_cuda_reason + "; an fp32 step on the CPU ran";
        return r;
    }
    r.status = std::isfinite(last.total) ? gc::outcome::passed : gc::outcome::failed;
    if (r.status == gc::outcome::failed)
        r.reason = "the loss of the last timed step is not finite";
    return r;
}

// ---------------------------------------------------------------------------------------------
// 5. Data-parallel equality over NCCL
// ---------------------------------------------------------------------------------------------
#if VITA_GPU_CHECK_DATA_PARALLEL
namespace dist = vita::nn::distributed;

/// Calls `f(from, to)` for every target tensor of `from` and the same field of `to`.
template <class From, class To, class F>
void for_each_target(From& from, To& to, F f)
{
    f(from.label, to.label);
    f(from.slope, to.slope);
    f(from.elev, to.elev);
    f(from.geometry_valid, to.geometry_valid);
    f(from.depth, to.depth);
}

/// The data-parallel step's global batch (2 ranks × `train_batch` images), the same in every
/// process: drawn on the CPU from its own seed.
vt::VitaBatch global_batch(const context& ctx, const torch::Device& device)
{
    torch::manual_seed(ctx.o.seed + 5);
    const auto b = 2 * ctx.o.train_batch, s = ctx.config.model.image_size();
    const auto t = random_targets(b, s, torch::kCPU);
    vt::VitaBatch batch{torch::randn({b, 3, s, s}).to(device), {}};
    for_each_target(t, batch.targets, [&](const torch::Tensor& x, torch::Tensor& y) { y = x.to(device); });
    return batch;
}

/// Rows [first, first + n) of every tensor of `b`.
vt::VitaBatch rows(const vt::VitaBatch& b, std::int64_t first, std::int64_t n)
{
    vt::VitaBatch out{b.image.narrow(0, first, n), {}};
    for_each_target(b.targets, out.targets, [&](const torch::Tensor& x, torch::Tensor& y) { y = x.narrow(0, first, n); });
    return out;
}

/// One fp32 Trainer step from the seeded initial weights; with `job`, the gradients are averaged
/// over its ranks (the trainer's gradient hook). Returns the weights after the step, flattened,
/// as float64 on the CPU.
torch::Tensor step_weights(const context& ctx, const torch::Device& device, const vt::VitaBatch& batch,
                           dist::context* job)
{
    torch::manual_seed(ctx.o.seed + 6 + (job ? static_cast<std::uint64_t>(job->rank()) : 0));  // ranks differ...
    vm::VitaModel model(ctx.config.model);
    model->to(device);
    if (job)
        job->broadcast(*model);  // ...until rank 0's weights reach every rank
    auto t = step_options(batch.image.size(0), vita::train::precision::float32);
    t.grad_clip = vita::train::train_options{}.grad_clip;
    vt::Trainer trainer(model, ctx.config, t, 1);
    std::unique_ptr<dist::gradient_reducer> reducer;
    if (job) {
        reducer = std::make_unique<dist::gradient_reducer>(*job, *model);
        trainer.on_gradients([&] { reducer->reduce(); });
    }
    trainer.step({batch});
    std::vector<torch::Tensor> flat;
    for (const auto& p : model->parameters())
        flat.push_back(p.detach().to(torch::kCPU, torch::kFloat64).reshape({-1}));
    return torch::cat(flat);
}

/// A rank of the data-parallel check: its half of the global batch, gradients averaged over the job.
int data_parallel_worker(const context& ctx, const dist::launch_environment& env)
{
    dist::process_group_options pg;
    pg.backend = ctx.o.data_parallel == "gloo" ? "gloo" : "nccl";
    pg.timeout = std::chrono::milliseconds(120000);
    auto job = dist::context::create(env, pg);
    const auto device = pg.backend == "nccl" ? job.device() : torch::Device(torch::kCPU);
    const auto b = ctx.o.train_batch;
    const auto mine = rows(global_batch(ctx, device), job.rank() * b, b);
    const auto w = step_weights(ctx, device, mine, &job);
    torch::save(w, ctx.o.dp_worker + "/weights.rank" + std::to_string(job.rank()) + ".pt");
    job.barrier();
    return 0;
}
#endif

gc::check_result check_data_parallel(const context& ctx, int argc, char** argv)
{
    gc::check_result r{"data_parallel", "a data-parallel step on 2 ranks (NCCL on 2+ GPUs) equals 1 process with the global batch"};
    const bool gloo = ctx.o.data_parallel == "gloo";
    r.add(std::string(ctx.cuda ? "cuda" : "cpu") + ".cuda_devices", ctx.cuda_devices);
    r.status = gc::outcome::skipped;
    if (ctx.o.data_parallel == "off") {
        r.reason = "--data-parallel off";
        return r;
    }
    if (!gloo && ctx.cuda_devices < 2) {
        r.reason = "this machine has " + std::to_string(ctx.cuda_devices) +
                   " CUDA device(s); NCCL data-parallel equality needs 2 or more";
        return r;
    }
#if VITA_GPU_CHECK_DATA_PARALLEL
    if (!gloo && !VITA_DISTRIBUTED_HAS_NCCL) {
        r.reason = std::to_string(ctx.cuda_devices) + " CUDA devices, but the runner was built without NCCL "
                   "(USE_C10D_NCCL; scripts/gpu-check.sh defines it where nvidia-smi counts 2 or more GPUs)";
        return r;
    }
    const auto device = gloo ? torch::Device(torch::kCPU) : ctx.device;
    const auto where = std::string(gloo ? "cpu.gloo." : "cuda.nccl.");
    const auto one = step_weights(ctx, device, global_batch(ctx, device), nullptr);

    // The 2 ranks: this program again, with the launcher's RANK, WORLD_SIZE, ... (apps/vita/launch.hpp).
    // The ranks' weights go to a temporary folder, not --out: at B+ they are 0.6 GB per rank.
    const auto dir = (std::filesystem::temp_directory_path() / ("vita_gpu_check_dp." + std::to_string(::getpid()))).string();
    std::filesystem::create_directories(dir);
    struct remove_at_exit
    {
        std::string path;
        ~remove_at_exit()
        {
            std::error_code ignored;
            std::filesystem::remove_all(path, ignored);
        }
    } cleanup{dir};
    std::vector<std::string> args(argv, argv + argc);
    args.insert(args.end(), {"--dp-worker", dir});
    if (gloo)
        args.insert(args.end(), {"--data-parallel", "gloo"});
    std::vector<char*> cargs;
    for (auto& a : args)
        cargs.push_back(a.data());
    cargs.push_back(nullptr);
    vita::app::launch_options l;
    l.grace = std::chrono::milliseconds(30000);
    const int rc = vita::app::run_workers(static_cast<int>(args.size()), cargs.data(), 2, l);
    if (rc != 0) {
        r.status = gc::outcome::failed;
        r.reason = "the 2-rank job exited with " + std::to_string(rc) + " (its ranks' messages are in run.log)";
        return r;
    }
    torch::Tensor w0, w1;
    torch::load(w0, dir + "/weights.rank0.pt");
    torch::load(w1, dir + "/weights.rank1.pt");
    torch::manual_seed(ctx.o.seed + 6);  // the initial weights of rank 0 (= those of the one process)
    vm::VitaModel initial(ctx.config.model);
    std::vector<torch::Tensor> flat;
    for (const auto& p : initial->parameters())
        flat.push_back(p.detach().to(torch::kFloat64).reshape({-1}));
    const double ranks = max_abs_diff(w0, w1), vs_one = max_abs_diff(w0, one) / max_abs(one);
    const double moved = max_abs_diff(one, torch::cat(flat));
    r.add(where + "ranks.max_abs_diff", ranks);
    r.add(where + "vs_one_process.relative", vs_one);
    r.add(where + "step.max_abs_change", moved);
    const bool ok = ranks == 0 && vs_one <= ctx.o.dp_tolerance && moved > 0;
    r.status = ok ? gc::outcome::passed : gc::outcome::failed;
    if (!ok)
        r.reason = "rank 0 vs rank 1: " + std::to_string(ranks) + " (expected 0); vs 1 process: " +
                   std::to_string(vs_one) + " (expected <= " + std::to_string(ctx.o.dp_tolerance) +
                   "); the step changed the weights by " + std::to_string(moved) + " (expected > 0)";
#else
    (void)argc;
    (void)argv;
    r.reason = "the runner was built without the data-parallel check (VITA_GPU_CHECK_NO_DATA_PARALLEL)";
#endif
    return r;
}

// ---------------------------------------------------------------------------------------------
// Driver
// ---------------------------------------------------------------------------------------------
std::vector<std::int64_t> parse_list(const std::string& flag, const std::string& v)
{
    std::vector<std::int64_t> out;
    std::stringstream in(v);
    std::string item;
    while (std::getline(in, item, ',')) {
        std::size_t used = 0;
        long long x = 0;
        try {
            x = std::stoll(item, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used == 0 || used != item.size() || x < 1)
            throw vita::argument_error("argument '" + flag + "' is '" + v + "'; expected positive integers, comma-separated");
        out.push_back(x);
    }
    if (out.empty())
        throw vita::argument_error("argument '" + flag + "' is empty; expected positive integers, comma-separated");
    return out;
}

options parse(int argc, char** argv)
{
    options o;
    for (int i = 0; i < argc; ++i)
        o.command += (i ? " " : "") + std::string(argv[i]);
    for (int i = 1; i < argc; ++i) {
        const std::string flag = argv[i];
        if (i + 1 >= argc)
            throw vita::argument_error("argument '" + flag + "' needs a value");
        const std::string v = argv[++i];
        const auto positive = [&] {
            const auto x = parse_list(flag, v);
            if (x.size() != 1)
                throw vita::argument_error("argument '" + flag + "' is '" + v + "'; expected one positive integer");
            return x.front();
        };
        if (flag == "--out")
            o.out = v;
        else if (flag == "--model")
            o.model = v;
        else if (flag == "--warmup")
            o.warmup = static_cast<int>(positive());
        else if (flag == "--iterations")
            o.iterations = static_cast<int>(positive());
        else if (flag == "--batches")
            o.batches = parse_list(flag, v);
        else if (flag == "--train-batch")
            o.train_batch = positive();
        else if (flag == "--sam2-size")
            o.sam2_size = positive();
        else if (flag == "--device-name")
            o.device_name = v;
        else if (flag == "--require-cuda")
            o.require_cuda = positive() != 0;
        else if (flag == "--data-parallel")
            o.data_parallel = v;
        else if (flag == "--dp-worker")
            o.dp_worker = v;
        else if (flag == "--seed")
            o.seed = static_cast<std::uint64_t>(positive());
        else
            throw vita::argument_error("argument '" + flag +
                                       "' is unknown; expected --out, --model, --warmup, --iterations, --batches, "
                                       "--train-batch, --sam2-size, --device-name, --require-cuda, --data-parallel or --seed");
    }
    if (o.out.empty())
        throw vita::argument_error("argument '--out' is missing; expected the folder for gpu-check.json and gpu-check.md");
    if (!o.data_parallel.empty() && o.data_parallel != "gloo" && o.data_parallel != "off")
        throw vita::argument_error("argument '--data-parallel' is '" + o.data_parallel + "'; expected 'gloo' or 'off'");
    if (o.model != "paper" && o.model != "micro")
        throw vita::argument_error("argument '--model' is '" + o.model + "'; expected 'paper' or 'micro'");
    return o;
}

std::string utc_now()
{
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return buf;
}

}  // namespace

int main(int argc, char** argv)
{
    context ctx;
    try {
        ctx.o = parse(argc, argv);
        ctx.config = ctx.o.model == "paper" ? vm::preset("a5-vita") : micro_config();
        if (ctx.o.sam2_size == 0)
            ctx.o.sam2_size = ctx.o.model == "paper" ? 1024 : ctx.config.model.image_size();
        ::mkdir(ctx.o.out.c_str(), 0755);
    } catch (const vita::error& e) {
        std::fprintf(stderr, "vita_gpu_check: %s\n", e.what());
        return 2;
    }
    ctx.cuda = torch::cuda::is_available();
    ctx.cuda_devices = ctx.cuda ? static_cast<int>(torch::cuda::device_count()) : 0;
    if (ctx.cuda)
        ctx.device = torch::Device(torch::kCUDA, 0);
    else
        ctx.no_cuda_reason = std::string("no CUDA device: LibTorch ") + TORCH_VERSION +
                             (at::hasCUDA() ? " has CUDA but sees no device" : " was built without CUDA");
    // fp32 means fp32: TF32 matrix units off for cuBLAS and cuDNN (the parity and fp32 figures).
    at::globalContext().setAllowTF32CuBLAS(false);
    at::globalContext().setAllowTF32CuDNN(false);

    gc::report rep;
    rep.date = utc_now();
    rep.torch_version = TORCH_VERSION;
    rep.cuda_devices = ctx.cuda_devices;
    rep.model = ctx.o.model == "paper" ? "paper: a5-vita, SAM2.1 Hiera-B+ at 512 (SAM2 path at " +
                                             std::to_string(ctx.o.sam2_size) + ")"
                                       : "micro: a5-vita on the micro Hiera trunk at 64, D = 32";
    rep.command = ctx.o.command;
    rep.device = "cpu only";
    if (ctx.cuda)  // the name needs the CUDA runtime's headers: the script passes nvidia-smi's
        rep.device = ctx.o.device_name.empty() ? "CUDA device 0" : ctx.o.device_name;

#if VITA_GPU_CHECK_DATA_PARALLEL
    if (!ctx.o.dp_worker.empty()) {  // a rank started by check 5
        try {
            const auto env = vita::nn::distributed::launch_environment::from_env();
            if (!env)
                throw vita::argument_error("argument '--dp-worker' is for the ranks that the data-parallel check starts");
            return data_parallel_worker(ctx, *env);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "vita_gpu_check data-parallel rank: %s\n", e.what());
            return 1;
        }
    }
#endif
    using check = std::function<gc::check_result(const context&)>;
    const std::vector<std::pair<std::string, check>> checks{
        {"parity", check_parity},
        {"bf16", check_bf16},
        {"inference", check_inference},
        {"training", check_training},
        {"data_parallel", [&](const context& c) { return check_data_parallel(c, argc, argv); }}};
    int status = 0;
    for (const auto& [id, run] : checks) {
        const auto t0 = std::chrono::steady_clock::now();
        gc::check_result r;
        try {
            r = run(ctx);
        } catch (const std::exception& e) {
            r.id = id;
            r.status = gc::outcome::error;
            r.reason = e.what();
            r.reason = r.reason.substr(0, r.reason.find('\n'));  // c10 errors append a backtrace
        }
        if (ctx.o.require_cuda && !ctx.cuda && r.status == gc::outcome::skipped) {
            r.status = gc::outcome::failed;  // a GPU machine whose LibTorch sees no GPU: the check did not run
            r.reason = "--require-cuda: " + r.reason;
        }
        const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::printf("vita_gpu_check: %-13s %-7s %6.1f s  %s\n", r.id.c_str(), gc::to_string(r.status), sec,
                    r.reason.c_str());
        std::fflush(stdout);
        if (r.status == gc::outcome::failed || r.status == gc::outcome::error)
            status = 1;
        rep.checks.push_back(std::move(r));
        gc::write_report(rep, ctx.o.out);  // after every check: a later crash leaves the earlier results
    }
    return status;
}
