// Reading and writing torch.save files: the committed fixtures (written by Python's torch.save,
// see tests/data/checkpoint/README.md), vita's own writer, and every kind of bad file.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>

#include <torch/torch.h>

#include <vita/nn/checkpoint/archive.hpp>
#include <vita/nn/checkpoint/load.hpp>
#include <vita/nn/checkpoint/save.hpp>
#include <vita/nn/checkpoint/unpickler.hpp>

#include "support/errors.hpp"
#include "test_checkpoint_support.hpp"

namespace ck = vita::nn::checkpoint;
using Catch::Matchers::Contains;
using vita::test::checkpoint::fixture;
using vita::test::checkpoint::fixture_dirs;
using vita::test::checkpoint::scratch_dir;

namespace vita::test::checkpoint {

/// Writes a zip archive whose data.pkl is `pickle` and whose other records are given.
inline void write_archive(const std::string& path, const std::string& pickle,
                          const std::vector<std::pair<std::string, std::string>>& records = {})
{
    ck::archive_writer zip{path};
    zip.write_record("data.pkl", pickle.data(), pickle.size());
    for (const auto& [name, bytes] : records)
        zip.write_record(name, bytes.data(), bytes.size());
    zip.finish();
}

inline ck::value unpickle_bytes(const std::string& bytes)
{
    const ck::storage_loader no_storage = [](const std::string&, torch::Dtype, std::int64_t) -> torch::Tensor {
        throw std::logic_error("no storage expected");
    };
    return ck::unpickle(bytes.data(), bytes.size(), no_storage, "'test bytes'");
}

}  // namespace vita::test::checkpoint

using vita::test::checkpoint::unpickle_bytes;
using vita::test::checkpoint::write_archive;

TEST_CASE("the fixtures are read as committed and as written by this machine's Python torch", "[nn][checkpoint]")
{
    if (fixture_dirs().size() == 1)
        WARN("/usr/bin/python3 with torch not found: only the committed fixtures are read");
    CHECK(!fixture_dirs().empty());
}

TEST_CASE("a torch.save file of every tensor type loads with its values, shapes and strides", "[nn][checkpoint]")
{
    for (const auto& dir : fixture_dirs())
        DYNAMIC_SECTION("fixtures in " << dir)
        {
            const auto sd = ck::load_checkpoint(dir + "/tensors.pt");
            const std::vector<std::string> keys{"f32",    "f16",   "bf16", "f64",  "i64",        "i32",   "u8",
                                                "bool",   "scalar", "empty", "base", "transposed", "offset"};
            REQUIRE(sd.keys() == keys);  // file order

            CHECK(sd["f32"].scalar_type() == torch::kFloat);
            CHECK(torch::equal(sd["f32"], torch::arange(6, torch::kFloat).reshape({2, 3}) / 2));
            CHECK(sd["f16"].scalar_type() == torch::kHalf);
            CHECK(torch::equal(sd["f16"].to(torch::kFloat), torch::tensor({1.5f, -2.0f, 0.25f, 1024.0f})));
            CHECK(sd["bf16"].scalar_type() == torch::kBFloat16);
            CHECK(torch::equal(sd["bf16"].to(torch::kFloat), torch::tensor({1.0f, -0.5f, 3.0f})));
            CHECK(sd["f64"].scalar_type() == torch::kDouble);
            CHECK(sd["f64"][0].item<double>() == 0.1);
            CHECK(sd["f64"][1].item<double>() == -1e300);
            CHECK(sd["i64"].scalar_type() == torch::kLong);
            CHECK(torch::equal(sd["i64"], torch::tensor({std::int64_t{-1}, std::int64_t{1} << 40, std::int64_t{3}})));
            CHECK(torch::equal(sd["i32"], torch::tensor({-7, 7}, torch::kInt)));
            CHECK(torch::equal(sd["u8"], torch::tensor({0, 255}, torch::kByte)));
            CHECK(torch::equal(sd["bool"], torch::tensor({true, false, true})));
            CHECK(sd["scalar"].dim() == 0);
            CHECK(sd["scalar"].item<float>() == 3.25f);
            CHECK((sd["empty"].sizes() == c10::IntArrayRef{0, 3}));
        }
}

