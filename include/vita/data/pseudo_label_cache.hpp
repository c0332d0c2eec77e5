#pragma once
/// @file
/// Geometric pseudo-labels (paper Sec. III-E, `vita::geometry::pseudo_labeler`) computed once per
/// dataset and stored next to the data, in the file format of `vita pseudo-labels`:
/// `<dir>/<id>_slope.npy`, `<dir>/<id>_elevation.npy` (float32, 0 where invalid) and
/// `<dir>/<id>_valid.png` (0/255), where an id "train/000012" gives the sub-folder `train/`.
/// `<dir>/settings.json` records the labeler settings, the depth kind, the traversable mask that
/// fed the ground fit and the vita version. A cache whose recorded settings differ from the
/// requested ones is an `argument_error` naming the setting: it is never silently recomputed
/// or reused with other settings.
///
/// The ground plane is fitted to the pixels whose label is 1 (traversable); 0 and 255 (ignore)
/// are not ground. Every file is written under a temporary name and renamed, so an entry whose
/// three files exist is complete and an interrupted `ensure` resumes where it stopped.
///
/// @code
/// vita::data::pseudo_label_cache cache("synth/pseudo_labels", vita::geometry::paper_pseudo_labeler{});
/// cache.ensure(*train, /*threads=*/4);
/// auto d = vita::data::with_pseudo_labels(std::move(train), cache);   // load() fills slope, elevation
/// @endcode

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <vita/core/error.hpp>
#include <vita/cv/image_io.hpp>
#include <vita/cv/pseudo_label_files.hpp>
#include <vita/data/dataset.hpp>
#include <vita/geometry/pseudo_labels.hpp>
#include <vita/io/npy.hpp>
#include <vita/version.hpp>

namespace vita::data {

/// The labelers a cache can record: pseudo-3D points with the paper's least-squares fit or with
/// the robust IRLS fit. (`metric_pseudo_labeler` needs per-image intrinsics, which datasets do
/// not carry yet.) The labeler's `input` is replaced by the dataset's depth kind.
using cache_labeler = std::variant<geometry::paper_pseudo_labeler, geometry::robust_pseudo_labeler>;

namespace detail {

inline const char* name_of(geometry::coordinates c) { return c == geometry::coordinates::unit ? "unit" : "pixel"; }
inline const char* name_of(geometry::scale_rule s) { return s == geometry::scale_rule::median ? "median" : "none"; }
inline const char* name_of(geometry::border b) { return b == geometry::border::one_sided ? "one_sided" : "invalid"; }
inline const char* name_of(geometry::occlusion o)
{
    return o == geometry::occlusion::keep ? "keep" : o == geometry::occlusion::one_sided ? "one_sided" : "invalid";
}
inline nlohmann::json plane_fit_json(const geometry::least_squares&) { return {{"kind", "least_squares"}}; }
inline nlohmann::json plane_fit_json(const geometry::irls& f)
{
    return {{"kind", "irls"}, {"iterations", f.iterations}, {"tukey_c", f.tukey_c}};
}

/// Writes `text` to `file` through a temporary name and a rename.
inline void write_atomically(const std::filesystem::path& file, const std::string& text)
{
    const auto tmp = file.string() + ".part";
    {
        std::ofstream out(tmp, std::ios::trunc);
        out << text;
        if (!out)
            throw argument_error("cannot write '" + tmp + "'");
    }
    std::error_code ec;
    std::filesystem::rename(tmp, file, ec);
    if (ec)
        throw argument_error("cannot rename '" + tmp + "' to '" + file.string() + "': " + ec.message());
}

}  // namespace detail

/// Pseudo-labels of datasets, computed once and stored in a folder (see the file comment).
class pseudo_label_cache
{
public:
    /// `dir`: the cache folder (created by `ensure`). `labeler`: its settings (defaults: the paper's).
    explicit pseudo_label_cache(std::filesystem::path dir, cache_labeler labeler = geometry::paper_pseudo_labeler{})
        : dir_(std::move(dir)), labeler_(std::move(labeler))
    {
    }

    const std::filesystem::path& dir() const { return dir_; }

    /// What `settings.json` records for a dataset of depth kind `kind` (`vita_version` is recorded
    /// but not compared: a new version reads an old cache).
    nlohmann::json settings(geometry::depth_kind kind) const
    {
        return std::visit(
            [&](const auto& l) {
                return nlohmann::json{
                    {"depth_kind", geometry::to_string(kind)},
                    {"traversable_mask", "label == 1"},
                    {"format", "npy"},
                    {"labeler",
                     {{"projection", {{"kind", "pseudo_3d"}, {"coordinates", detail::name_of(l.projection.uv)}}},
                      {"plane_fit", detail::plane_fit_json(l.plane_fit)},
                      {"scale", detail::name_of(l.scale)},
                      {"border", detail::name_of(l.stencil.at_border)},
                      {"occlusion", detail::name_of(l.stencil.at_edges)},
                      {"edge_ratio", l.stencil.edge_ratio},
                      {"jump_quanta", l.stencil.jump_quanta},
                      {"depth_quantum", l.depth_quantum ? nlohmann::json(*l.depth_quantum) : nlohmann::json("auto")},
                      {"beta", l.beta},
                      {"fallback", l.fallback ? nlohmann::json{{"height", l.fallback->height}, {"width", l.fallback->width}}
                                              : nlohmann::json(nullptr)}}},
                    {"vita_version", version_string}};
            },
            labeler_);
    }

