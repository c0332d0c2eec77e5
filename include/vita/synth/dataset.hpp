#pragma once
/// @file
/// Datasets of the synthetic world: splits (in-domain train/val/test and one cross-domain test
/// split per held-out biome), the per-scene sample (images, truth, labels, annotators, teacher)
/// and the folder layout it is written in.
///
/// Layout of a split folder (ids are zero-padded global scene indices, e.g. `000042`):
/// ```
/// <split>/images/<id>.png            RGB (8-bit sRGB)
/// <split>/labels/<id>.png            semantic class ids (8-bit, classes.hpp)
/// <split>/traversable/<id>.png       binary training label of the annotator picked for the image (0/255)
/// <split>/annotators/<name>/<id>.png binary label of every annotator (0/255)
/// <split>/eval/<id>.png              evaluation label: traversable ∧ gentle ∧ not elevated (0/255)
/// <split>/depth/<id>.npy             teacher relative inverse depth, float32 (H, W), NaN = missing
/// <split>/truth/depth/<id>.npy       metric z-depth (m), float32 (H, W), 0 = sky
/// <split>/truth/normal/<id>.npy      camera-frame unit normals, float32 (H, W, 3)
/// <split>/truth/slope/<id>.npy       slope (degrees), float32 (H, W), NaN = sky
/// <split>/truth/elevation/<id>.npy   height above the local ground (m), float32 (H, W), NaN = sky
/// <split>/truth/instance/<id>.npy    object instance ids, uint16 (H, W), 0 = terrain, water, sky
/// <split>/truth/shadow/<id>.png      1 where the sun is blocked (0/255)
/// ```
/// The manifest and the contact sheet are written by the `vita synth` command.
///
/// @code
/// vita::synth::dataset_options o;            // 64 scenes of 256 × 256
/// auto splits = vita::synth::plan_splits(o);
/// auto s = vita::synth::make_sample(o, splits[0].scenes[0]);
/// vita::synth::write_sample(s, "out/train", writer);   // writer: write_rgb / write_gray (e.g. OpenCV)
/// @endcode

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <vita/core/check.hpp>
#include <vita/core/random.hpp>
#include <vita/io/npy.hpp>
#include <vita/synth/biome.hpp>
#include <vita/synth/labels.hpp>
#include <vita/synth/render.hpp>
#include <vita/synth/scene.hpp>
#include <vita/synth/teacher.hpp>

namespace vita::synth {

/// Everything a dataset is generated from. `scene.width`/`height` are overridden by `size`.
struct dataset_options
{
    std::size_t scenes = 64;  ///< total number of scenes over all splits; > 0
    int size = 256;           ///< square image size (px); > 0
    std::uint64_t seed = 0;   ///< scene k uses seed hash(seed, k)
    std::vector<biome> biomes{biome::forest, biome::dry_grassland};  ///< in-domain biomes (cycled through); not empty
    std::vector<biome> cross_domain{biome::snow, biome::park};       ///< held-out biomes: one `test-<biome>` split each
    /// Shares of train, val, test (in-domain) and cross-domain test (split evenly over
    /// `cross_domain`); each >= 0, summing to 1; the cross share must be 0 without held-out biomes.
    std::array<double, 4> fractions{0.6, 0.1, 0.1, 0.2};
    scene_options scene;
    render_options render;
    teacher_options teacher;
    std::vector<annotator> annotators = default_annotators();  ///< not empty, distinct names
    evaluation_policy evaluation;
};

/// One scene of a dataset: its global index, split, biome and seed.
struct scene_ticket
{
    std::size_t index;
    std::string split;
    synth::biome biome;
    std::uint64_t seed;