TEST_CASE("tensors that shared a storage when saved share it again, with their offsets and strides",
          "[nn][checkpoint]")
{
    for (const auto& dir : fixture_dirs())
        DYNAMIC_SECTION("fixtures in " << dir)
        {
            const auto sd = ck::load_checkpoint(dir + "/tensors.pt");
            const auto& base = sd["base"];
            const auto expected = torch::arange(12, torch::kFloat).reshape({3, 4});
            CHECK(torch::equal(base, expected));
            CHECK(torch::equal(sd["transposed"], expected.t()));
            CHECK((sd["transposed"].strides() == c10::IntArrayRef{1, 4}));
            CHECK(torch::equal(sd["offset"], expected.view(-1).slice(0, 5, 9)));
            CHECK(sd["offset"].storage_offset() == 5);
            CHECK(sd["transposed"].data_ptr() == base.data_ptr());
            CHECK(sd["offset"].data_ptr<float>() == base.data_ptr<float>() + 5);
            base.mul_(2);  // one storage: the views see the change
            CHECK(sd["offset"][0].item<float>() == 10.0f);
        }
}

TEST_CASE("the whole saved object is read: numbers, strings, lists, tuples, nested dicts and parameters",
          "[nn][checkpoint]")
{
    for (const auto& dir : fixture_dirs())
        DYNAMIC_SECTION("fixtures in " << dir)
        {
            const auto top = ck::read_checkpoint(dir + "/tensors.pt");
            const auto& d = top.as_dict();
            CHECK(d.at("epoch").as_int() == 7);
            CHECK(torch::equal(d.at("param").as_tensor(), torch::ones({2})));  // an nn.Parameter
            const auto& meta = d.at("meta").as_dict();
            CHECK(meta.at("name").as_string() == "fixture");
            CHECK(meta.at("lr").as_double() == 0.5);
            CHECK(meta.at("big").as_int() == std::int64_t{1} << 40);
            CHECK(meta.at("neg").as_int() == -300000);
            const auto& flags = meta.at("flags").as_list();
            REQUIRE(flags.size() == 3);
            CHECK(flags[0].as_bool());
            CHECK_FALSE(flags[1].as_bool());
            CHECK(flags[2].is_none());
            const auto& pair = meta.at("pair").as_tuple();
            REQUIRE(pair.size() == 2);
            CHECK(pair[1].as_int() == 2);
            CHECK(meta.at("nested").as_dict().at("x").as_int() == 1);
            CHECK_THROWS_WITH(meta.at("name").as_int(), Contains("expected int, found str"));
            CHECK_THROWS_WITH(meta.at("absent"), Contains("no key 'absent'"));
            CHECK(vita::test::throws_exactly<vita::missing_key_error>([&] { meta.at("absent"); }));
        }
}

TEST_CASE("a bare state dict with its _metadata and a protocol-4 pickle both load; a legacy file is named",
          "[nn][checkpoint]")
{
    for (const auto& dir : fixture_dirs())
        DYNAMIC_SECTION("fixtures in " << dir)
        {
            const auto bare = ck::load_checkpoint(dir + "/module.pt");
            const std::vector<std::string> keys{"0.weight",      "0.bias",        "1.weight",
                                                "1.bias",        "1.running_mean", "1.running_var",
                                                "1.num_batches_tracked"};
            CHECK(bare.keys() == keys);
            CHECK(bare["1.num_batches_tracked"].scalar_type() == torch::kLong);

            const auto path = dir + "/protocol4.pt";  // FRAME, SHORT_BINUNICODE, MEMOIZE, STACK_GLOBAL
            CHECK(ck::read_checkpoint(path).as_dict().at("long").as_string() == std::string(300, 'x'));
            CHECK(torch::equal(ck::load_checkpoint(path)["w"], torch::arange(4, torch::kFloat)));

            CHECK_THROWS_AS(ck::load_checkpoint(dir + "/legacy.pt"), vita::io_error);
            CHECK_THROWS_WITH(ck::load_checkpoint(dir + "/legacy.pt"),
                              Contains("is a bare pickle, not a zip archive: a legacy torch.save file"));
        }
}

