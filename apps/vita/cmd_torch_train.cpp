// vita train: trains a ViTA variant (paper Sec. IV-B) on a data folder.
//   vita train --config C [--config C2 …] --data DIR --out RUN [--init sam2.pt] [--resume]
//              [--epochs N] [--max-steps N] [--batch-size N] [--device cpu|cuda[:i]] [--threads N] [--workers N]
// C: a preset or YAML file (config_file.hpp) holding the model keys, `train.*` and `augment.*`.
// DIR: the `vita synth` layout (train on the picked annotator's labels, validate on the
// evaluation labels) or a plain folder DIR/<split>/{images,labels[,depth]}. With geometric tokens,
// the slope/elevation pseudo-labels are computed once into DIR/<split>/pseudo-labels/ (the cache
// records the labeller's settings and refuses a mismatch).
// RUN: run.json (the merged configuration), metrics.jsonl (one JSON line per logged step and per
// validation), last.pt (every epoch, every train.checkpoint_every steps and on Ctrl-C), best.pt
// (best validation IoU of T at 0.5; the last epoch without a validation split), loss_curves.png.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include <vita/core/error.hpp>
#include <vita/cv/image_io.hpp>
#include <vita/cv/plot.hpp>
#include <vita/geometry/pseudo_labels.hpp>
#include <vita/data/order.hpp>
#include <vita/nn/checkpoint/load.hpp>
#include <vita/nn/distributed/context.hpp>
#include <vita/nn/distributed/gradient_reducer.hpp>
#include <vita/nn/distributed/launch_environment.hpp>
#include <vita/nn/training/checkpoint.hpp>
#include <vita/nn/training/samples_opencv.hpp>
#include <vita/nn/training/trainer.hpp>
#include <vita/nn/vita_model/checkpoint.hpp>
#include <vita/nn/vita_model/config.hpp>
#include <vita/nn/vita_model/parameters.hpp>
#include <vita/train/options.hpp>
#include <vita/train/shard.hpp>
#include <vita/version.hpp>

#include "commands.hpp"
#include "compute_threads.hpp"
#include "config_file.hpp"
#include "launch.hpp"
#include "numeric_option.hpp"
#include "registry.hpp"
#include "training_log.hpp"
#include "training_data.hpp"

