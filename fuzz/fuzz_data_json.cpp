// libFuzzer target: the JSON (and CSV) readers of vita/data/ — the class map
// (label_encoding::class_map_file), the class remap (read_class_remap), the class table
// (read_class_table_csv), the synth manifest (synth_splits) and the pseudo-label cache's
// settings.json (pseudo_label_cache::check_settings). Each reads the same input bytes.
#include "fuzz_support.hpp"

#include <vita/data/class_remap.hpp>
#include <vita/data/label_encoding.hpp>
#include <vita/data/pseudo_label_cache.hpp>
#include <vita/data/synth_split.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    using vita::fuzz::expect_vita_errors_only;
    const auto json = vita::fuzz::write_input(data, size, "input.json");
    expect_vita_errors_only([&] { (void)vita::data::label_encoding::class_map_file(json); });
    expect_vita_errors_only([&] { (void)vita::data::label_encoding::class_map_file(json, std::uint8_t{255}); });
    expect_vita_errors_only([&] { (void)vita::data::read_class_remap(json); });
    expect_vita_errors_only([&] { (void)vita::data::read_class_table_csv(json, "id", "name"); });
    // The manifest and the cache settings have fixed names inside a folder.
    const auto folder = vita::fuzz::scratch();
    (void)vita::fuzz::write_input(data, size, "manifest.json");
    (void)vita::fuzz::write_input(data, size, "settings.json");
    expect_vita_errors_only([&] { (void)vita::data::synth_splits(folder); });
    expect_vita_errors_only([&] {
        vita::data::pseudo_label_cache{folder}.check_settings(vita::geometry::depth_kind::depth);
    });
    return 0;
}