TEST_CASE("vita's writer round-trips every value kind and tensor type", "[nn][checkpoint]")
{
    scratch_dir dir;
    const auto base = torch::arange(12, torch::kFloat).reshape({3, 4});
    ck::dict model;
    model.set("w", base.t());  // a non-contiguous view: saved as a contiguous copy
    model.set("h", torch::tensor({0.5, -1.0}).to(torch::kHalf));
    model.set("b", torch::tensor({1.0, 2.0}).to(torch::kBFloat16));
    model.set("l", torch::tensor({std::int64_t{-5}, std::int64_t{1} << 50}));
    model.set("s", torch::tensor(2.5));
    model.set("e", torch::zeros({0, 2}));
    ck::dict top;
    top.set("model", std::move(model));
    top.set("epoch", 12);
    top.set("ints", ck::list{0, 255, 256, 65535, 65536, -1, std::int64_t{-2147483648LL}, std::int64_t{1} << 40,
                             std::numeric_limits<std::int64_t>::min()});
    top.set("misc", ck::value::tuple({ck::value{}, true, false, -0.25, "text", ck::list{}, ck::dict{},
                                      ck::value::tuple({})}));
    const auto path = dir.file("own.pt");
    ck::write_checkpoint(path, std::move(top));

    const auto back = ck::read_checkpoint(path);
    const auto& d = back.as_dict();
    CHECK(d.at("epoch").as_int() == 12);
    const auto& ints = d.at("ints").as_list();
    const std::vector<std::int64_t> expected_ints{0,  255, 256, 65535, 65536, -1, -2147483648LL, std::int64_t{1} << 40,
                                                  std::numeric_limits<std::int64_t>::min()};
    REQUIRE(ints.size() == expected_ints.size());
    for (std::size_t i = 0; i < ints.size(); ++i)
        CHECK(ints[i].as_int() == expected_ints[i]);
    const auto& misc = d.at("misc").as_tuple();
    REQUIRE(misc.size() == 8);
    CHECK(misc[0].is_none());
    CHECK(misc[1].as_bool());
    CHECK_FALSE(misc[2].as_bool());
    CHECK(misc[3].as_double() == -0.25);
    CHECK(misc[4].as_string() == "text");
    CHECK(misc[5].as_list().empty());
    CHECK(misc[6].as_dict().empty());
    CHECK(misc[7].as_tuple().empty());

    const auto sd = ck::load_checkpoint(path);
    CHECK(torch::equal(sd["w"], base.t()));
    CHECK(sd["w"].is_contiguous());
    CHECK(sd["h"].scalar_type() == torch::kHalf);
    CHECK(torch::equal(sd["h"].to(torch::kFloat), torch::tensor({0.5f, -1.0f})));
    CHECK(sd["b"].scalar_type() == torch::kBFloat16);
    CHECK(torch::equal(sd["l"], torch::tensor({std::int64_t{-5}, std::int64_t{1} << 50})));
    CHECK(sd["s"].dim() == 0);
    CHECK((sd["e"].sizes() == c10::IntArrayRef{0, 2}));

    ck::archive_reader zip{path};
    const auto records = zip.records();  // LibTorch 2 adds .data/ records of its own
    const auto has = [&](const std::string& name) {
        return std::find(records.begin(), records.end(), name) != records.end();
    };
    for (const char* name : {"data.pkl", "byteorder", "data/0", "data/5"})
        CHECK(has(name));
    CHECK_FALSE(has("data/6"));
    CHECK((has("version") || has(".data/version")));
}

TEST_CASE("a file that is missing, not a zip archive or truncated is a named io_error",
          "[nn][checkpoint]")
{
    scratch_dir dir;
    CHECK_THROWS_MATCHES(ck::load_checkpoint(dir.file("absent.pt")), vita::io_error,
                         Catch::Matchers::Message("vita: cannot open checkpoint '" + dir.file("absent.pt") + "'"));

    const auto text = dir.file("notes.txt");
    vita::test::checkpoint::write_bytes(text, "hello, this is not a checkpoint\n");
    CHECK_THROWS_WITH(ck::load_checkpoint(text), Contains("'" + text + "' is not a checkpoint"));
    CHECK(vita::test::throws_exactly<vita::corrupt_file_error>([&] { ck::load_checkpoint(text); }));
    CHECK(vita::test::throws_exactly<vita::io_error>([&] { ck::load_checkpoint(dir.file("absent.pt")); }));

    const auto whole = vita::test::checkpoint::read_bytes(fixture("tensors.pt"));
    for (std::size_t keep : {whole.size() / 2, whole.size() - 10}) {
        const auto cut = dir.file("cut.pt");
        vita::test::checkpoint::write_bytes(cut, whole.substr(0, keep));
        CHECK_THROWS_AS(ck::load_checkpoint(cut), vita::io_error);
        CHECK_THROWS_WITH(ck::load_checkpoint(cut),
                          Contains("cannot read checkpoint '" + cut + "' (truncated or corrupt)"));
        CHECK(vita::test::throws_exactly<vita::corrupt_file_error>([&] { ck::load_checkpoint(cut); }));
    }
}