namespace vita::app {
namespace {

namespace vn = nn::vita_model;
namespace vt = nn::training;
namespace dist = nn::distributed;
using nlohmann::json;

struct train_run
{
    std::vector<std::string> config;
    data_source data;
    std::string train_split = "train";
    std::string val_split = "val";
    std::string out;
    std::string init;
    bool resume = false;
    std::int64_t epochs = 0, max_steps = -1, batch_size = 0;
    std::string device = "cpu";
    int threads = 0;
    unsigned workers = 2;
    int nproc_per_node = 1;
    std::string dist_backend;  // empty: nccl on CUDA, gloo otherwise
    std::string dist_store = "tcp";
    double dist_timeout = 300;  // seconds
};

void train(const train_run& run)
{
    // Several processes: this one launches them (torchrun's conventions) and waits.
    const auto env = dist::launch_environment::from_env();
    if (!env && run.nproc_per_node > 1) {
        auto& args = program_arguments();
        if (run_workers(static_cast<int>(args.size()), args.data(), run.nproc_per_node) != 0)
            throw io_error("vita train: a worker process failed (the launcher's line above names it)");
        return;
    }
    const auto requested_device = parse_device(run.device);
    dist::process_group_options pg;
    pg.backend = !run.dist_backend.empty() ? run.dist_backend : requested_device.is_cuda() ? "nccl" : "gloo";
    pg.store = run.dist_store;
    pg.timeout = std::chrono::milliseconds(static_cast<std::int64_t>(run.dist_timeout * 1000));
    auto ctx = env ? dist::context::create(*env, pg) : dist::context::single();
    const bool main_rank = ctx.is_main();
    const auto world = static_cast<std::int64_t>(ctx.world_size());
    const auto device = requested_device.is_cuda() && env ? torch::Device(torch::kCUDA, static_cast<int>(env->local_rank))
                                                          : requested_device;
    // Rank 0 alone prints, logs and writes checkpoints.
    const auto say = [main_rank](const char* format, auto... args) {
        if (main_rank) {
            std::printf(format, args...);
            std::fflush(stdout);
        }
    };
    const std::filesystem::path out(run.out);
    const auto last = out / "last.pt", best = out / "best.pt", log = out / "metrics.jsonl", run_json = out / "run.json";
    std::vector<std::string> layers = run.config;
    key_values keys;
    if (run.resume) {
        if (!std::filesystem::exists(last))
            throw argument_error("argument '--resume': '" + last.string() + "' does not exist (nothing to resume)");
        std::ifstream in(run_json);
        const auto j = json::parse(in, nullptr, false);
        if (j.is_discarded() || !j.contains("keys"))
            throw io_error("'" + run_json.string() + "' is missing or not the run description that vita train writes");
        for (const auto& kv : j["keys"])
            keys.emplace_back(kv[0].get<std::string>(), kv[1].get<std::string>());
        if (!layers.empty())
            say("vita train: --resume uses the run's own configuration (%s); --config is ignored\n",
                run_json.string().c_str());
        layers = j["layers"].get<std::vector<std::string>>();
    } else {
        check_arg(!layers.empty(), "--config", "is required (a preset or a YAML file), unless --resume");
        if (std::filesystem::exists(last))
            throw argument_error("argument '--out': '" + out.string() + "' already holds a run (last.pt); pass --resume "
                                 "to continue it or choose another folder");
        keys = merge_layers(layers);
    }
    const auto source = describe_layers(layers);
    auto config = vn::config_from_key_values(with_prefix(with_prefix(keys, "train.", false), "augment.", false), source);
    if (!run.resume)
        config.name = read_vita_config(layers).name;
    auto options = run.resume ? vt::read_training_options(last.string())
                              : ::vita::train::train_options_from_key_values(keys, source);
    if (run.epochs > 0)
        options.epochs = run.epochs;
    if (run.max_steps >= 0)
        options.max_steps = run.max_steps;
    if (run.batch_size > 0 && !run.resume)
        options.batch_size = run.batch_size;
    options.validate(source);
    const auto augment = augment_from_keys(keys, static_cast<int>(config.model.image_size()), source);
    if (options.batch_size % (options.accumulate * world) != 0)
        throw argument_error(source + ": key 'train.batch_size' is " + std::to_string(options.batch_size) +
                             " but must be a multiple of accumulate x processes = " +
                             std::to_string(options.accumulate * world) + " (the batch is the global one)");
    if (run.threads > 0)
        at::set_num_threads(run.threads);

    // The data, validated before anything trains.
    const bool geometric = config.model.geometric_tokens() > 0 || config.model.aux_depth();
    auto prepare = [&](const std::string& split, bool evaluation) -> std::unique_ptr<data::dataset> {
        auto d = open_split(run.data, split, evaluation);
        say("vita train: checking %s (%zu samples)\n", split.c_str(), d->size());
        if (main_rank) {
            progress_bar bar("check " + split, d->size());
            data::validate(*d, geometric, advance(bar));
        }
        ctx.barrier();
        if (config.model.geometric_tokens() > 0) {
            if (!d->depth_kind())
                throw argument_error("data split '" + split + "' has no teacher depth, but configuration '" + config.name +
                                     "' has geometric tokens (their pseudo-labels come from the depth)");
            data::pseudo_label_cache cache(run.data.root / split / "pseudo-labels");  // the paper's labeller
            if (main_rank) {
                progress_bar pl("pseudo-labels " + split, d->size());
                cache.ensure(*d, 0, advance(pl));
            }
            ctx.barrier();  // the other ranks read what rank 0 computed
            d = data::with_pseudo_labels(std::move(d), std::move(cache));
        }
        return d;
    };
    auto train_set = prepare(run.train_split, false);
    std::unique_ptr<data::dataset> val_set;
    if (run.val_split != "none") {
        const bool has_val = run.data.is_synth() ? [&] {
            for (const auto& s : data::synth_splits(run.data.root))
                if (s == run.val_split)
                    return true;
            return false;
        }() : std::filesystem::is_directory(run.data.root / run.val_split);
        if (has_val)
            val_set = prepare(run.val_split, true);
        else
            say("vita train: no '%s' split: no validation, best.pt will be the last epoch\n", run.val_split.c_str());
    }

    // Each rank reads its strided shard of every epoch's order (vita::train::shard, padded), so the
    // j-th micro-batches of all ranks together are the j-th global micro-batch.
    const auto micro = static_cast<std::size_t>(options.batch_size / (options.accumulate * world));
    const auto rank = static_cast<std::size_t>(ctx.rank());
    data::loader_options lo;
    lo.batch_size = micro;
    lo.workers = run.workers;
    lo.seed = options.seed;
    data::loader load(*train_set, lo,
                      [augment](const data::sample& s, std::uint64_t seed) { return data::augment(s, augment, seed); });
    // Steps per epoch from the global batch, whatever the number of processes: the same schedule,
    // the same batches, and a checkpoint that resumes with another world size.
    const auto steps_per_epoch =
        static_cast<std::int64_t>(train_set->size() / (micro * static_cast<std::size_t>(world))) / options.accumulate;
    if (steps_per_epoch < 1)
        throw argument_error("data split '" + run.train_split + "' has " + std::to_string(train_set->size()) +
                             " samples, fewer than one batch of " + std::to_string(options.batch_size));

    // The model: random (seeded), from SAM2, or the run's last checkpoint.
    torch::manual_seed(options.seed);
    vn::VitaModel model(config.model);
    if (!run.init.empty() && !run.resume) {
        const auto report = vn::init_from_sam2(*model, nn::checkpoint::load_checkpoint(run.init), "checkpoint '" + run.init + "'");
        say("vita train: initialised from %s (%zu tensors used, %zu unused, %zu random)\n", run.init.c_str(),
            report.used.size(), report.unused.size(), report.random.size());
    }
    model->to(device);
    vt::Trainer trainer(model, config, options, steps_per_epoch);
    if (run.resume) {
        vt::load_training_checkpoint(last.string(), trainer);
        const auto& p = trainer.progress();
        if (main_rank && val_set && p.best_epoch == p.epoch && p.batch_in_epoch == 0)
            vt::save_training_checkpoint(best.string(), trainer);  // last.pt ends the best epoch: best.pt may be missing
        if (main_rank)
            truncate_log(log, trainer.progress().step);
        say("vita train: resumed %s at epoch %lld, step %lld\n", last.string().c_str(),
            static_cast<long long>(trainer.progress().epoch + 1), static_cast<long long>(trainer.progress().step));
    } else if (main_rank) {
        std::filesystem::create_directories(out);
        json j{{"vita_version", version_string}, {"layers", layers}, {"keys", json::array()},
               {"data", run.data.root.string()}, {"device", run.device}};
        for (const auto& kv : keys)
            j["keys"].push_back({kv.first, kv.second});
        for (const auto& kv : ::vita::train::to_key_values(options))
            j["train_options"][kv.first] = kv.second;
        std::ofstream(run_json) << j.dump(2) << '\n';
        std::ofstream(log, std::ios::trunc);
    }

    ctx.broadcast(*model);  // every rank starts from rank 0's weights
    dist::gradient_reducer reducer(ctx, *model);
    if (world > 1)
        trainer.on_gradients([&reducer] { reducer.reduce(); });
    const auto planned = options.max_steps > 0 ? std::min(options.max_steps, options.epochs * steps_per_epoch)
                                               : options.epochs * steps_per_epoch;
    say("vita train: %s, %lld inference parameters, %zu training images, batch %lld (%lld x %lld processes x %zu), "
        "%lld steps/epoch, %lld epochs, %lld steps, on %s\n",
        config.name.c_str(), static_cast<long long>(vn::inference_parameters(*model)), train_set->size(),
        static_cast<long long>(options.batch_size), static_cast<long long>(options.accumulate),
        static_cast<long long>(world), micro, static_cast<long long>(steps_per_epoch),
        static_cast<long long>(options.epochs), static_cast<long long>(planned), run.device.c_str());
    say("vita train: threads: %s\n", compute_threads().c_str());
    if (world > 1)
        say("vita train: rank 0 of %lld (%s), gradients all-reduced in %zu buckets, %zu bytes per step\n",
            static_cast<long long>(world), ctx.backend().c_str(), reducer.bucket_count(), reducer.bytes_per_step());
    catch_interrupt();
    std::ofstream metrics;
    if (main_rank)
        metrics.open(log, std::ios::app);
    const auto t0 = std::chrono::steady_clock::now();
    const auto start_step = trainer.progress().step;
    std::int64_t images = 0;
    const auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
    const auto validate = [&] {  // true when the epoch's T IoU is the best so far
        if (!val_set)
            return false;
        // Each rank evaluates every world-th sample; the confusion counts are summed, so IoU,
        // precision and recall are exact; AP would need the histograms and is left out (−1).
        std::vector<std::size_t> mine;
        for (std::size_t i = rank; i < val_set->size(); i += static_cast<std::size_t>(world))
            mine.push_back(i);
        auto s = evaluate_dataset(model, config, *val_set, device, std::max<std::size_t>(micro, 1), run.workers, false, 0,
                                  {}, &mine);
        if (world > 1) {
            auto& c = s.traversability.counts;
            std::vector<torch::Tensor> sums{torch::tensor({c.tp, c.fp, c.fn, c.tn, s.images}, torch::kInt64)};
            ctx.all_reduce_sum(sums);
            const auto v = sums[0];
            c = {v[0].item<std::int64_t>(), v[1].item<std::int64_t>(), v[2].item<std::int64_t>(), v[3].item<std::int64_t>()};
            s.images = v[4].item<std::int64_t>();
            s.traversability.iou = c.iou(metrics::zero_division::zero);
            s.traversability.precision = c.precision(metrics::zero_division::zero);
            s.traversability.recall = c.recall(metrics::zero_division::zero);
            s.traversability.ap = -1;
        }
        const auto& t = s.traversability;
        const bool improved = t.iou > trainer.progress().best_iou;
        if (improved) {
            trainer.progress().best_iou = t.iou;
            trainer.progress().best_epoch = trainer.progress().epoch;
        }
        say("  validation after epoch %lld: IoU %.4f  precision %.4f  recall %.4f  AP %.4f (T at 0.5, %lld images)%s\n",
            static_cast<long long>(trainer.progress().epoch), t.iou, t.precision, t.recall, t.ap,
            static_cast<long long>(s.images), improved ? "  best" : "");
        if (main_rank)
            metrics << json{{"step", trainer.progress().step}, {"epoch", trainer.progress().epoch},
                        {"validation", {{"iou", t.iou}, {"precision", t.precision}, {"recall", t.recall}, {"ap", t.ap}}}}
                       .dump()
                << std::endl;
        return improved;
    };
    const auto checkpoint = [&] {
        if (main_rank)
            vt::save_training_checkpoint(last.string(), trainer);
    };

    while (!trainer.finished()) {
        const auto epoch = trainer.progress().epoch;
        const auto skip = static_cast<std::size_t>(trainer.progress().batch_in_epoch * options.accumulate);
        if (world == 1)
            load.start_epoch(static_cast<std::uint64_t>(epoch), skip);
        else
            load.start_epoch(::vita::train::shard(data::epoch_order(train_set->size(), options.seed,
                                                                    static_cast<std::uint64_t>(epoch), true),
                                                  rank, static_cast<std::size_t>(world)),
                             static_cast<std::uint64_t>(epoch), skip);
        while (!trainer.finished() && trainer.progress().batch_in_epoch < steps_per_epoch) {
            std::vector<vt::VitaBatch> micro_batches;
            for (std::int64_t a = 0; a < options.accumulate; ++a) {
                auto batch = load.next();
                if (!batch)
                    throw io_error("the data loader ended the epoch early");
                images += static_cast<std::int64_t>(batch->size()) * world;
                micro_batches.push_back(vt::to_batch(*batch, config.model.image_size(), device));
            }
            const auto r = trainer.step(micro_batches);
            const auto step = trainer.progress().step;
            if (step % options.log_every == 0 || step == planned) {
                const double secs = seconds();
                const double rate = images / std::max(secs, 1e-9);
                const double eta = (planned - step) * secs / std::max<std::int64_t>(step - start_step, 1);
                std::string tokens;
                for (double v : r.semantic_per_token) {
                    char b[16];
                    std::snprintf(b, sizeof b, "%s%.3f", tokens.empty() ? "" : "/", v);
                    tokens += b;
                }
                say("epoch %lld/%lld step %lld/%lld | L %.4f  sem %.4f (%s)  geo %.4f (slope %.4f elev %.4f)  "
                    "distill %.4f | lr x%.3f | %.1f img/s | ETA %s\n",
                    static_cast<long long>(epoch + 1), static_cast<long long>(options.epochs), static_cast<long long>(step),
                    static_cast<long long>(planned), r.total, r.semantic, tokens.c_str(), r.geometric, r.slope, r.elev,
                    r.distill, r.lr_factor, rate, format_duration(eta).c_str());
                json lr;
                for (const auto& g : trainer.optimizer().groups())
                    lr[g.name] = g.lr * r.lr_factor;
                if (main_rank)
                    metrics << json{{"step", step},
                                {"epoch", epoch + 1},
                                {"loss",
                                 {{"total", r.total}, {"L_sem", r.semantic}, {"L_sem_per_token", r.semantic_per_token},
                                  {"L_geo", r.geometric}, {"L_slope", r.slope}, {"L_elev", r.elev},
                                  {"L_distill", r.distill}}},
                                {"grad_norm", r.grad_norm},
                                {"lr", lr},
                                {"images_per_second", rate}}
                               .dump()
                        << std::endl;
            }
            if (options.checkpoint_every > 0 && step % options.checkpoint_every == 0)
                checkpoint();
            if (interrupt_requested()) {
                checkpoint();
                say("vita train: interrupted at step %lld; checkpoint %s written; continue with --resume\n",
                    static_cast<long long>(step), last.string().c_str());
                std::_Exit(130);
            }
        }
        bool improved = false;
        if (trainer.progress().batch_in_epoch >= steps_per_epoch) {
            trainer.end_epoch();
            improved = validate();
        }
        // last.pt before best.pt, from the same state: a run killed between the two writes resumes
        // (and then rewrites best.pt, see --resume above)
        checkpoint();  // the epoch's end, or max_steps reached mid-epoch
        if (improved && main_rank)
            vt::save_training_checkpoint(best.string(), trainer);
    }
    if (!main_rank)
        return;
    if (!val_set || !std::filesystem::exists(best))
        std::filesystem::copy_file(last, best, std::filesystem::copy_options::overwrite_existing);
    metrics.close();
    plot_losses(log, out / "loss_curves.png", {"total", "L_sem", "L_geo", "L_distill"});
    std::printf("vita train: %s done in %s (%lld steps, %.1f img/s); best validation IoU %.4f (epoch %lld); %s, %s\n",
                config.name.c_str(), format_duration(seconds()).c_str(), static_cast<long long>(trainer.progress().step),
                images / std::max(seconds(), 1e-9), trainer.progress().best_iou,
                static_cast<long long>(trainer.progress().best_epoch), best.string().c_str(),
                (out / "loss_curves.png").string().c_str());
}

void add_train(CLI::App& parent)
{
    auto run = std::make_shared<train_run>();
    auto* cmd = parent.add_subcommand("train", command_description("train"));
    cmd->footer(
        "Configuration keys: the model keys of `vita model info`, train.* (epochs 10, batch_size 4, accumulate 1, "
        "lr.encoder 1e-5, lr.decoder 5e-6, lr.geometric 5e-4, weight_decay 0.1, grad_clip 0.1, warmup_steps 0, "
        "final_lr_ratio 0, beta1 0.9, beta2 0.999, adam_eps 1e-8, seed 0, log_every 10, checkpoint_every 0, "
        "precision auto) and augment.* (flip, rotation_deg, shear_deg, brightness, contrast, saturation, hue, "
        "grayscale). Output in --out: run.json, metrics.jsonl, last.pt, best.pt, loss_curves.png. Ctrl-C writes "
        "last.pt and exits with status 130; --resume continues from last.pt.");
    cmd->add_option("--config", run->config, "a preset or a YAML file; repeat to layer files (later keys win)");
    cmd->add_option("--data", run->data.root, "the data folder (vita synth layout, or <split>/images,labels,depth)")
        ->required();
    cmd->add_option("--train-split", run->train_split, "the training split")->capture_default_str();
    cmd->add_option("--val-split", run->val_split, "the validation split ('none': no validation)")->capture_default_str();
    cmd->add_option("--label-encoding", run->data.label_encoding,
                    "plain folders: label PNG values: binary_0_1, binary_0_255 or a class-map JSON file (as vita data check --labels)")
        ->capture_default_str();
    cmd->add_option("--depth-kind", run->data.depth_kind, "plain folders: the teacher depth's kind")
        ->capture_default_str()
        ->check(CLI::IsMember({"inverse_depth", "depth"}));
    cmd->add_option("--out", run->out, "the run folder")->required();
    cmd->add_option("--init", run->init, "an official SAM2 checkpoint to initialise from")->check(CLI::ExistingFile);
    cmd->add_flag("--resume", run->resume, "continue the run in --out from its last.pt");
    cmd->add_option("--epochs", run->epochs, "override train.epochs")->check(vita::app::greater_than(0));
    cmd->add_option("--max-steps", run->max_steps, "override train.max_steps (0: all epochs)")
        ->check(vita::app::at_least(0));
    cmd->add_option("--batch-size", run->batch_size, "override train.batch_size (global)")
        ->check(vita::app::greater_than(0));
    cmd->add_option("--device", run->device, "cpu, cuda or cuda:<i>")->capture_default_str();
    cmd->add_option("--threads", run->threads, "intra-op threads (0: LibTorch's default)")
        ->check(vita::app::at_least(0));
    cmd->add_option("--workers", run->workers, "data loader threads")->capture_default_str()
        ->check(vita::app::greater_than(0));
    cmd->add_option("--nproc-per-node", run->nproc_per_node,
                    "data-parallel worker processes on this machine (torchrun's environment; each rank a shard of every "
                    "epoch, gradients all-reduced; several machines: start each rank with RANK, WORLD_SIZE, LOCAL_RANK, "
                    "MASTER_ADDR, MASTER_PORT set, see docs/distributed.md)")
        ->capture_default_str()
        ->check(vita::app::in_interval({1}, {256}));
    cmd->add_option("--dist-backend", run->dist_backend, "gloo or nccl (default: nccl on CUDA, gloo otherwise)")
        ->check(CLI::IsMember({"gloo", "nccl"}));
    cmd->add_option("--dist-store", run->dist_store, "rendezvous: tcp (MASTER_ADDR:MASTER_PORT) or file:<path>")
        ->capture_default_str();
    cmd->add_option("--dist-timeout", run->dist_timeout, "seconds a collective waits for a slow or dead rank")
        ->capture_default_str()
        ->check(vita::app::greater_than(0));
    cmd->callback([run] { train(*run); });
}

}  // namespace

static const registrar registered_train{"train", &add_train};

}  // namespace vita::app