    /// Throws `argument_error` unless `dir/settings.json` exists and records the settings of
    /// this cache for depth kind `kind`; the message names the first setting that differs.
    void check_settings(geometry::depth_kind kind) const
    {
        const auto file = dir_ / "settings.json";
        std::ifstream in(file);
        if (!in)
            throw argument_error("the pseudo-label cache '" + dir_.string() + "' has no settings.json (run ensure first)");
        nlohmann::json stored;
        try {
            in >> stored;
        } catch (const nlohmann::json::exception& e) {
            throw argument_error("'" + file.string() + "' is not valid JSON: " + e.what());
        }
        auto wanted = settings(kind);
        wanted.erase("vita_version");
        auto flat_stored = stored.flatten();
        flat_stored.erase("/vita_version");
        const auto flat_wanted = wanted.flatten();
        const auto differ = [&](const std::string& key, const std::string& seen, const std::string& asked) {
            throw argument_error("the pseudo-label cache '" + dir_.string() + "' was computed with setting '" + key.substr(1) +
                                 "' = " + seen + " but " + asked + " is asked for; use another cache folder or delete this one");
        };
        // a value that differs first (the clearest message), then a setting only one side has
        for (const auto& [key, value] : flat_wanted.items())
            if (flat_stored.contains(key) && flat_stored[key] != value)
                differ(key, flat_stored[key].dump(), value.dump());
        for (const auto& [key, value] : flat_wanted.items())
            if (!flat_stored.contains(key))
                differ(key, "no value", value.dump());
        for (const auto& [key, value] : flat_stored.items())
            if (!flat_wanted.contains(key))
                differ(key, value.dump(), "no value");
    }

    /// The three files of sample `id`: slope, elevation, valid.
    std::vector<std::string> files_of(const std::string& id) const
    {
        const std::filesystem::path p = dir_ / id;
        cv::pseudo_label_file_options o;
        o.format = cv::risk_format::npy;
        return cv::pseudo_label_outputs({p.filename().string(), "", "", "", p.parent_path().string()}, o);
    }

    /// Whether the entry of `id` is complete.
    bool has(const std::string& id) const
    {
        const auto f = files_of(id);
        return std::all_of(f.begin(), f.end(), [](const auto& p) { return std::filesystem::is_regular_file(p); });
    }

    /// Computes the entries of `d` that are missing, on `threads` threads (0: the hardware's
    /// count). Writes settings.json first, or checks it (`check_settings`). Throws
    /// `argument_error` for a dataset without depth, a sample without depth map (naming its image)
    /// and the labeler's errors (naming the sample); entries finished before an error stay.
    void ensure(const dataset& d, unsigned threads, const progress_callback& progress = {}) const
    {
        const auto kind = d.depth_kind();
        if (!kind)
            throw argument_error("dataset '" + d.name() + "' has no teacher depth to compute pseudo-labels from");
        std::filesystem::create_directories(dir_);
        if (std::filesystem::exists(dir_ / "settings.json"))
            check_settings(*kind);
        else
            detail::write_atomically(dir_ / "settings.json", settings(*kind).dump(2) + "\n");

        std::vector<std::size_t> todo;
        for (std::size_t i = 0; i < d.size(); ++i)
            if (!has(d.files(i).id))
                todo.push_back(i);
        std::atomic<std::size_t> next{0};
        std::size_t done = 0;
        std::mutex mutex;
        std::exception_ptr failure;
        const auto work = [&] {
            for (std::size_t k = next++; k < todo.size(); k = next++) {
                try {
                    compute(d, todo[k], *kind);
                } catch (...) {
                    std::lock_guard<std::mutex> lock(mutex);
                    if (!failure)
                        failure = std::current_exception();
                    next = todo.size();  // stop the others after their current entry
                    return;
                }
                std::lock_guard<std::mutex> lock(mutex);
                ++done;
                if (progress)
                    progress(done, todo.size());
            }
        };
        const unsigned n = std::max(1u, std::min<unsigned>(threads ? threads : std::thread::hardware_concurrency(),
                                                            static_cast<unsigned>(std::max<std::size_t>(todo.size(), 1))));
        std::vector<std::thread> pool;
        for (unsigned t = 1; t < n; ++t)
            pool.emplace_back(work);
        work();
        for (auto& t : pool)
            t.join();
        if (failure)
            std::rethrow_exception(failure);
    }