TEST_CASE("a zip archive without data.pkl, with a short storage record or with a bad pickle is a named io_error",
          "[nn][checkpoint]")
{
    scratch_dir dir;
    const auto path = dir.file("bad.pt");
    {
        ck::archive_writer zip{path};
        zip.write_record("other", "x", 1);
        zip.finish();
    }
    CHECK_THROWS_WITH(ck::load_checkpoint(path), Contains("checkpoint '" + path + "' has no record 'data.pkl'"));
    CHECK(vita::test::throws_exactly<vita::missing_key_error>([&] { ck::load_checkpoint(path); }));

    // A valid pickle of one tensor of 4 floats, whose record holds 3 bytes.
    const auto pickle = ck::pickle(ck::dict{}, [](const torch::Tensor&) { return std::string{}; });
    std::string one_tensor;
    {
        ck::dict d;
        d.set("w", torch::zeros({4}));
        one_tensor = ck::pickle(std::move(d), [](const torch::Tensor&) { return std::string("0"); });
    }
    write_archive(path, one_tensor, {{"data/0", "abc"}});
    CHECK_THROWS_WITH(ck::load_checkpoint(path),
                      Contains("checkpoint '" + path + "' is corrupt: record 'data/0' holds 3 bytes but its "
                               "storage of 4 Float elements needs 16"));
    CHECK(vita::test::throws_exactly<vita::corrupt_file_error>([&] { ck::load_checkpoint(path); }));
    write_archive(path, one_tensor);
    CHECK_THROWS_WITH(ck::load_checkpoint(path), Contains("has no record 'data/0'"));

    write_archive(path, std::string("\x80\x02}\xff.", 5));
    CHECK_THROWS_MATCHES(ck::load_checkpoint(path), vita::io_error,
                         Catch::Matchers::Message("vita: unsupported pickle opcode 0xff at offset 3 in '" + path +
                                                  "' (data.pkl)"));
    write_archive(path, pickle.substr(0, pickle.size() - 1));  // no STOP
    CHECK_THROWS_WITH(ck::load_checkpoint(path), Contains("truncated pickle"));
    CHECK(vita::test::throws_exactly<vita::corrupt_file_error>([&] { ck::load_checkpoint(path); }));

    write_archive(path, std::string("\x80\x02]q\x00.", 6));  // a list
    CHECK_THROWS_WITH(ck::load_checkpoint(path), Contains("holds an object of type list, not a dict of tensors"));
    write_archive(path, ck::pickle(ck::dict{}, {}).replace(3, 0, std::string("X\x01\x00\x00\x00kK\x01s", 9)));
    CHECK_THROWS_WITH(ck::load_checkpoint(path),  // {"k": 1}
                      Contains("entry 'k' of its top-level dict is of type int, where a state dict maps names"));
}

TEST_CASE("a record whose declared size the file cannot hold is refused before LibTorch allocates it",
          "[nn][checkpoint]")
{
    // docs/fuzzing.md #17: LibTorch 1.13 allocates a record's declared size before reading it.
    scratch_dir dir;
    const auto path = dir.file("big.pt");
    write_archive(path, ck::pickle(ck::dict{}, {}), {{"data/0", std::string(64, 'x')}});
    REQUIRE_NOTHROW(ck::archive_reader{path});
    const auto whole = vita::test::checkpoint::read_bytes(path);
    // the central-directory entry of archive/data/0: its compressed and uncompressed sizes
    const auto entry = whole.find(std::string("PK\x01\x02", 4));
    std::size_t at = std::string::npos;
    for (auto pos = entry; pos != std::string::npos; pos = whole.find(std::string("PK\x01\x02", 4), pos + 4))
        if (whole.compare(pos + 46, 14, "archive/data/0") == 0)
            at = pos;
    REQUIRE(at != std::string::npos);
    const auto patched = [&](std::uint32_t compressed, std::uint32_t size) {
        auto bytes = whole;
        for (int i = 0; i < 4; ++i) {
            bytes[at + 20 + i] = static_cast<char>(compressed >> (8 * i) & 0xFF);
            bytes[at + 24 + i] = static_cast<char>(size >> (8 * i) & 0xFF);
        }
        return bytes;
    };
    vita::test::checkpoint::write_bytes(path, patched(0x7FFFFFF0u, 0x7FFFFFF0u));
    CHECK_THROWS_WITH(ck::archive_reader{path},
                      Contains("record 'archive/data/0' declares 2147483632 bytes (2147483632 stored, method 0), which a "
                               "file of " + std::to_string(whole.size()) + " bytes cannot hold"));
    CHECK(vita::test::throws_exactly<vita::corrupt_file_error>([&] { ck::load_checkpoint(path); }));
    vita::test::checkpoint::write_bytes(path, patched(64, 65));  // a stored record whose two sizes differ
    CHECK_THROWS_WITH(ck::archive_reader{path}, Contains("record 'archive/data/0' declares 65 bytes (64 stored"));
    // a central directory larger than the bytes before its end record (LibTorch's writer makes a
    // zip64 archive, whose directory size is in the zip64 end record)
    auto cut = whole;
    const auto zip64 = cut.rfind(std::string("PK\x06\x06", 4));
    const auto eocd = cut.rfind(std::string("PK\x05\x06", 4));
    REQUIRE(eocd != std::string::npos);
    const auto size_at = zip64 != std::string::npos ? zip64 + 40 : eocd + 12;
    cut[size_at] = cut[size_at + 1] = cut[size_at + 2] = '\x7F';
    vita::test::checkpoint::write_bytes(path, cut);
    CHECK_THROWS_WITH(ck::archive_reader{path}, Contains("the central directory") && Contains("lies outside the file"));
}

