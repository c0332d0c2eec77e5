// The pseudo-label cache: computed once with vita::geometry, reused, never mixed with other
// settings, and equal to paper_pseudo_labeler on the same depth.
#ifdef VITA_WITH_OPENCV
#include <catch2/catch.hpp>

#include <cmath>

#include <vita/data/folder.hpp>
#include <vita/data/pseudo_label_cache.hpp>
#include <vita/data/synth_split.hpp>

#include "fixtures.hpp"
#include "support/errors.hpp"

namespace fs = std::filesystem;
using namespace vita::data;
using Catch::Matchers::Contains;

namespace {

/// The labeler's own result on sample s (label == 1 is traversable).
vita::geometry::pseudo_labels_result<vita::geometry::image<float>> direct(const sample& s, vita::geometry::depth_kind kind)
{
    std::vector<std::uint8_t> mask(s.label.total());
    for (int r = 0; r < s.label.rows; ++r)
        for (int c = 0; c < s.label.cols; ++c)
            mask[static_cast<std::size_t>(r) * s.label.cols + c] = s.label.at<std::uint8_t>(r, c) == 1;
    vita::geometry::paper_pseudo_labeler l;
    l.input = kind;
    const cv::Mat depth = s.depth.clone();
    return l(vita::geometry::image_view<const float>{depth.ptr<float>(0), depth.rows, depth.cols},
             vita::geometry::image_view<const std::uint8_t>{mask.data(), depth.rows, depth.cols});
}

}  // namespace

TEST_CASE("pseudo_label_cache computes paper_pseudo_labeler's values, reuses them and rejects other settings",
          "[dataset][pseudo_label_cache]")
{
    const auto root = vita::test::fresh_dir("pl_cache");
    vita::test::render_synth(root, 10, 32);
    const auto train = open_synth_split(root, "train");
    const auto dir = root / "pseudo_labels";
    pseudo_label_cache cache(dir, vita::geometry::paper_pseudo_labeler{});
    std::size_t calls = 0;
    cache.ensure(*train, 3, [&](std::size_t done, std::size_t total) {
        ++calls;
        CHECK(done <= total);
    });
    CHECK(calls == train->size());
    CHECK(fs::is_regular_file(dir / "settings.json"));
    CHECK(fs::is_regular_file(dir / "train" / (fs::path(train->files(0).id).filename().string() + "_slope.npy")));

    const auto kind = *train->depth_kind();
    for (std::size_t i = 0; i < train->size(); ++i) {
        sample s = train->load(i);
        cache.attach(s);
        const auto want = direct(s, kind);
        REQUIRE(s.slope.type() == CV_32FC1);
        bool same = true;
        std::size_t valid = 0;
        for (int r = 0; r < s.slope.rows; ++r)
            for (int c = 0; c < s.slope.cols; ++c) {
                const std::size_t k = static_cast<std::size_t>(r) * s.slope.cols + c;
                if (want.valid.values[k] != 0) {
                    ++valid;
                    same &= s.slope.at<float>(r, c) == want.slope.values[k] && s.elevation.at<float>(r, c) == want.elevation.values[k];
                } else {
                    same &= std::isnan(s.slope.at<float>(r, c)) && std::isnan(s.elevation.at<float>(r, c));
                }
            }
        CHECK(same);
        CHECK(valid > 0);
    }

    // reused: an entry that exists is not recomputed (a marked value survives a second ensure)
    const auto slope_file = cache.files_of(train->files(0).id)[0];
    auto a = vita::io::read_npy<float>(slope_file);
    a.values[0] = 0.125f;
    vita::io::write_npy(slope_file, a.values.data(), a.shape);
    const auto valid_file = cache.files_of(train->files(0).id)[2];
    vita::test::write_png(valid_file, cv::Mat(a.shape[0], a.shape[1], CV_8UC1, cv::Scalar::all(255)));
    cache.ensure(*train, 1);
    sample s0 = train->load(0);
    cache.attach(s0);
    CHECK(s0.slope.at<float>(0, 0) == 0.125f);
    // a missing entry is recomputed
    fs::remove(cache.files_of(train->files(1).id)[1]);
    CHECK_FALSE(cache.has(train->files(1).id));
    cache.ensure(*train, 2);
    CHECK(cache.has(train->files(1).id));

    // other settings: an error naming the setting, nothing recomputed
    vita::geometry::paper_pseudo_labeler steeper;
    steeper.beta = 2.0;
    pseudo_label_cache other(dir, steeper);
    CHECK_THROWS_AS(other.ensure(*train, 1), vita::argument_error);
    CHECK_THROWS_WITH(other.ensure(*train, 1), Contains("setting 'labeler/beta' = 3.0 but 2.0 is asked for"));
    CHECK_THROWS_WITH(pseudo_label_cache(dir, vita::geometry::robust_pseudo_labeler{}).ensure(*train, 1),
                      Contains("labeler/plane_fit/kind"));
    vita::geometry::paper_pseudo_labeler millimetres;  // the noise floor of occlusion edges is a setting too
    millimetres.depth_quantum = 0.001;
    CHECK_THROWS_WITH(pseudo_label_cache(dir, millimetres).ensure(*train, 1),
                      Contains("setting 'labeler/depth_quantum' = \"auto\" but 0.001 is asked for"));
    vita::geometry::paper_pseudo_labeler fewer_quanta;
    fewer_quanta.stencil.jump_quanta = 1.0;
    CHECK_THROWS_WITH(pseudo_label_cache(dir, fewer_quanta).ensure(*train, 1),
                      Contains("setting 'labeler/jump_quanta' = 2.0 but 1.0 is asked for"));
    CHECK_THROWS_WITH(cache.check_settings(vita::geometry::depth_kind::depth), Contains("'depth_kind' = \"inverse_depth\""));
    CHECK_THROWS_WITH(with_pseudo_labels(open_synth_split(root, "train"), other), Contains("labeler/beta"));

    // with_pseudo_labels: load attaches
    const auto labelled = with_pseudo_labels(open_synth_split(root, "train"), cache);
    const sample s1 = labelled->load(1);
    CHECK_FALSE(s1.slope.empty());
    CHECK_FALSE(s1.elevation.empty());

    // an entry that was never computed
    const auto val = open_synth_split(root, "val");
    sample v = val->load(0);
    CHECK_THROWS_WITH(cache.attach(v), Contains("no entry for sample '" + v.id + "'"));
    CHECK_THROWS_WITH(pseudo_label_cache(root / "nowhere").check_settings(kind), Contains("no settings.json"));

    // an entry whose file is corrupt: the .npy reader's own error, naming the file
    sample broken = train->load(2);
    const auto slope = cache.files_of(broken.id)[0];
    vita::test::write_text(slope, "not a numpy file");
    CHECK(vita::test::throws_exactly<vita::corrupt_file_error>([&] { cache.attach(broken); }));
    CHECK_THROWS_WITH(cache.attach(broken), "vita: '" + slope + "' is not a .npy file (bad magic)");
}

