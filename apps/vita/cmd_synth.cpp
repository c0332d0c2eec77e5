// `vita synth`: writes a dataset of the procedural off-road world (include/vita/synth/) with
// per-split folders, a JSON manifest of every generator parameter, the class table and a
// contact sheet. Scenes are generated in parallel; the output is the same for any thread count.
#include <cmath>
#include <limits>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <vita/synth/dataset.hpp>
#include <vita/version.hpp>

#include "commands.hpp"
#include "numeric_option.hpp"
#include "parallel.hpp"
#include "progress.hpp"
#include "registry.hpp"
#include "synth_evaluate.hpp"
#include "synth_io.hpp"
#include "synth_sequence.hpp"

namespace {

using nlohmann::json;
namespace synth = vita::synth;

struct synth_args
{
    std::string out;
    synth::dataset_options dataset;
    std::vector<std::string> biomes{"forest", "dry_grassland"};
    std::vector<std::string> cross_domain{"snow", "park"};
    std::vector<double> fractions{0.6, 0.1, 0.1, 0.2};
    std::size_t sheet_scenes = 6;
    unsigned threads = 0;
    bool evaluate = false;
    bool fractions_given = false;  ///< --split-fractions was passed
    double annotator_bias = 0.0;    ///< added to every annotator's boundary shift
    double annotator_spread = 1.0;  ///< multiplies every annotator's own boundary shift
    vita::app::sequence_options sequence;  ///< --sequence N: a drive instead of a dataset
};

std::vector<synth::biome> parse_biomes(const std::vector<std::string>& names)
{
    std::vector<synth::biome> out;
    for (const auto& n : names)
        if (n != "none")
            out.push_back(synth::parse_biome(n));
    return out;
}

json to_json(synth::vec3 v) { return json::array({v.x, v.y, v.z}); }

json to_json(const synth::rise& r)
{
    return r.side ? json{{"side", r.side}, {"foot_m", r.foot}, {"run_m", r.run}, {"height_m", r.height}} : json(nullptr);
}

json class_table_json()
{
    json classes = json::array(), positive = json::array();
    for (const auto& c : synth::class_table()) {
        classes.push_back({{"id", static_cast<int>(c.id)}, {"name", c.name}, {"category", c.category},
                           {"traversable", c.traversable}, {"borderline", c.borderline},
                           {"elevated_obstacle", c.elevated_obstacle}, {"colour", c.colour}});
        if (c.traversable)
            positive.push_back(static_cast<int>(c.id));
    }
    // "traversable" is the class map that `vita pseudo-labels --class-map` reads.
    return {{"classes", classes}, {"traversable", positive}};
}

json options_json(const synth_args& a)
{
    const auto& d = a.dataset;
    const auto& t = d.scene.terrain;
    const auto& c = d.scene.camera;
    json annotators = json::array();
    for (const auto& an : d.annotators)
        annotators.push_back({{"name", an.name}, {"boundary_shift", an.boundary_shift},
                              {"boundary_jitter", an.boundary_jitter}, {"include_borderline", an.include_borderline}});
    return {
        {"scenes", d.scenes}, {"size", d.size}, {"seed", d.seed}, {"biomes", a.biomes}, {"cross_domain", a.cross_domain},
        {"split_fractions", {{"train", d.fractions[0]}, {"val", d.fractions[1]}, {"test", d.fractions[2]}, {"cross_domain", d.fractions[3]}}},
        {"hfov_deg", d.scene.hfov_deg},
        {"terrain", {{"width", t.width}, {"depth", t.depth}, {"cell", t.cell}, {"ground_amplitude", t.ground_amplitude},
                     {"ground_wavelength", t.ground_wavelength}, {"max_tilt", t.max_tilt},
                     {"trail_width", {t.trail_width_min, t.trail_width_max}}, {"trail_sink", t.trail_sink},
                     {"hill_probability", t.hill_probability}, {"hill_height", {t.hill_height_min, t.hill_height_max}},
                     {"hill_gradient", {t.hill_gradient_min, t.hill_gradient_max}}, {"bank_probability", t.bank_probability},
                     {"bank_height", {t.bank_height_min, t.bank_height_max}}, {"pond_probability", t.pond_probability}}},
        {"objects", {{"density", d.scene.objects.density}, {"range", d.scene.objects.range},
                     {"trail_rock_probability", d.scene.objects.trail_rock_probability}}},
        {"camera", {{"mount_height", c.mount_height}, {"height_jitter", c.height_jitter}, {"pitch_deg", c.pitch_deg},
                    {"pitch_jitter_deg", c.pitch_jitter_deg}, {"roll_jitter_deg", c.roll_jitter_deg},
                    {"yaw_jitter_deg", c.yaw_jitter_deg}, {"lateral_jitter", c.lateral_jitter}}},
        {"appearance", {{"fog_probability", d.scene.appearance.fog_probability},
                        {"low_light_probability", d.scene.appearance.low_light_probability},
                        {"sun_elevation_deg", {d.scene.appearance.sun_elevation_min_deg, d.scene.appearance.sun_elevation_max_deg}}}},
        {"render", {{"max_distance", d.render.max_distance}, {"step_pixels", d.render.step_pixels},
                    {"refine_iterations", d.render.refine_iterations}, {"shadows", d.render.shadows}}},
        {"teacher", {{"scale", {d.teacher.scale_min, d.teacher.scale_max}}, {"shift", {d.teacher.shift_min, d.teacher.shift_max}},
                     {"distortion", d.teacher.distortion}, {"noise", d.teacher.noise}, {"blur_sigma", d.teacher.blur_sigma},
                     {"missing_fraction", d.teacher.missing_fraction}}},
        {"annotators", annotators},
        {"evaluation", {{"max_slope_deg", d.evaluation.max_slope_deg}, {"max_elevation_m", d.evaluation.max_elevation}}},
    };
}

json record_json(const synth::scene_record& r, const std::vector<synth::annotator>& annotators)
{
    const auto& k = r.camera.k;
    return {
        {"id", r.ticket.id()}, {"split", r.ticket.split}, {"biome", synth::name_of(r.ticket.biome)}, {"seed", r.ticket.seed},
        {"camera", {{"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy}, {"width", k.width}, {"height", k.height},
                    {"position", to_json(r.camera.position)}, {"pitch_deg", r.camera.pitch_deg}, {"roll_deg", r.camera.roll_deg},
                    {"yaw_deg", r.camera.yaw_deg}, {"right", to_json(r.camera.right)}, {"down", to_json(r.camera.down)},
                    {"forward", to_json(r.camera.forward)}}},
        {"appearance", {{"sun_elevation_deg", r.look.sun_elevation_deg}, {"sun_azimuth_deg", r.look.sun_azimuth_deg},
                        {"fog", r.look.fog}, {"fog_distance_m", r.look.fog_distance}, {"low_light", r.look.low_light},
                        {"exposure", r.look.exposure}, {"sensor_noise", r.look.sensor_noise}}},
        {"terrain", {{"trail_half_width_m", r.trail_half_width}, {"hillside", to_json(r.hillside)}, {"bank", to_json(r.bank)},
                     {"pond", r.pond.radius > 0 ? json{{"centre", {r.pond.x, r.pond.y}}, {"radius_m", r.pond.radius}, {"level_m", r.pond.level}}
                                                : json(nullptr)}}},
        {"primitives", r.objects},
        {"teacher", {{"scale", r.teacher_scale}, {"shift", r.teacher_shift}}},
        {"picked_annotator", annotators[r.picked_annotator].name},
    };
}

void write_json(const std::string& path, const json& j)
{
    std::ofstream out(path);
    out << j.dump(2) << "\n";
    if (!out)
        throw vita::io_error("cannot write '" + path + "'");
}

/// Mean over the finite values of `v`, or NaN.
double finite_mean(const std::vector<double>& v)
{
    double sum = 0.0;
    std::size_t n = 0;
    for (double x : v)
        if (std::isfinite(x)) {
            sum += x;
            ++n;
        }
    return n ? sum / n : std::numeric_limits<double>::quiet_NaN();
}

json agreement_json(const synth::risk_agreement& r)
{
    auto num = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
    return {{"spearman", num(r.spearman)}, {"iou", num(r.iou)}, {"unsafe_fraction", r.unsafe_fraction}, {"pixels", r.pixels}};
}

/// Prints the per-split means of the pseudo-label agreement, writes evaluation.json and the figure.
void report_evaluation(const std::string& out, const std::vector<synth::split_plan>& plan,
                       const std::vector<vita::app::scene_evaluation>& evaluations, const std::map<std::size_t, synth::sample>& sheet,
                       const std::map<std::size_t, vita::app::geometry_maps>& geometry)
{
    std::printf("\nGeometric pseudo-labels (vita::geometry, paper Sec. III-E) on the teacher depth vs the true geometry\n"
                "(Spearman rho of risk vs truth; IoU of the top-risk pixels with the truly unsafe ones at the same rate)\n\n"
                "%-18s %6s %10s %10s %10s %10s\n", "split", "scenes", "slope rho", "slope IoU", "elev rho", "elev IoU");
    json per_split = json::object(), scenes = json::array();
    auto row = [&](const std::string& name, const std::vector<const vita::app::scene_evaluation*>& rows) {
        std::vector<double> sr, si, er, ei;
        for (const auto* e : rows) {
            sr.push_back(e->slope.spearman);
            si.push_back(e->slope.iou);
            er.push_back(e->elevation.spearman);
            ei.push_back(e->elevation.iou);
        }
        const double m[4] = {finite_mean(sr), finite_mean(si), finite_mean(er), finite_mean(ei)};
        std::printf("%-18s %6zu %10.3f %10.3f %10.3f %10.3f\n", name.c_str(), rows.size(), m[0], m[1], m[2], m[3]);
        auto num = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
        per_split[name] = {{"scenes", rows.size()}, {"slope_spearman", num(m[0])}, {"slope_iou", num(m[1])},
                           {"elevation_spearman", num(m[2])}, {"elevation_iou", num(m[3])}};
    };
    std::vector<const vita::app::scene_evaluation*> all;
    std::size_t k = 0;
    for (const auto& p : plan) {
        std::vector<const vita::app::scene_evaluation*> rows;
        for (std::size_t j = 0; j < p.scenes.size(); ++j, ++k) {
            rows.push_back(&evaluations[k]);
            all.push_back(&evaluations[k]);
            scenes.push_back({{"id", p.scenes[j].id()}, {"split", p.name}, {"slope", agreement_json(evaluations[k].slope)},
                              {"elevation", agreement_json(evaluations[k].elevation)}});
        }
        row(p.name, rows);
    }
    row("all", all);
    write_json(out + "/evaluation.json", {{"method", "vita::geometry::paper_pseudo_labeler on the teacher's relative inverse depth, "
                                                     "ground plane over the class remapping's traversable pixels"},
                                          {"splits", per_split}, {"scenes", scenes}});
    std::vector<std::pair<const synth::sample*, const vita::app::geometry_maps*>> figure;
    for (const auto& [index, s] : sheet)
        figure.push_back({&s, &geometry.at(index)});
    if (!figure.empty())
        vita::cv::write_image(out + "/figure_geometry.png", vita::app::geometry_figure(figure));
    std::printf("\nwritten: %s/evaluation.json, %s/figure_geometry.png\n", out.c_str(), out.c_str());
}

void run_synth(synth_args& a)
{
    auto& d = a.dataset;
    d.biomes = parse_biomes(a.biomes);
    if (a.sequence.frames > 0)
        return vita::app::write_sequence(a.out, d, a.sequence, a.threads);
    d.cross_domain = parse_biomes(a.cross_domain);
    vita::check_arg(a.annotator_spread >= 0, "annotator-spread", "is " + std::to_string(a.annotator_spread) + " but must be >= 0");
    for (auto& an : d.annotators)  // the range of the result is checked with the dataset options
        an.boundary_shift = an.boundary_shift * a.annotator_spread + a.annotator_bias;
    if (!a.fractions_given && d.cross_domain.empty())
        a.fractions = {0.8, 0.1, 0.1};
    vita::check_arg(a.fractions.size() == 3 || a.fractions.size() == 4, "split-fractions",
                    "has " + std::to_string(a.fractions.size()) + " values but expected train,val,test[,cross-domain]");
    d.fractions = {a.fractions[0], a.fractions[1], a.fractions[2], a.fractions.size() == 4 ? a.fractions[3] : 0.0};
    const auto plan = synth::plan_splits(d);  // validates the options
    synth::scene_options probe = d.scene;
    probe.width = probe.height = d.size;
    (void)synth::generate_scene(0, probe);  // validates the scene options before any worker starts

    std::vector<synth::scene_ticket> tickets;
    std::set<std::size_t> on_sheet;
    for (const auto& p : plan) {
        vita::synth::make_split_folders(a.out + "/" + p.name, d.annotators);
        on_sheet.insert(p.scenes.front().index);
        tickets.insert(tickets.end(), p.scenes.begin(), p.scenes.end());
    }
    for (std::size_t i = 0; on_sheet.size() < std::min(a.sheet_scenes, tickets.size()); ++i)
        on_sheet.insert(tickets[i].index);
    while (on_sheet.size() > a.sheet_scenes)
        on_sheet.erase(std::prev(on_sheet.end()));

    std::vector<synth::scene_record> records(tickets.size());
    std::vector<vita::app::scene_evaluation> evaluations(tickets.size());
    std::map<std::size_t, synth::sample> sheet;
    std::map<std::size_t, vita::app::geometry_maps> sheet_geometry;
    std::mutex sheet_mutex;
    vita::app::progress_bar bar("synth", tickets.size());
    const vita::app::png_writer writer;
    vita::app::parallel_for_rethrow_first(
        tickets.size(), a.threads,
        [&](std::size_t i) {
            synth::sample s = synth::make_sample(d, tickets[i]);
            synth::write_sample(s, a.out + "/" + tickets[i].split, d.annotators, writer);
            records[i] = s.record;
            vita::app::geometry_maps maps;
            if (a.evaluate) {
                maps = vita::app::pseudo_geometry(s);
                evaluations[i] = vita::app::evaluate(s, maps, d.evaluation);
            }
            if (on_sheet.count(tickets[i].index)) {
                std::lock_guard<std::mutex> lock(sheet_mutex);
                sheet.emplace(tickets[i].index, std::move(s));
                sheet_geometry.emplace(tickets[i].index, std::move(maps));
            }
        },
        [&](std::size_t) { bar.advance(); });

    std::vector<const synth::sample*> rows;
    for (const auto& [index, s] : sheet)
        rows.push_back(&s);
    if (!rows.empty())
        vita::cv::write_image(a.out + "/contact_sheet.png", vita::app::contact_sheet(rows, d.annotators));

    json splits = json::object();
    for (const auto& p : plan) {
        std::set<std::string> biomes;
        for (const auto& t : p.scenes)
            biomes.insert(std::string(synth::name_of(t.biome)));
        splits[p.name] = {{"scenes", p.scenes.size()}, {"biomes", biomes}};
    }
    json scenes = json::array();
    for (const auto& r : records)
        scenes.push_back(record_json(r, d.annotators));
    write_json(a.out + "/classes.json", class_table_json());
    json layout = json::object();
    for (const auto& sub : synth::split_subfolders(d.annotators))
        layout[sub] = sub.rfind("truth/", 0) == 0 && sub != "truth/shadow" ? "npy" : (sub == "depth" ? "npy" : "png");
    write_json(a.out + "/manifest.json",
               {{"generator", "vita synth"}, {"version", vita::version_string}, {"options", options_json(a)},
                {"splits", splits}, {"layout", layout}, {"binary_label_values", {{"negative", 0}, {"positive", 255}}},
                {"class_table", "classes.json"}, {"classes", class_table_json()["classes"]}, {"scenes", scenes}});
    if (a.evaluate)
        report_evaluation(a.out, plan, evaluations, sheet, sheet_geometry);
    std::printf("vita synth: %zu scenes of %dx%d in %zu splits written to %s (%.1f s, %.1f scenes/s)\n", tickets.size(),
                d.size, d.size, plan.size(), a.out.c_str(), bar.elapsed_seconds(), tickets.size() / bar.elapsed_seconds());
}

void add_synth(CLI::App& parent)
{
    auto args = std::make_shared<synth_args>();
    auto* cmd = parent.add_subcommand("synth", vita::app::command_description("synth"));
    cmd->option_defaults()->always_capture_default();
    auto& d = args->dataset;
    cmd->add_option("--out", args->out, "Output folder (created)")->required();
    cmd->add_option("--scenes", d.scenes, "Total number of scenes over all splits")->check(vita::app::greater_than(0));
    cmd->add_option("--size", d.size, "Square image size in pixels")->check(vita::app::greater_than(0));
    cmd->add_option("--seed", d.seed, "Dataset seed: scene k uses hash(seed, k); same seed, same bytes");
    cmd->add_option("--biome", args->biomes, "In-domain biomes for train/val/test (forest, dry_grassland, snow, park)")
        ->delimiter(',');
    cmd->add_option("--cross-domain", args->cross_domain, "Held-out biomes, one test-<biome> split each ('none' for no split)")
        ->delimiter(',');
    auto* fractions = cmd->add_option("--split-fractions", args->fractions,
                                      "Shares of train,val,test[,cross-domain]; each >= 0, summing to 1 "
                                      "(without cross-domain biomes the default is 0.8,0.1,0.1)")
                          ->delimiter(',')
                          ->check(vita::app::at_least(0));
    cmd->add_option("--hfov", d.scene.hfov_deg, "Horizontal field of view of the camera (degrees)")
        ->check(vita::app::in_interval({0, false}, {180, false}));
    cmd->add_option("--fog-probability", d.scene.appearance.fog_probability, "Chance of fog per scene")
        ->check(vita::app::in_interval({0}, {1}));
    cmd->add_option("--low-light-probability", d.scene.appearance.low_light_probability,
                    "Chance of dusk light with sensor noise per scene")
        ->check(vita::app::in_interval({0}, {1}));
    cmd->add_option("--annotator-bias", args->annotator_bias,
                    "Added to every annotator's boundary shift (fraction of the image width; > 0: labels dilated, "
                    "over-labelling traversability)")
        ->check(vita::app::in_interval({-0.1, false}, {0.1, false}));
    cmd->add_option("--annotator-spread", args->annotator_spread,
                    "Multiplies the annotators' own boundary shifts (conservative -0.012, neutral 0, liberal +0.012)")
        ->check(vita::app::at_least(0));
    cmd->add_option("--hill-probability", d.scene.terrain.hill_probability, "Chance of a hillside beside the trail")
        ->check(vita::app::in_interval({0}, {1}));
    cmd->add_option("--bank-probability", d.scene.terrain.bank_probability, "Chance of a raised bank on the other side")
        ->check(vita::app::in_interval({0}, {1}));
    cmd->add_option("--object-density", d.scene.objects.density, "Multiplier of the biome's number of trees, bushes and rocks")
        ->check(vita::app::at_least(0));
    cmd->add_option("--teacher-distortion", d.teacher.distortion, "Smooth relative distortion of the simulated depth teacher")
        ->check(vita::app::in_interval({0}, {1, false}));
    cmd->add_option("--teacher-noise", d.teacher.noise, "Per-pixel noise of the teacher before its blur, relative to its range")
        ->check(vita::app::at_least(0));
    cmd->add_option("--teacher-blur", d.teacher.blur_sigma, "Blur of the teacher (pixels)")
        ->check(vita::app::at_least(0));
    cmd->add_option("--teacher-missing", d.teacher.missing_fraction, "Fraction of teacher pixels left missing (NaN)")
        ->check(vita::app::in_interval({0}, {1, false}));
    cmd->add_option("--max-slope", d.evaluation.max_slope_deg, "Evaluation label: steepest traversable slope (degrees)")
        ->check(vita::app::in_interval({0, false}, {90}));
    cmd->add_option("--max-elevation", d.evaluation.max_elevation,
                    "Evaluation label: highest traversable height above the local ground (m)")
        ->check(vita::app::greater_than(0));
    cmd->add_option("--contact-sheet", args->sheet_scenes, "Scenes on the contact sheet (the first of each split first)")
        ->check(vita::app::at_least(0));
    cmd->add_option("--threads", args->threads, "Worker threads (0 = all cores)")->check(vita::app::at_least(0));
    cmd->add_option("--sequence", args->sequence.frames,
                    "Instead of a dataset: a drive of N frames along the trail of one scene (seed --seed, the first --biome) "
                    "with exact poses and depth, and the true traversability grid (docs/bev.md)")
        ->check(vita::app::at_least(0));
    cmd->add_option("--step", args->sequence.step, "--sequence: metres along the trail between frames")
        ->check(vita::app::greater_than(0));
    cmd->add_option("--truth-resolution", args->sequence.truth_resolution, "--sequence: cell of the true grid (m)")
        ->check(vita::app::greater_than(0));
    cmd->add_flag("--evaluate", args->evaluate,
                  "Also compute the geometric pseudo-labels (vita::geometry) on every teacher depth map, print how well "
                  "they recover the true slope and elevation, and write evaluation.json and figure_geometry.png");
    cmd->callback([args, fractions] {
        args->fractions_given = fractions->count() > 0;
        run_synth(*args);
    });
}

const vita::app::registrar registered_synth{"synth", &add_synth};

}  // namespace