TEST_CASE("the unpickler rejects code, unknown opcodes, bad structure and truncated input with offsets",
          "[nn][checkpoint]")
{
    CHECK_THROWS_WITH(unpickle_bytes("\x80\x02" "cos\nsystem\n."),
                      Contains("unsupported pickle global 'os.system' at offset 2 in 'test bytes'"));
    CHECK_THROWS_WITH(unpickle_bytes(std::string("\x80\x02J\x01\x00", 5)),
                      Contains("truncated pickle: the opcode needs 4 more bytes than the 2 left at offset 2"));
    CHECK_THROWS_WITH(unpickle_bytes("\x80\x06."), Contains("pickle protocol 6 is newer than 5"));
    CHECK_THROWS_WITH(unpickle_bytes("\x80\x02K\x01K\x02."), Contains("STOP with 2 values on the stack at offset 6"));
    CHECK_THROWS_WITH(unpickle_bytes("\x80\x02}K\x01" "a."), Contains("APPEND on a value of type dict at offset 5"));
    CHECK_THROWS_WITH(unpickle_bytes(std::string("\x80\x02h\x07.", 5)), Contains("memo entry 7 was never stored"));
    CHECK_THROWS_WITH(unpickle_bytes("\x80\x02" "ctorch\nFloatStorage\n)R."),
                      Contains("unsupported call of 'torch.FloatStorage'"));

    // LONG1 of every width, negative numbers, BINFLOAT and memo references.
    CHECK(unpickle_bytes(std::string("\x80\x02\x8a\x01\xff.", 6)).as_int() == -1);
    CHECK(unpickle_bytes(std::string("\x80\x02\x8a\x00.", 5)).as_int() == 0);
    CHECK(unpickle_bytes(std::string("\x80\x02\x8a\x03\x00\x00\x80.", 8)).as_int() == -8388608);
    CHECK(unpickle_bytes(std::string("\x80\x02\x8a\x02\x00\x01.", 7)).as_int() == 256);
    CHECK(unpickle_bytes(std::string("\x80\x02G\x3f\xf8\x00\x00\x00\x00\x00\x00.", 12)).as_double() == 1.5);
    const auto shared = unpickle_bytes(std::string("\x80\x02]q\x00(]q\x01h\x01" "e.", 13));
    const auto& outer = shared.as_list();
    REQUIRE(outer.size() == 2);
    CHECK(&outer[0].as_list() == &outer[1].as_list());  // one Python object, referred to twice
}

