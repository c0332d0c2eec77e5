// Dataset splits, samples and the folder layout.
#include <catch2/catch.hpp>

#include <filesystem>
#include <map>
#include <set>
#include <string>

#include <vita/core/error.hpp>
#include <vita/io/npy.hpp>
#include <vita/synth/dataset.hpp>

using namespace vita::synth;

namespace {

/// Records what would be written instead of encoding PNGs.
struct recording_writer
{
    mutable std::map<std::string, std::size_t> files;
    void write_rgb(const std::string& path, int w, int h, const std::uint8_t*) const { files[path] = std::size_t(w) * h * 3; }
    void write_gray(const std::string& path, int w, int h, const std::uint8_t*) const { files[path] = std::size_t(w) * h; }
};

}  // namespace

TEST_CASE("Splits follow the fractions, cover every scene once and hold out the cross-domain biomes", "[synth][dataset]")
{
    dataset_options o;
    o.scenes = 50;
    const auto plan = plan_splits(o);
    std::map<std::string, std::size_t> sizes;
    std::set<std::size_t> indices;
    for (const auto& p : plan)
        for (const auto& t : p.scenes) {
            ++sizes[p.name];
            CHECK(indices.insert(t.index).second);
            CHECK(t.split == p.name);
            if (p.name.rfind("test-", 0) == 0)
                CHECK(p.name == "test-" + std::string(name_of(t.biome)));
            else
                CHECK((t.biome == biome::forest || t.biome == biome::dry_grassland));
        }
    CHECK(indices.size() == 50);
    CHECK(sizes["train"] == 30);
    CHECK(sizes["val"] == 5);
    CHECK(sizes["test"] == 5);
    CHECK(sizes["test-snow"] == 5);
    CHECK(sizes["test-park"] == 5);
    CHECK(apportion(7, {0.5, 0.5}) == std::vector<std::size_t>{4, 3});
}

TEST_CASE("Bad dataset options are rejected with vita::argument_error", "[synth][dataset]")
{
    dataset_options o;
    o.fractions = {0.8, -0.1, 0.1, 0.2};
    CHECK_THROWS_AS(plan_splits(o), vita::argument_error);
    CHECK_THROWS_WITH(plan_splits(o), Catch::Contains("split-fractions") && Catch::Contains(">= 0"));
    o.fractions = {0.5, 0.1, 0.1, 0.1};
    CHECK_THROWS_WITH(plan_splits(o), Catch::Contains("sum to 1"));
    o = {};
    o.cross_domain.clear();
    CHECK_THROWS_WITH(plan_splits(o), Catch::Contains("no cross-domain biome"));
    o = {};
    o.scenes = 0;
    CHECK_THROWS_WITH(plan_splits(o), Catch::Contains("'scenes'"));
    o = {};
    o.size = 0;
    CHECK_THROWS_WITH(plan_splits(o), Catch::Contains("'size'"));
    o = {};
    o.annotators.push_back(o.annotators[0]);
    CHECK_THROWS_WITH(plan_splits(o), Catch::Contains("twice"));
}

TEST_CASE("A sample is written in the documented layout and its arrays read back", "[synth][dataset]")
{
    dataset_options o;
    o.scenes = 4;
    o.size = 64;
    const auto plan = plan_splits(o);
    const sample s = make_sample(o, plan[0].scenes[0]);
    CHECK(s.annotators.size() == o.annotators.size());
    CHECK(s.record.picked_annotator < o.annotators.size());
    const auto dir = (std::filesystem::temp_directory_path() / "vita_synth_test" / plan[0].name).string();
    std::filesystem::remove_all(dir);
    make_split_folders(dir, o.annotators);
    recording_writer w;
    write_sample(s, dir, o.annotators, w);
    const std::string id = plan[0].scenes[0].id();
    CHECK(id == "000000");
    CHECK(w.files.at(dir + "/images/" + id + ".png") == 64 * 64 * 3);
    for (const char* sub : {"labels", "traversable", "eval", "truth/shadow", "annotators/conservative", "annotators/liberal"})
        CHECK(w.files.count(dir + "/" + sub + "/" + id + ".png") == 1);
    const auto depth = vita::io::read_npy<float>(dir + "/truth/depth/" + id + ".npy");
    CHECK(depth.shape == vita::shape_t{64, 64});
    CHECK(depth.values == s.truth.depth);
    CHECK(vita::io::read_npy<float>(dir + "/truth/normal/" + id + ".npy").shape == vita::shape_t{64, 64, 3});
    CHECK(vita::io::read_npy<std::uint16_t>(dir + "/truth/instance/" + id + ".npy").values == s.truth.instance);
    for (const char* sub : {"depth", "truth/slope", "truth/elevation"})
        CHECK(std::filesystem::exists(dir + "/" + sub + "/" + id + ".npy"));
    std::filesystem::remove_all(std::filesystem::path(dir).parent_path());
}

TEST_CASE("The same dataset seed gives the same samples", "[synth][dataset]")
{
    dataset_options o;
    o.scenes = 3;
    o.size = 48;
    const auto a = plan_splits(o), b = plan_splits(o);
    const sample x = make_sample(o, a[0].scenes[1]), y = make_sample(o, b[0].scenes[1]);
    CHECK(x.truth.rgb == y.truth.rgb);
    CHECK(x.annotators == y.annotators);
    CHECK(x.evaluation == y.evaluation);
    o.seed = 1;
    CHECK(make_sample(o, plan_splits(o)[0].scenes[1]).truth.rgb != x.truth.rgb);
}