    /// Fills `s.slope` and `s.elevation` (CV_32FC1, NaN where not valid) from the entry of `s.id`.
    /// Throws `argument_error` when the entry is missing or does not match the image's size, and
    /// the readers' `corrupt_file_error` or `io_error` for a file of the entry that does not read.
    void attach(sample& s) const
    {
        const auto f = files_of(s.id);
        if (!has(s.id))
            throw argument_error("the pseudo-label cache '" + dir_.string() + "' has no entry for sample '" + s.id +
                                 "' (expected '" + f[0] + "'; run ensure first)");
        ::cv::Mat slope = read_risk(f[0], s), elevation = read_risk(f[1], s);
        const auto valid = vita::cv::read_image<std::uint8_t>(f[2]);
        if (valid.extent.rows != s.image.rows || valid.extent.cols != s.image.cols || valid.extent.channels != 1)
            throw argument_error("'" + f[2] + "' does not match the size of sample '" + s.id + "'");
        const float nan = std::numeric_limits<float>::quiet_NaN();
        for (int r = 0; r < slope.rows; ++r)
            for (int c = 0; c < slope.cols; ++c)
                if (valid.values[static_cast<std::size_t>(r) * slope.cols + c] == 0) {
                    slope.at<float>(r, c) = nan;
                    elevation.at<float>(r, c) = nan;
                }
        s.slope = slope;
        s.elevation = elevation;
    }

private:
    ::cv::Mat read_risk(const std::string& file, const sample& s) const
    {
        const io::npy_array<float> a = io::read_npy<float>(file);
        if (a.shape.size() != 2 || a.shape[0] != s.image.rows || a.shape[1] != s.image.cols)
            throw argument_error("'" + file + "' has shape " + to_string(a.shape) + " but sample '" + s.id + "' is " +
                                 std::to_string(s.image.rows) + " x " + std::to_string(s.image.cols));
        ::cv::Mat m(s.image.rows, s.image.cols, CV_32FC1);
        std::copy(a.values.begin(), a.values.end(), m.ptr<float>(0));
        return m;
    }

    void compute(const dataset& d, std::size_t i, geometry::depth_kind kind) const
    {
        const sample s = d.load(i);
        if (s.depth.empty())
            throw argument_error("image '" + d.files(i).image.string() + "' has no depth map to compute pseudo-labels from");
        ::cv::Mat depth = s.depth.isContinuous() ? s.depth : s.depth.clone();
        std::vector<std::uint8_t> mask(static_cast<std::size_t>(s.label.total()));
        for (int r = 0; r < s.label.rows; ++r)
            for (int c = 0; c < s.label.cols; ++c)
                mask[static_cast<std::size_t>(r) * s.label.cols + c] = s.label.at<std::uint8_t>(r, c) == label_value::traversable;
        const geometry::image_view<const float> dv{depth.ptr<float>(0), depth.rows, depth.cols};
        const geometry::image_view<const std::uint8_t> mv{mask.data(), depth.rows, depth.cols};
        const auto labels = std::visit(
            [&](auto l) {
                l.input = kind;
                try {
                    return l(dv, mv);
                } catch (const vita::error& e) {
                    throw argument_error("pseudo-labels of sample '" + s.id + "' (depth '" + d.files(i).depth.string() +
                                         "'): " + std::string(e.what()).substr(6));
                }
            },
            labeler_);
        const auto f = files_of(s.id);
        std::filesystem::create_directories(std::filesystem::path(f[0]).parent_path());
        const shape_t shape{labels.slope.rows, labels.slope.cols};
        io::write_npy(f[0], labels.slope.values.data(), shape);
        io::write_npy(f[1], labels.elevation.values.data(), shape);
        std::vector<std::uint8_t> valid(labels.valid.values.size());
        std::transform(labels.valid.values.begin(), labels.valid.values.end(), valid.begin(),
                       [](float v) { return static_cast<std::uint8_t>(v != 0 ? 255 : 0); });
        vita::cv::write_image(f[2], valid.data(), {labels.slope.rows, labels.slope.cols, 1});
    }

    std::filesystem::path dir_;
    cache_labeler labeler_;
};

/// A dataset whose `load` also attaches the pseudo-labels of a cache.
class pseudo_labelled_dataset : public dataset
{
public:
    /// Throws `argument_error` when the cache's settings.json does not match (`check_settings`).
    pseudo_labelled_dataset(std::unique_ptr<dataset> d, pseudo_label_cache c) : d_(std::move(d)), cache_(std::move(c))
    {
        if (!d_->depth_kind())
            throw argument_error("dataset '" + d_->name() + "' has no teacher depth, so it has no pseudo-labels");
        cache_.check_settings(*d_->depth_kind());
    }
    std::string name() const override { return d_->name(); }
    std::size_t size() const override { return d_->size(); }
    const sample_files& files(std::size_t i) const override { return d_->files(i); }
    std::optional<geometry::depth_kind> depth_kind() const override { return d_->depth_kind(); }
    sample load(std::size_t i) const override
    {
        sample s = d_->load(i);
        cache_.attach(s);
        return s;
    }

private:
    std::unique_ptr<dataset> d_;
    pseudo_label_cache cache_;
};

/// `d` with the pseudo-labels of `c` attached by `load` (run `c.ensure(*d, …)` first).
inline std::unique_ptr<dataset> with_pseudo_labels(std::unique_ptr<dataset> d, pseudo_label_cache c)
{
    return std::make_unique<pseudo_labelled_dataset>(std::move(d), std::move(c));
}

}  // namespace vita::data