TEST_CASE("The cache fits the ground to label 1 only: ignore (255) is not ground", "[dataset][pseudo_label_cache]")
{
    // a folder copy of a synth split whose non-traversable pixels with depth are all "ignore"
    const auto root = vita::test::fresh_dir("pl_cache_ignore");
    vita::test::render_synth(root / "synth", 6, 32);
    const auto train = open_synth_split(root / "synth", "train");
    const auto folder = root / "folder";
    for (std::size_t i = 0; i < train->size(); ++i) {
        const sample s = train->load(i);
        const std::string stem = fs::path(s.id).filename().string();
        fs::create_directories(folder / "images");
        fs::copy_file(train->files(i).image, folder / "images" / (stem + ".png"));
        vita::test::write_npy(folder / "depth" / (stem + ".npy"), s.depth);
        vita::test::write_png(folder / "labels" / (stem + ".png"), vita::test::gray(32, 32, [&](int r, int c) {
                                  return s.label.at<std::uint8_t>(r, c) == 1 ? 1 : std::isfinite(s.depth.at<float>(r, c)) ? 255 : 0;
                              }));
    }
    folder_options o{label_encoding::binary_0_1()};
    o.depth_kind = vita::geometry::depth_kind::inverse_depth;
    const auto d = open_folder(folder, o);
    pseudo_label_cache cache(root / "cache");
    cache.ensure(*d, 2);
    for (std::size_t i = 0; i < d->size(); ++i) {
        sample s = d->load(i);
        cache.attach(s);
        const auto want = direct(s, vita::geometry::depth_kind::inverse_depth);
        bool same = true;
        for (int r = 0; r < 32; ++r)
            for (int c = 0; c < 32; ++c) {
                const std::size_t k = static_cast<std::size_t>(r) * 32 + c;
                same &= want.valid.values[k] == 0 ? std::isnan(s.elevation.at<float>(r, c))
                                                  : s.elevation.at<float>(r, c) == want.elevation.values[k];
            }
        CHECK(same);
    }
}
#endif