// Inputs of the fuzzing campaign (docs/fuzzing.md, "Findings"), each run by fuzz/fuzz_unpickler.
TEST_CASE("the unpickler refuses recursive objects, too deep nesting and overflowing tensor views", "[nn][checkpoint]")
{
    // A list appended to itself (`l = []; l.append(l)`, as pickle writes it: EMPTY_LIST BINPUT 0
    // BINGET 0 APPEND) was a reference cycle that leaked; DUP reaches the same.
    CHECK_THROWS_MATCHES(unpickle_bytes(std::string("\x80\x02]q\x00h\x00" "a.", 8)), vita::io_error,
                         Catch::Matchers::Message("vita: unsupported pickle: APPEND modifies a list after a second "
                                                  "reference to it was taken (a recursive object, which vita does not "
                                                  "read) at offset 7 in 'test bytes'"));
    CHECK_THROWS_WITH(unpickle_bytes("\x80\x02}2K\x01s."), Contains("SETITEM modifies a dict after a second reference"));
    CHECK_THROWS_WITH(unpickle_bytes("\x80\x02]2\x85" "a."), Contains("APPEND modifies a list after a second reference"));
    // A shared reference to a finished list still loads (the test above of BINGET in APPENDS).
    const auto pair = unpickle_bytes(std::string("\x80\x02(]q\x00h\x00t.", 10));  // (l, l)
    REQUIRE(pair.as_tuple().size() == 2);
    CHECK(&pair.as_tuple()[0].as_list() == &pair.as_tuple()[1].as_list());

    // 300000 nested lists (600 KB) overflowed the stack when the result was destroyed.
    const auto nested = [](std::size_t depth) {
        return "\x80\x02" + std::string(depth, ']') + std::string(depth - 1, 'a') + ".";
    };
    CHECK(unpickle_bytes(nested(ck::max_pickle_depth)).is(ck::value::kind::list));
    CHECK_THROWS_WITH(unpickle_bytes(nested(300000)), Contains("containers nested deeper than 1000 levels"));
    CHECK_THROWS_WITH(unpickle_bytes("\x80\x02" + std::string(1001, ')') + std::string(1000, '\x85') + "."),
                      Contains("containers nested deeper than 1000 levels"));

    // A view of 2^62 + 1 elements of stride 4 reaches element 2^64 = 0 (mod 2^64) of a storage of 4:
    // the signed overflow wrapped around into the storage and the view was accepted.
    // _rebuild_tensor_v2(storage of 4 floats, 0, (2^62 + 1,), (4,), False, OrderedDict())
    const ck::storage_loader four = [](const std::string&, torch::Dtype dtype, std::int64_t numel) {
        return torch::zeros({numel}, torch::TensorOptions().dtype(dtype));
    };
    using namespace std::string_literals;  // the pickle holds NUL bytes
    const auto big = "\x8a\x08\x01\x00\x00\x00\x00\x00\x00\x40"s;  // LONG1 2^62 + 1
    const auto pickle = "\x80\x02" "ctorch._utils\n_rebuild_tensor_v2\n(" "(X\x07\x00\x00\x00storage"
                        "ctorch\nFloatStorage\nX\x01\x00\x00\x00" "0" "X\x03\x00\x00\x00" "cpuK\x04tQ" "K\x00"
                        "("s + big + "t(K\x04t" "\x89" "ccollections\nOrderedDict\n)RtR.";
    const auto unpickle = [&](const std::string& bytes) { return ck::unpickle(bytes.data(), bytes.size(), four, "'view'"); };
    CHECK_THROWS_AS(unpickle(pickle), vita::io_error);
    CHECK_THROWS_WITH(unpickle(pickle), Contains("malformed tensor: sizes (4611686018427387905) and strides (4) overflow "
                                                 "64 bits at offset"));
    // The same view of 4 elements loads.
    auto fine = pickle;
    fine.replace(fine.find(big), big.size(), "K\x04");
    fine.replace(fine.find("(K\x04t\x89"), 4, "(K\x01t");
    CHECK(unpickle(fine).as_tensor().sizes() == torch::IntArrayRef{4});
}

TEST_CASE("a storage that declares more elements than its record holds is refused before multiplying", "[nn][checkpoint]")
{
    scratch_dir dir;
    const auto path = dir.file("huge.pt");
    // {"w": a float tensor on a storage that declares 2^62 elements}: numel × 4 bytes overflowed.
    std::string pickle;
    {
        ck::dict d;
        d.set("w", torch::zeros({4}));
        pickle = ck::pickle(std::move(d), [](const torch::Tensor&) { return std::string("0"); });
    }
    const std::string four = "K\x04tQ";  // numel 4 (BININT1), end of the persistent id tuple
    const auto at = pickle.find(four);
    REQUIRE(at != std::string::npos);
    pickle.replace(at, 2, "\x8a\x08" + std::string("\x00\x00\x00\x00\x00\x00\x00\x40", 8));
    write_archive(path, pickle, {{"data/0", std::string(16, '\0')}});
    CHECK_THROWS_MATCHES(ck::load_checkpoint(path), vita::io_error,
                         Catch::Matchers::Message("vita: checkpoint '" + path + "' is corrupt: record 'data/0' holds 16 "
                                                  "bytes but its storage declares 4611686018427387904 Float elements "
                                                  "of 4 bytes"));
}
