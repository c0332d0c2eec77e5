// `vita pseudo-labels`: geometric pseudo-labels (ViTA Sec. III-E) for a folder of depth maps and
// label masks: slope and elevation risk maps, a validity mask and optional preview panels.
// Images are labelled in parallel, skipped when their outputs exist (every output is written
// under a temporary name and renamed, so one that exists is complete), split with --shard i/n,
// and a failing image stops the batch (--on-error stop) or, when its cause lies in the image's
// content (no ground, no valid depth), is skipped and counted by cause (--on-error skip).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <map>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <vita/core/error.hpp>
#include <vita/cv/pseudo_label_files.hpp>
#include <vita/geometry/pseudo_labels.hpp>
#include <vita/version.hpp>

#include "commands.hpp"
#include "numeric_option.hpp"
#include "parallel.hpp"
#include "progress.hpp"
#include "registry.hpp"

namespace {

namespace fs = std::filesystem;
namespace geo = vita::geometry;
using nlohmann::json;

struct pseudo_label_args
{
    std::string depth_dir, labels_dir, images_dir, out_dir, class_map;
    std::string depth_kind, coordinates = "unit", plane_fit = "lsq", border = "one-sided", occlusion = "one-sided",
                            scale = "median", format = "npy", shard = "0/1", on_error = "stop", depth_quantum = "auto";
    double depth_scale = 1.0, beta = 3.0, edge_ratio = 2.0, jump_quanta = 2.0;
    int irls_iterations = 10;
    std::vector<double> intrinsics, fallback;
    bool preview = false, overwrite = false;
    unsigned threads = 0;
};

/// "i/n" → (i, n) with 0 ≤ i < n.
std::pair<std::size_t, std::size_t> parse_shard(const std::string& s)
{
    const auto slash = s.find('/');
    std::size_t i = 0, n = 0;
    try {
        if (slash == std::string::npos || s.find('-') != std::string::npos)
            throw std::invalid_argument(s);
        i = std::stoul(s.substr(0, slash));
        n = std::stoul(s.substr(slash + 1));
    } catch (const std::exception&) {
        throw CLI::ValidationError("--shard", "must read i/n (e.g. 0/4), got '" + s + "'");
    }
    if (n == 0 || i >= n)
        throw CLI::ValidationError("--shard", "i/n needs 0 <= i < n, got '" + s + "'");
    return {i, n};
}

/// The class ids listed as traversable in a JSON file `{"traversable": [1, 4, 7]}`.
std::vector<std::int64_t> read_class_map(const std::string& path)
{
    std::ifstream in(path);
    if (!in)
        throw vita::io_error("cannot open class map '" + path + "'");
    json j;
    try {
        in >> j;
        return j.at("traversable").get<std::vector<std::int64_t>>();
    } catch (const json::exception& e) {
        throw vita::io_error("class map '" + path + "' must read {\"traversable\": [class ids]}: " + e.what());
    }
}

std::optional<std::string> first_existing(const fs::path& dir, const std::string& stem,
                                          std::initializer_list<const char*> extensions)
{
    for (const char* ext : extensions) {
        const fs::path p = dir / (stem + ext);
        if (fs::is_regular_file(p))
            return p.string();
    }
    return std::nullopt;
}

struct failed_image
{
    std::string stem, reason;
};

/// The name of the cause of `e` when it lies in one image's content, which `--on-error skip`
/// skips (no ground to fit, no valid depth); none for every other error (a corrupt or missing
/// file, a mask of another size, an unwritable output), which stops the batch in either mode.
std::optional<std::string> skippable_cause(const std::exception& e)
{
    if (dynamic_cast<const vita::empty_traversable_error*>(&e))
        return "empty traversable mask";
    if (dynamic_cast<const vita::degenerate_ground_plane_error*>(&e))
        return "degenerate ground plane";
    if (dynamic_cast<const vita::no_valid_depth_error*>(&e))
        return "no valid depth";
    return std::nullopt;
}

template <class Labeler>
void run_batch(const pseudo_label_args& a, Labeler labeler, const vita::cv::pseudo_label_file_options& files)
{
    labeler.input = a.depth_kind == "depth" ? geo::depth_kind::depth : geo::depth_kind::inverse_depth;
    labeler.projection = [&] {
        if constexpr (std::is_same_v<decltype(labeler.projection), geo::pinhole>)
            return geo::pinhole{a.intrinsics[0], a.intrinsics[1], a.intrinsics[2], a.intrinsics[3]};
        else
            return geo::pseudo_3d{a.coordinates == "pixel" ? geo::coordinates::pixel : geo::coordinates::unit};
    }();
    if constexpr (std::is_same_v<decltype(labeler.plane_fit), geo::irls>)
        labeler.plane_fit.iterations = a.irls_iterations;
    labeler.scale = a.scale == "none" ? geo::scale_rule::none : geo::scale_rule::median;
    labeler.stencil.at_border = a.border == "invalid" ? geo::border::invalid : geo::border::one_sided;
    labeler.stencil.at_edges = a.occlusion == "keep"      ? geo::occlusion::keep
                               : a.occlusion == "invalid" ? geo::occlusion::invalid
                                                          : geo::occlusion::one_sided;
    labeler.stencil.edge_ratio = a.edge_ratio;
    labeler.stencil.jump_quanta = a.jump_quanta;
    labeler.depth_quantum = a.depth_quantum == "auto" ? std::nullopt : std::optional<double>(std::stod(a.depth_quantum));
    labeler.beta = a.beta;
    if (!a.fallback.empty())
        labeler.fallback = geo::prior_region{a.fallback[0], a.fallback[1]};

    // The jobs: every .npy/.png depth map, sorted by name, this shard's share.
    std::vector<std::string> stems;
    for (const auto& e : fs::directory_iterator(a.depth_dir))
        if (e.is_regular_file() && (e.path().extension() == ".npy" || e.path().extension() == ".png"))
            stems.push_back(e.path().filename().string());
    std::sort(stems.begin(), stems.end());
    const auto [shard, shards] = parse_shard(a.shard);
    std::vector<vita::cv::pseudo_label_job> jobs;
    std::vector<failed_image> failures;
    for (std::size_t k = 0; k < stems.size(); ++k) {
        if (k % shards != shard)
            continue;
        const fs::path file(stems[k]);
        const std::string stem = file.stem().string();
        if (k > 0 && fs::path(stems[k - 1]).stem() == stem) {
            failures.push_back({stem, "two depth maps share this name (" + stems[k - 1] + ", " + stems[k] + ")"});
            continue;
        }
        vita::cv::pseudo_label_job job{stem, (fs::path(a.depth_dir) / file).string(), "", "", a.out_dir};
        if (const auto label = first_existing(a.labels_dir, stem, {".png", ".npy"}))
            job.label_path = *label;
        if (!a.images_dir.empty())
            if (const auto image = first_existing(a.images_dir, stem, {".png", ".jpg", ".jpeg"}))
                job.image_path = *image;
        jobs.push_back(std::move(job));
    }

    const std::size_t listed = jobs.size() + failures.size();
    fs::create_directories(a.out_dir);
    std::mutex mutex;
    std::int64_t pixels = 0, valid_pixels = 0, fallbacks = 0, labelled = 0, skipped = 0, not_started = 0;
    std::vector<failed_image> skipped_on_error;            // reason = the message
    std::map<std::string, std::int64_t> skipped_by_cause;  // cause name -> images
    const bool skip_content_errors = a.on_error == "skip";
    std::atomic<bool> stop{!failures.empty()};  // a failure that is not skipped: start no more images
    vita::app::progress_bar progress("pseudo-labels", jobs.size());
    vita::app::parallel_for(jobs.size(), a.threads, [&](std::size_t k) {
        const auto& job = jobs[k];
        if (stop) {
            std::lock_guard<std::mutex> lock(mutex);
            ++not_started;
            progress.advance();
            return;
        }
        std::optional<failed_image> failed;
        std::optional<std::string> cause;
        vita::cv::pseudo_label_file_summary s;
        bool done = false;
        try {
            const auto outputs = vita::cv::pseudo_label_outputs(job, files);
            done = !a.overwrite &&
                   std::all_of(outputs.begin(), outputs.end(), [](const auto& p) { return fs::is_regular_file(p); });
            if (!done) {
                if (job.label_path.empty())
                    throw vita::io_error("no label mask " + job.stem + ".png or .npy in '" + a.labels_dir + "'");
                s = vita::cv::label_files(labeler, job, files);
            }
        } catch (const std::exception& e) {
            std::string what = e.what();
            if (what.rfind("vita: ", 0) == 0)
                what.erase(0, 6);
            failed = failed_image{job.stem, "depth map '" + job.depth_path + "': " + what};
            if (skip_content_errors)
                cause = skippable_cause(e);
        }
        {
            std::lock_guard<std::mutex> lock(mutex);
            if (failed && cause) {
                skipped_on_error.push_back(*failed);
                ++skipped_by_cause[*cause];
            } else if (failed) {
                failures.push_back(*failed);
                stop = true;
            } else if (done)
                ++skipped;
            else {
                ++labelled;
                pixels += s.pixels;
                valid_pixels += s.valid_pixels;
                fallbacks += s.used_fallback;
            }
        }
        progress.advance();
    });

    const double seconds = progress.elapsed_seconds();
    const double invalid_share = pixels ? 1.0 - static_cast<double>(valid_pixels) / static_cast<double>(pixels) : 0.0;
    const auto by_stem = [](const auto& x, const auto& y) { return x.stem < y.stem; };
    std::sort(failures.begin(), failures.end(), by_stem);
    std::sort(skipped_on_error.begin(), skipped_on_error.end(), by_stem);
    std::printf("vita pseudo-labels: %zu images in shard %zu/%zu: %lld labelled, %lld skipped (outputs exist), "
                "%zu skipped on error, %zu failed, %lld not started; %.2f s, %.1f labelled/s\n",
                listed, shard, shards, static_cast<long long>(labelled), static_cast<long long>(skipped),
                skipped_on_error.size(), failures.size(), static_cast<long long>(not_started), seconds,
                seconds > 0 ? static_cast<double>(labelled) / seconds : 0.0);
    std::printf("invalid pixels: %.3f%% of %lld; ground plane from the fallback region: %lld images\n",
                100.0 * invalid_share, static_cast<long long>(pixels), static_cast<long long>(fallbacks));
    if (!skipped_on_error.empty()) {
        // "skipped 3: empty traversable mask 2, degenerate ground plane 1", causes by name
        std::string counts;
        for (const auto& [name, n] : skipped_by_cause)
            counts += (counts.empty() ? "" : ", ") + name + " " + std::to_string(n);
        std::printf("skipped %zu: %s\n", skipped_on_error.size(), counts.c_str());
    }
    for (const auto& f : skipped_on_error)
        std::printf("skipped %s: %s\n", f.stem.c_str(), f.reason.c_str());
    for (const auto& f : failures)
        std::printf("failed %s: %s\n", f.stem.c_str(), f.reason.c_str());

    json summary{{"vita_version", vita::version_string},
                 {"shard", a.shard},
                 {"labelled", labelled},
                 {"skipped", skipped},
                 {"skipped_on_error", json::object()},
                 {"skipped_images", json::array()},
                 {"failed", json::array()},
                 {"not_started", not_started},
                 {"pixels", pixels},
                 {"invalid_pixel_share", invalid_share},
                 {"fallback_images", fallbacks},
                 {"seconds", seconds}};
    for (const auto& [name, n] : skipped_by_cause)
        summary["skipped_on_error"][name] = n;
    for (const auto& f : skipped_on_error)
        summary["skipped_images"].push_back({{"stem", f.stem}, {"reason", f.reason}});
    for (const auto& f : failures)
        summary["failed"].push_back({{"stem", f.stem}, {"reason", f.reason}});
    const std::string summary_path = a.out_dir + "/pseudo_labels_summary_" + std::to_string(shard) + "_of_" +
                                     std::to_string(shards) + ".json";
    std::ofstream(summary_path) << summary.dump(2) << '\n';
    if (!failures.empty())
        throw std::runtime_error("stopped on image " + failures.front().stem + ": " + failures.front().reason + " (" +
                                 std::to_string(failures.size()) + " failed, " + std::to_string(not_started) +
                                 " not started; a rerun resumes)");
}

/// The option values that CLI11's validators cannot check alone, as usage errors (status 2)
/// before any image is read: the shard, the intrinsics and the fallback region.
void check_usage(const pseudo_label_args& a)
{
    parse_shard(a.shard);
    if (!a.intrinsics.empty()) {
        if (a.intrinsics.size() != 4)
            throw CLI::ValidationError("--intrinsics", "needs four values fx,fy,cx,cy");
        if (!(a.intrinsics[0] > 0 && a.intrinsics[1] > 0 && std::isfinite(a.intrinsics[0]) &&
              std::isfinite(a.intrinsics[1]) && std::isfinite(a.intrinsics[2]) && std::isfinite(a.intrinsics[3])))
            throw CLI::ValidationError("--intrinsics", "fx and fy must be > 0 and all four finite");
    }
    if (!a.fallback.empty()) {
        if (a.fallback.size() != 2)
            throw CLI::ValidationError("--fallback-prior", "needs two values height,width (fractions of the image)");
        for (const double f : a.fallback)
            if (!(f > 0 && f <= 1))
                throw CLI::ValidationError("--fallback-prior", "height and width must lie in (0, 1], got " +
                                                                   std::to_string(f));
    }
}

void run_pseudo_labels(const pseudo_label_args& a)
{
    check_usage(a);
    vita::cv::pseudo_label_file_options files;
    files.depth_scale = a.depth_scale;
    files.format = a.format == "png16" ? vita::cv::risk_format::png16 : vita::cv::risk_format::npy;
    files.preview = a.preview;
    if (!a.class_map.empty())
        files.traversable_classes = read_class_map(a.class_map);
    const bool metric = !a.intrinsics.empty();
    const bool robust = a.plane_fit == "irls";
    if (metric && robust)
        run_batch(a, geo::pseudo_labeler<geo::pinhole, geo::irls>{}, files);
    else if (metric)
        run_batch(a, geo::pseudo_labeler<geo::pinhole, geo::least_squares>{}, files);
    else if (robust)
        run_batch(a, geo::pseudo_labeler<geo::pseudo_3d, geo::irls>{}, files);
    else
        run_batch(a, geo::pseudo_labeler<geo::pseudo_3d, geo::least_squares>{}, files);
}

void add_pseudo_labels(CLI::App& parent)
{
    auto args = std::make_shared<pseudo_label_args>();
    auto* cmd = parent.add_subcommand("pseudo-labels", vita::app::command_description("pseudo-labels"));
    auto& a = *args;
    cmd->add_option("--depth", a.depth_dir, "Folder of depth maps: float .npy (H, W) or 16-bit .png")
        ->required()->check(CLI::ExistingDirectory);
    cmd->add_option("--labels", a.labels_dir, "Folder of masks <stem>.png/.npy: binary (non-zero = traversable) or class ids")
        ->required()->check(CLI::ExistingDirectory);
    cmd->add_option("--out", a.out_dir, "Output folder (created)")->required();
    cmd->add_option("--images", a.images_dir, "Folder of RGB images <stem>.png/.jpg shown in the preview")
        ->check(CLI::ExistingDirectory);
    cmd->add_option("--depth-kind", a.depth_kind,
                    "What the maps hold, no default: 'depth' (metric or relative z, converted to 1/z) or "
                    "'inverse_depth' (disparity, e.g. Depth Anything relative models). Read depth as inverse depth "
                    "and flat ground is fitted in depth space, where it is not a plane: false elevation risk")
        ->required()->check(CLI::IsMember({"depth", "inverse_depth"}));
    cmd->add_option("--depth-scale", a.depth_scale, "16-bit PNG depth: stored value x scale (0.001 for mm to m)")->capture_default_str()
        ->check(vita::app::greater_than(0));
    cmd->add_option("--class-map", a.class_map, "JSON {\"traversable\": [ids]}: masks hold class ids (default: binary)")
        ->check(CLI::ExistingFile);
    cmd->add_option("--coordinates", a.coordinates,
                    "u, v of the pseudo-3D points: 'unit' (longer side spans [0, 1]; resolution-independent slope) or "
                    "'pixel' (the literal reading; slope vanishes as 1/resolution^2)")->capture_default_str()
        ->check(CLI::IsMember({"unit", "pixel"}));
    cmd->add_option("--intrinsics", a.intrinsics,
                    "fx,fy,cx,cy in pixels: metric back-projection instead of pseudo-3D points (needs depth up to scale)")
        ->delimiter(',')->expected(4);
    cmd->add_option("--plane-fit", a.plane_fit,
                    "'lsq' (least squares = the paper's SVD) or 'irls' (Tukey IRLS, robust to mislabelled pixels)")->capture_default_str()
        ->check(CLI::IsMember({"lsq", "irls"}));
    cmd->add_option("--irls-iterations", a.irls_iterations, "IRLS iterations")->capture_default_str()
        ->check(vita::app::in_interval({1}, {1000}));
    cmd->add_option("--scale", a.scale,
                    "'median' (divide inverse depth by its median: scale-free h and beta) or 'none' (metric depth with "
                    "--intrinsics: h in the depth's unit)")->capture_default_str()
        ->check(CLI::IsMember({"median", "none"}));
    cmd->add_option("--border", a.border,
                    "Stencil where a neighbour is missing (image border, invalid depth): 'one-sided' or 'invalid'")->capture_default_str()
        ->check(CLI::IsMember({"one-sided", "invalid"}));
    cmd->add_option("--occlusion", a.occlusion,
                    "At depth jumps: 'one-sided' (the pixel's own side; no slope spikes on ground next to obstacles), "
                    "'keep' (the paper's central differences) or 'invalid'")->capture_default_str()
        ->check(CLI::IsMember({"one-sided", "keep", "invalid"}));
    cmd->add_option("--edge-ratio", a.edge_ratio, "One-sided differences longer than this factor mark a depth jump")->capture_default_str()
        ->check(vita::app::greater_than(1));
    cmd->add_option("--depth-quantum", a.depth_quantum,
                    "Grid step of the depth maps in their unit after --depth-scale (0.001 for metres on a millimetre grid), "
                    "0 for none, or 'auto': the smallest non-zero step between neighbours of each map")->capture_default_str()
        ->check(CLI::Validator(
            [](std::string& v) {
                std::size_t end = 0;
                try {
                    if (v == "auto" || (std::stod(v, &end) >= 0 && std::stod(v) < 1e300 && end == v.size()))
                        return std::string();
                } catch (const std::exception&) {
                }
                return "'" + v + "' is neither 'auto' nor a number >= 0";
            },
            "auto|Q>=0"));
    cmd->add_option("--jump-quanta", a.jump_quanta,
                    "A depth jump must also bend the inverse depth by more than this many depth quanta (0: --edge-ratio alone)")
        ->capture_default_str()->check(vita::app::at_least(0));
    cmd->add_option("--beta", a.beta, "Elevation sensitivity beta of g = 1 - exp(-beta h) (paper: 3)")->capture_default_str()
        ->check(vita::app::greater_than(0));
    cmd->add_option("--fallback-prior", a.fallback,
                    "height,width fractions of a bottom-centre region to fit the ground to when the mask gives no plane "
                    "(default: such an image fails)")
        ->delimiter(',')->expected(2);
    cmd->add_option("--format", a.format, "Risk maps as 'npy' (float32) or 'png16' (round(risk*65535))")->capture_default_str()
        ->check(CLI::IsMember({"npy", "png16"}));
    cmd->add_flag("--preview", a.preview, "Also write <stem>_preview.png: image, depth, slope, elevation, validity");
    cmd->add_flag("--overwrite", a.overwrite, "Relabel images whose outputs exist (default: skip them)");
    cmd->add_option("--shard", a.shard, "Label only shard i of n: images k with k mod n == i, by sorted name")->capture_default_str();
    cmd->add_option("--threads", a.threads, "Worker threads (0 = all cores)")->capture_default_str()
        ->check(vita::app::at_least(0));
    cmd->add_option("--on-error", a.on_error,
                    "An image that fails: 'stop' (start no more images, exit 1 naming it) or 'skip' when the cause "
                    "lies in its content (empty traversable mask, degenerate ground plane, no valid depth; counted "
                    "by cause in the summary). A corrupt or missing file, a mask of another size or an unwritable "
                    "output stops in either mode")->capture_default_str()
        ->check(CLI::IsMember({"stop", "skip"}));
    cmd->callback([args] { run_pseudo_labels(*args); });
}

const vita::app::registrar registered_pseudo_labels{"pseudo-labels", &add_pseudo_labels};

}  // namespace