    /// The file stem of the scene, e.g. "000042".
    std::string id() const
    {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%06zu", index);
        return buf;
    }
};

/// A split and its scenes.
struct split_plan
{
    std::string name;
    std::vector<scene_ticket> scenes;
};

inline void check(const dataset_options& o)
{
    check_arg(o.scenes > 0, "scenes", "is 0 but must be > 0");
    check_arg(o.size > 0, "size", "is " + std::to_string(o.size) + " but must be > 0");
    check_arg(!o.biomes.empty(), "biomes", "is empty but needs at least one in-domain biome");
    check_arg(!o.annotators.empty(), "annotators", "is empty but needs at least one annotator");
    double sum = 0.0;
    const char* names[4] = {"train", "val", "test", "cross-domain"};
    for (std::size_t k = 0; k < 4; ++k) {
        check_arg(std::isfinite(o.fractions[k]) && o.fractions[k] >= 0.0, "split-fractions",
                  std::string("has ") + names[k] + " share " + std::to_string(o.fractions[k]) + " but every share must be >= 0");
        sum += o.fractions[k];
    }
    check_arg(std::abs(sum - 1.0) < 1e-6, "split-fractions", "sums to " + std::to_string(sum) + " but must sum to 1");
    check_arg(o.fractions[3] == 0.0 || !o.cross_domain.empty(), "split-fractions",
              "gives a cross-domain share of " + std::to_string(o.fractions[3]) + " but no cross-domain biome is set");
    for (std::size_t a = 0; a < o.annotators.size(); ++a) {
        check(o.annotators[a]);
        for (std::size_t b = 0; b < a; ++b)
            check_arg(o.annotators[a].name != o.annotators[b].name, "annotators",
                      "has the name '" + o.annotators[a].name + "' twice; names must be distinct");
    }
    check(o.evaluation);
    check(o.teacher);
}

/// Splits `total` by `shares` (summing to 1) with the largest-remainder rule.
inline std::vector<std::size_t> apportion(std::size_t total, const std::vector<double>& shares)
{
    std::vector<std::size_t> counts(shares.size());
    std::vector<std::pair<double, std::size_t>> rest;
    std::size_t used = 0;
    for (std::size_t k = 0; k < shares.size(); ++k) {
        const double exact = shares[k] * static_cast<double>(total);
        counts[k] = static_cast<std::size_t>(std::floor(exact));
        used += counts[k];
        rest.push_back({exact - std::floor(exact), k});
    }
    std::stable_sort(rest.begin(), rest.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    for (std::size_t k = 0; used < total; ++k, ++used)
        ++counts[rest[k % rest.size()].second];
    return counts;
}

/// The splits of a dataset, in order train, val, test, test-<biome>…; empty splits are left out.
/// Throws `vita::argument_error` for invalid options.
inline std::vector<split_plan> plan_splits(const dataset_options& o)
{
    check(o);
    std::vector<double> shares{o.fractions[0], o.fractions[1], o.fractions[2]};
    std::vector<std::string> names{"train", "val", "test"};
    std::vector<std::vector<biome>> pools{o.biomes, o.biomes, o.biomes};
    for (biome b : o.cross_domain) {
        shares.push_back(o.fractions[3] / static_cast<double>(o.cross_domain.size()));
        names.push_back("test-" + std::string(name_of(b)));
        pools.push_back({b});
    }
    const auto counts = apportion(o.scenes, shares);
    std::vector<split_plan> plan;
    std::size_t index = 0;
    for (std::size_t k = 0; k < counts.size(); ++k) {
        if (counts[k] == 0)
            continue;
        split_plan p{names[k], {}};
        for (std::size_t j = 0; j < counts[k]; ++j, ++index)
            p.scenes.push_back({index, names[k], pools[k][j % pools[k].size()], hash(o.seed, index, 0xda7aull)});
        plan.push_back(std::move(p));
    }
    return plan;
}

/// What the manifest records about a scene besides its ticket.
struct scene_record
{
    scene_ticket ticket;
    synth::camera camera;
    synth::appearance look;
    rise hillside, bank;
    synth::pond pond;
    double trail_half_width = 0.0;
    std::size_t objects = 0;   ///< number of primitives
    double teacher_scale = 1.0, teacher_shift = 0.0;
    std::size_t picked_annotator = 0;
};

/// One generated scene with everything that is written for it.
struct sample
{
    scene_record record;
    frame truth;
    teacher_output teacher;
    std::vector<std::uint8_t> traversable;             ///< canonical class remapping (0/1)
    std::vector<std::vector<std::uint8_t>> annotators;  ///< one label per annotator (0/1)
    std::vector<std::uint8_t> evaluation;              ///< evaluation label (0/1)
};

/// Generates, renders and labels the scene of `ticket`.
inline sample make_sample(const dataset_options& o, const scene_ticket& ticket)
{
    scene_options so = o.scene;
    so.width = so.height = o.size;
    so.biome = ticket.biome;
    const scene s = generate_scene(ticket.seed, so);
    sample out;
    out.truth = render(s, o.render);
    out.teacher = simulate_teacher(out.truth, o.teacher, hash(ticket.seed, 0x7eacull));
    out.traversable = traversable_mask(out.truth.semantic);
    for (std::size_t a = 0; a < o.annotators.size(); ++a)
        out.annotators.push_back(annotate(out.truth, o.annotators[a], hash(ticket.seed, 0xa770ull, a)));
    out.evaluation = evaluation_label(out.truth, o.evaluation);
    out.record = {ticket, s.camera, s.look, s.land.hillside(), s.land.bank(), s.land.pond(), s.land.trail().half_width,
                  s.objects.size(), out.teacher.scale, out.teacher.shift, pick_annotator(ticket.seed, o.annotators.size())};
    return out;
}

/// The sub-folders of a split folder that `write_sample` fills.
inline std::vector<std::string> split_subfolders(const std::vector<annotator>& annotators)
{
    std::vector<std::string> dirs{"images", "labels", "traversable", "eval", "depth", "truth/depth", "truth/normal",
                                  "truth/slope", "truth/elevation", "truth/instance", "truth/shadow"};
    for (const auto& a : annotators)
        dirs.push_back("annotators/" + a.name);
    return dirs;
}

/// Creates the folders of a split (see the file comment). Throws `vita::io_error` on failure.
inline void make_split_folders(const std::string& split_dir, const std::vector<annotator>& annotators)
{
    for (const auto& d : split_subfolders(annotators)) {
        std::error_code ec;
        std::filesystem::create_directories(std::filesystem::path(split_dir) / d, ec);
        if (ec)
            throw io_error("cannot create folder '" + (std::filesystem::path(split_dir) / d).string() + "': " + ec.message());
    }
}

/// 0/1 mask → 0/255 bytes for viewable binary PNGs.
inline std::vector<std::uint8_t> to_png_levels(const std::vector<std::uint8_t>& mask)
{
    std::vector<std::uint8_t> out(mask.size());
    for (std::size_t i = 0; i < mask.size(); ++i)
        out[i] = mask[i] ? 255 : 0;
    return out;
}

/// Writes a sample into `split_dir` (whose folders `make_split_folders` made). `ImageWriter`
/// provides `write_rgb(path, width, height, const uint8_t*)` and `write_gray(path, width, height,
/// const uint8_t*)` (8-bit PNG); arrays go to `.npy` through `vita::io::write_npy`.
template <class ImageWriter>
void write_sample(const sample& s, const std::string& split_dir, const std::vector<annotator>& annotators,
                  const ImageWriter& writer)
{
    const frame& f = s.truth;
    const int W = f.width, H = f.height;
    const std::string id = s.record.ticket.id();
    const std::string dir = split_dir + "/";
    const shape_t plane{H, W};
    writer.write_rgb(dir + "images/" + id + ".png", W, H, f.rgb.data());
    writer.write_gray(dir + "labels/" + id + ".png", W, H, f.semantic.data());
    writer.write_gray(dir + "traversable/" + id + ".png", W, H, to_png_levels(s.annotators[s.record.picked_annotator]).data());
    for (std::size_t a = 0; a < annotators.size(); ++a)
        writer.write_gray(dir + "annotators/" + annotators[a].name + "/" + id + ".png", W, H, to_png_levels(s.annotators[a]).data());
    writer.write_gray(dir + "eval/" + id + ".png", W, H, to_png_levels(s.evaluation).data());
    writer.write_gray(dir + "truth/shadow/" + id + ".png", W, H, to_png_levels(f.shadow).data());
    io::write_npy(dir + "depth/" + id + ".npy", s.teacher.inverse_depth.data(), plane);
    io::write_npy(dir + "truth/depth/" + id + ".npy", f.depth.data(), plane);
    io::write_npy(dir + "truth/normal/" + id + ".npy", f.normal.data(), {H, W, 3});
    io::write_npy(dir + "truth/slope/" + id + ".npy", f.slope.data(), plane);
    io::write_npy(dir + "truth/elevation/" + id + ".npy", f.elevation.data(), plane);
    io::write_npy(dir + "truth/instance/" + id + ".npy", f.instance.data(), plane);
}

}  // namespace vita::synth
