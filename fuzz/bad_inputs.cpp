// The bad-input table of docs/bad-input.md: every reader of untrusted bytes given each class of
// malformed input, and the error it gives — the actual exception type and message, produced by
// running the reader, so that the table cannot drift from the code. scripts/fuzz.sh --table
// rewrites docs/bad-input.md from this program's output; the smoke run (scripts/test.sh) fails
// when the committed table differs from it.
//   bad_inputs <scratch folder>   (file names in the messages are shown relative to it)
#include <cxxabi.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <string>
#include <typeinfo>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include <vita/cv/image_io.hpp>
#include <vita/cv/pseudo_label_files.hpp>
#include <vita/data/class_remap.hpp>
#include <vita/data/label_encoding.hpp>
#include <vita/data/pseudo_label_cache.hpp>
#include <vita/data/read.hpp>
#include <vita/data/synth_split.hpp>
#include <vita/io/npy.hpp>
#include <vita/nn/checkpoint/archive.hpp>
#include <vita/nn/checkpoint/load.hpp>
#include <vita/nn/checkpoint/pickler.hpp>
#include <vita/nn/checkpoint/unpickler.hpp>

#include "../tests/support/png.hpp"
#include "config_file.hpp"
#include "sam2_config.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::string_literals;  // pickles and archives hold NUL bytes
fs::path dir;

std::string file(const std::string& name, const std::string& bytes)
{
    const auto path = (dir / name).string();
    std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return path;
}

std::string demangled(const std::type_info& t)
{
    int status = 0;
    std::unique_ptr<char, void (*)(void*)> name(abi::__cxa_demangle(t.name(), nullptr, nullptr, &status), std::free);
    return status == 0 ? name.get() : t.name();
}

std::string cell(std::string s)
{
    const std::string prefix = dir.string() + "/";
    for (std::size_t at; (at = s.find(prefix)) != std::string::npos;)
        s.erase(at, prefix.size());
    for (std::size_t at = 0; (at = s.find_first_of("|\n`", at)) != std::string::npos; at += 2)
        s.replace(at, 1, s[at] == '|' ? "\\|" : s[at] == '`' ? "'" : " ");
    return s;
}

std::string reader_now;
bool any_escape = false;

void reader(const std::string& name, const std::string& doc)
{
    reader_now = name;
    std::cout << "\n### `" << name << "`\n\n" << doc << "\n\n| malformed input | error type | message |\n|---|---|---|\n";
}

void row(const std::string& input, const std::function<void()>& read)
{
    std::string type, message;
    try {
        read();
        type = "(accepted)";
    } catch (const vita::error& e) {
        type = demangled(typeid(e)), message = e.what();
    } catch (const vita::io_error& e) {
        type = demangled(typeid(e)), message = e.what();
    } catch (const vita::numeric_error& e) {
        type = demangled(typeid(e)), message = e.what();
    } catch (const CLI::Error& e) {
        type = demangled(typeid(e)) + " (a usage error of the command)", message = e.what();
    } catch (const std::exception& e) {
        type = "**not a vita error: " + demangled(typeid(e)) + "**", message = e.what();
        any_escape = true;
    }
    std::cout << "| " << cell(input) << " | `" << type << "` | " << cell(message) << " |\n";
}

std::string npy(const std::string& dict, const std::string& payload, char major = 1)
{
    std::string header = dict;
    header.append((64 - (10 + header.size() + 1) % 64) % 64, ' ');
    header.push_back('\n');
    std::string out = "\x93NUMPY";
    out += {major, 0, static_cast<char>(header.size() & 0xff), static_cast<char>(header.size() >> 8)};
    return out + header + payload;
}

std::string f4_header(const std::string& shape, const std::string& descr = "<f4", const std::string& order = "False")
{
    return "{'descr': '" + descr + "', 'fortran_order': " + order + ", 'shape': " + shape + ", }";
}

std::string png_of(const ::cv::Mat& m)
{
    std::vector<unsigned char> bytes;
    ::cv::imencode(".png", m, bytes);
    return std::string(bytes.begin(), bytes.end());
}

void npy_rows()
{
    reader("vita::io::read_npy<T>", "include/vita/io/npy.hpp: `.npy` arrays (depth maps, label masks, cached pseudo-labels).");
    const auto read = [](const std::string& p) { return [p] { (void)vita::io::read_npy<float>(p); }; };
    const std::string six(24, '\0');
    row("missing file", read((dir / "missing.npy").string()));
    row("empty file (0 bytes)", read(file("empty.npy", "")));
    row("wrong magic (a text file)", read(file("text.npy", "not a numpy file")));
    row("truncated in the header", read(file("cut.npy", std::string("\x93NUMPY\x01\x00\x40", 9))));
    row("unsupported format version 4", read(file("v4.npy", npy(f4_header("(2, 3)"), six, 4))));
    row("header length 4 GiB (version 2)", read(file("hlen.npy", std::string("\x93NUMPY\x02\x00\xff\xff\xff\xff", 12))));
    row("no 'descr' key", read(file("nodescr.npy", npy("{'fortran_order': False, 'shape': (2, 3), }", six))));
    row("no 'shape' key", read(file("noshape.npy", npy("{'descr': '<f4', 'fortran_order': False, }", six))));
    row("Fortran order", read(file("fortran.npy", npy(f4_header("(2, 3)", "<f4", "True"), six))));
    row("big-endian dtype '>f4'", read(file("be.npy", npy(f4_header("(2, 3)", ">f4"), six))));
    row("object dtype '|O'", read(file("obj.npy", npy(f4_header("(2, 3)", "|O"), six))));
    row("complex dtype '<c8'", read(file("c8.npy", npy(f4_header("(2, 3)", "<c8"), six))));
    row("malformed shape '(2, x)'", read(file("shape.npy", npy(f4_header("(2, x)"), six))));
    row("unterminated shape '(2, 3'", read(file("paren.npy", npy("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3", six))));
    row("negative extent '(-2, 3)'", read(file("neg.npy", npy(f4_header("(-2, 3)"), six))));
    row("extent over 2^63 '(9223372036854775808,)'", read(file("big.npy", npy(f4_header("(9223372036854775808,)"), six))));
    row("2^40 elements declared in a 100-byte file", read(file("huge.npy", npy(f4_header("(1048576, 1048576)"), std::string(36, '\0')))));
    row("shape whose product overflows 64 bits", read(file("ovf.npy", npy(f4_header("(4294967296, 4294967296, 2)"), ""))));
    std::string ones;
    for (int i = 0; i < 33; ++i)
        ones += "1,";
    row("33 dimensions", read(file("dims.npy", npy(f4_header("(" + ones + ")"), six))));
    row("data truncated (23 of 24 bytes)", read(file("short.npy", npy(f4_header("(2, 3)"), six.substr(0, 23)))));
    std::string big(16, '\0');
    const double values[2] = {1.0, 1e300};
    std::memcpy(big.data(), values, 16);
    const auto f8 = file("f8.npy", npy(f4_header("(2,)", "<f8"), big));
    row("float64 1e300 read as int64 (a label mask)", [f8] { (void)vita::io::read_npy<std::int64_t>(f8); });
    const double nan[2] = {std::nan(""), 0.0};
    std::memcpy(big.data(), nan, 16);
    const auto f8n = file("nan.npy", npy(f4_header("(2,)", "<f8"), big));
    row("float64 NaN read as uint8", [f8n] { (void)vita::io::read_npy<std::uint8_t>(f8n); });
}

void image_rows()
{
    reader("vita::cv::read_image<T>", "include/vita/cv/image_io.hpp (and, with the same checks, vita::cv::read_depth / read_traversable of include/vita/cv/pseudo_label_files.hpp).");
    const auto read8 = [](const std::string& p) { return [p] { (void)vita::cv::read_image<std::uint8_t>(p); }; };
    const ::cv::Mat grey(4, 6, CV_8UC1, ::cv::Scalar(1));
    const auto good = png_of(grey);
    row("missing file", read8((dir / "missing.png").string()));
    row("empty file (0 bytes)", read8(file("empty.png", "")));
    row("not an image (text)", read8(file("text.png", "hello")));
    row("PNG truncated to half", read8(file("half.png", good.substr(0, good.size() / 2))));
    auto bad_crc = good;
    bad_crc[good.size() - 20] ^= 0x55;
    row("PNG with a corrupt IDAT byte (bad CRC)", read8(file("crc.png", bad_crc)));
    row("PNG declaring 0 x 0 pixels", read8(file("zero.png", vita::test::png_declaring(0, 0, 8, 0, std::string(10, '\0')))));
    row("PNG declaring 30000 x 30000 pixels in 67 bytes", read8(file("big.png", vita::test::png_declaring(30000, 30000, 8, 0, std::string(10, '\0')))));
    row("PNG over OpenCV's 2^30-pixel limit (1 MB file)", read8(file("limit.png", vita::test::png_declaring(32768, 32769, 8, 0, std::string(1100000, '\0')))));
    row("16-bit PNG read as 8-bit", read8(file("deep.png", png_of(::cv::Mat(2, 2, CV_16UC1, ::cv::Scalar(500))))));
    const auto rgb = file("rgb.png", png_of(::cv::Mat(2, 2, CV_8UC3, ::cv::Scalar(1, 2, 3))));
    row("vita::cv::read_traversable: 3-channel PNG", [rgb] { (void)vita::cv::read_traversable(rgb, std::nullopt); });
    row("vita::cv::read_depth: 8-bit PNG", [p = file("d8.png", good)] { (void)vita::cv::read_depth(p, 0.001); });
    row("vita::cv::read_depth: depth_scale 0", [p = file("d16.png", png_of(::cv::Mat(2, 2, CV_16UC1)))] { (void)vita::cv::read_depth(p, 0.0); });
    const auto cube = file("cube.npy", npy(f4_header("(1, 1, 1)"), std::string(4, '\0')));
    row("vita::cv::read_depth: 3-d .npy", [cube] { (void)vita::cv::read_depth(cube, 1.0); });

    reader("vita::data::read_rgb / read_raw_label / read_depth", "include/vita/data/read.hpp: the files of a dataset sample.");
    row("read_rgb: missing file", [] { (void)vita::data::read_rgb(dir / "missing.png"); });
    row("read_rgb: corrupt PNG (truncated)", [p = file("half2.png", good.substr(0, good.size() / 2))] { (void)vita::data::read_rgb(p); });
    row("read_rgb: zero-size file", [p = file("empty2.png", "")] { (void)vita::data::read_rgb(p); });
    row("read_raw_label: PNG declaring 30000 x 30000 (16-bit)", [p = file("big16.png", vita::test::png_declaring(30000, 30000, 16, 0, std::string(10, '\0')))] { (void)vita::data::read_raw_label(p); });
    row("read_raw_label: 3-channel PNG", [rgb] { (void)vita::data::read_raw_label(rgb); });
    row("read_depth: 8-bit PNG", [p = file("d8b.png", good)] { (void)vita::data::read_depth(p, 0.001); });
    row("read_depth: depth_scale NaN", [p = file("d16b.png", png_of(::cv::Mat(2, 2, CV_16UC1)))] { (void)vita::data::read_depth(p, std::nan("")); });
    row("read_depth: .npy of shape (0, 3)", [p = file("d0.npy", npy(f4_header("(0, 3)"), ""))] { (void)vita::data::read_depth(p, 1.0); });
    row("read_depth: truncated .npy", [p = file("dcut.npy", npy(f4_header("(2, 3)"), std::string(5, '\0')))] { (void)vita::data::read_depth(p, 1.0); });
}

void json_rows()
{
    using vita::data::label_encoding;
    reader("vita::data::label_encoding::class_map_file", "include/vita/data/label_encoding.hpp: `--class-map` JSON.");
    const auto map = [](const std::string& text) { return [p = file("map.json", text)] { (void)label_encoding::class_map_file(p); }; };
    row("missing file", [] { (void)label_encoding::class_map_file(dir / "missing.json"); });
    row("empty file", map(""));
    row("not JSON", map("{\"0\": 1,"));
    row("a JSON array", map("[0, 1]"));
    row("a key that is not an integer", map("{\"road\": 1}"));
    row("a key over 2^63", map("{\"99999999999999999999\": 1}"));
    row("a value other than 0, 1, 255", map("{\"0\": 7}"));
    row("a value of the wrong type (string)", map("{\"0\": \"yes\"}"));
    row("a value NaN-like (1e400)", map("{\"0\": 1e400}"));
    row("'traversable' not a list", map("{\"traversable\": 3}"));
    row("'classes' entry without 'id'", map("{\"classes\": [{\"name\": \"x\"}], \"traversable\": [1]}"));
    row("an id listed twice", map("{\"classes\": [{\"id\": 1}, {\"id\": 1}], \"traversable\": [1]}"));

    reader("vita::data::read_class_remap", "include/vita/data/class_remap.hpp: `--remap` JSON (data/remaps/).");
    const auto remap = [](const std::string& text) { return [p = file("remap.json", text)] { (void)vita::data::read_class_remap(p); }; };
    row("missing file", [] { (void)vita::data::read_class_remap(dir / "missing.json"); });
    row("not JSON", remap("classes: road"));
    row("missing key 'classes'", remap("{\"name\": \"x\"}"));
    row("'classes' a list", remap("{\"classes\": [1]}"));
    row("a value of 2", remap("{\"classes\": {\"road\": 2}}"));
    row("a value of the wrong type (float)", remap("{\"classes\": {\"road\": 0.5}}"));
    row("'name' not a string", remap("{\"name\": 3, \"classes\": {}}"));

    reader("vita::data::read_class_table_csv", "include/vita/data/class_remap.hpp: a dataset's CSV class table.");
    const auto csv = [](const std::string& text) { return [p = file("table.csv", text)] { (void)vita::data::read_class_table_csv(p, "id", "name"); }; };
    row("empty file", csv(""));
    row("missing column 'name'", csv("id,colour\n0,black\n"));
    row("an id that is not an integer", csv("id,name\nx,road\n"));
    row("a row with fewer fields", csv("id,name\n3\n"));
    row("an unterminated quote", csv("id,name\n1,\"road\n"));
    row("header only", csv("id,name\n"));

    reader("vita::data::synth_splits", "include/vita/data/synth_split.hpp: the `manifest.json` of a `vita synth` dataset.");
    const auto manifest = [](const std::string& text) {
        return [text] {
            file("manifest.json", text);
            (void)vita::data::synth_splits(dir);
        };
    };
    row("not JSON", manifest("{"));
    row("missing key 'scenes'", manifest("{}"));
    row("a scene without 'split'", manifest("{\"scenes\": [{}]}"));
    row("'split' not a string", manifest("{\"scenes\": [{\"split\": 1}]}"));

    reader("vita::data::pseudo_label_cache::check_settings", "include/vita/data/pseudo_label_cache.hpp: a cache folder's `settings.json`.");
    const auto settings = [](const std::string& text) {
        return [text] {
            file("settings.json", text);
            vita::data::pseudo_label_cache{dir}.check_settings(vita::geometry::depth_kind::depth);
        };
    };
    row("not JSON", settings("{\"depth_kind\": "));
    row("a JSON number", settings("3"));
    row("empty object (missing keys)", settings("{}"));
    row("a setting of the wrong type", settings("{\"depth_kind\": 1}"));
    row("NaN-like value (1e400 for beta)", settings("{\"labeler\": {\"beta\": 1e400}}"));
}

void checkpoint_rows()
{
    namespace ck = vita::nn::checkpoint;
    reader("vita::nn::checkpoint::load_checkpoint", "include/vita/nn/checkpoint/{archive,load,unpickler}.hpp: `torch.save` files (`--checkpoint`).");
    const auto load = [](const std::string& p) { return [p] { (void)ck::load_checkpoint(p); }; };
    const auto archive = [](const std::string& name, const std::string& pickle,
                            const std::vector<std::pair<std::string, std::string>>& records = {}) {
        const auto path = (dir / name).string();
        ck::archive_writer zip{path};
        zip.write_record("data.pkl", pickle.data(), pickle.size());
        for (const auto& [record, bytes] : records)
            zip.write_record(record, bytes.data(), bytes.size());
        zip.finish();
        return path;
    };
    ck::dict d;
    d.set("w", torch::zeros({4}));
    const std::string one = ck::pickle(ck::value(std::move(d)), [](const torch::Tensor&) { return std::string("0"); });
    const auto good = archive("good.pt", one, {{"data/0", std::string(16, '\0')}});
    std::ifstream in(good, std::ios::binary);
    const std::string zip((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    row("missing file", load((dir / "missing.pt").string()));
    row("empty file", load(file("empty.pt", "")));
    row("wrong magic (text)", load(file("text.pt", "hello world")));
    row("a bare pickle (legacy torch.save)", load(file("legacy.pt", "\x80\x02}q\x00."s)));
    row("zip truncated to half", load(file("half.pt", zip.substr(0, zip.size() / 2))));
    auto moved = zip;
    moved[zip.size() - 6] ^= 0x01;  // the central directory's offset
    row("zip with a wrong central-directory offset", load(file("offset.pt", moved)));
    row("zip without data.pkl", [&] {
        const auto p = (dir / "nopkl.pt").string();
        ck::archive_writer w{p};
        w.write_record("other", "x", 1);
        w.finish();
        (void)ck::load_checkpoint(p);
    });
    row("version record not a number", load(archive("version.pt", "\x80\x02}.", {{".data/version", "x"}})));
    row("storage record missing", load(archive("norecord.pt", one)));
    row("storage record shorter than declared", load(archive("short.pt", one, {{"data/0", "abc"}})));
    auto huge = one;
    huge.replace(huge.find("K\x04tQ"), 2, "\x8a\x08" + std::string("\x00\x00\x00\x00\x00\x00\x00\x40", 8));
    row("storage declaring 2^62 elements", load(archive("huge.pt", huge, {{"data/0", std::string(16, '\0')}})));
    auto negative = one;
    negative.replace(negative.find("K\x04tQ"), 2, "J\xff\xff\xff\xff");
    row("storage declaring -1 elements", load(archive("negative.pt", negative, {{"data/0", std::string(16, '\0')}})));
    row("unknown opcode in data.pkl", load(archive("opcode.pt", std::string("\x80\x02}\xff.", 5))));
    row("data.pkl truncated (no STOP)", load(archive("nostop.pt", one.substr(0, one.size() - 1), {{"data/0", std::string(16, '\0')}})));
    row("top level a list, not a dict", load(archive("list.pt", "\x80\x02]q\x00."s)));
    row("a state-dict entry that is not a tensor", load(archive("int.pt", "\x80\x02}X\x01\x00\x00\x00kK\x01s."s)));
    row("byte order 'big'", load(archive("be.pt", one, {{"data/0", std::string(16, '\0')}, {"byteorder", "big"}})));

    reader("vita::nn::checkpoint::unpickle", "include/vita/nn/checkpoint/unpickler.hpp: the `data.pkl` of a checkpoint (here without its archive).");
    const ck::storage_loader zeros = [](const std::string&, torch::Dtype dtype, std::int64_t numel) {
        return torch::zeros({numel}, torch::TensorOptions().dtype(dtype));
    };
    const auto pickle = [&](const std::string& bytes) {
        return [bytes, &zeros] { (void)ck::unpickle(bytes.data(), bytes.size(), zeros, "'data.pkl'"); };
    };
    row("empty", pickle(""));
    row("protocol 6", pickle("\x80\x06."));
    row("code: GLOBAL os.system", pickle("\x80\x02" "cos\nsystem\n."));
    row("truncated BININT", pickle(std::string("\x80\x02J\x01\x00", 5)));
    row("BINUNICODE8 of 2^63 bytes", pickle("\x80\x02\x8d" + std::string("\x00\x00\x00\x00\x00\x00\x00\x80", 8) + "."));
    row("GLOBAL without a line end", pickle("\x80\x02" "ctorch"));
    row("STOP with two values", pickle("\x80\x02K\x01K\x02."));
    row("APPEND on a dict", pickle("\x80\x02}K\x01" "a."));
    row("POP on an empty stack", pickle("\x80\x02" "0."));
    row("memo entry never stored", pickle(std::string("\x80\x02h\x07.", 5)));
    row("a list that contains itself", pickle(std::string("\x80\x02]q\x00h\x00" "a.", 8)));
    row("lists nested 300000 deep", pickle("\x80\x02" + std::string(300000, ']') + std::string(299999, 'a') + "."));
    row("REDUCE of a storage type", pickle("\x80\x02" "ctorch\nFloatStorage\n)R."));
    const std::string big = "\x8a\x08" + std::string("\x01\x00\x00\x00\x00\x00\x00\x40", 8);
    const std::string view = "\x80\x02" "ctorch._utils\n_rebuild_tensor_v2\n(" "(X\x07\x00\x00\x00storage"
                             "ctorch\nFloatStorage\nX\x01\x00\x00\x00" "0" "X\x03\x00\x00\x00" "cpuK\x04tQ" "K\x00"s;
    const std::string tail = "\x89" "ccollections\nOrderedDict\n)RtR.";
    row("tensor view of 2^62 + 1 elements, stride 4, on a storage of 4", pickle(view + "(" + big + "t(K\x04t" + tail));
    row("tensor view reaching past its storage", pickle(view + "(K\x05t(K\x01t" + tail));
    row("negative tensor size", pickle(view + "(J\xff\xff\xff\xfft(K\x01t" + tail));
}

void config_rows()
{
    reader("vita::app::read_vita_config", "apps/vita/config_file.hpp + include/vita/nn/vita_model/config.hpp: `vita train/eval --config` YAML.");
    const auto config = [](const std::string& text) {
        return [p = file("config.yaml", text)] { (void)vita::app::read_vita_config({p}); };
    };
    row("neither a preset nor a file", [] { (void)vita::app::read_vita_config({"a9-nothing"}); });
    row("empty file", config(""));
    row("not YAML (unclosed bracket)", config("trunk: {embed_dim: 48"));
    row("a YAML list, not a map", config("- image_size\n"));
    row("unknown key", config("imagesize: 128\n"));
    row("key given twice", config("image_size: 128\nimage_size: 256\n"));
    row("wrong type: string for an integer", config("image_size: large\n"));
    row("wrong type: map for an integer", config("image_size: {a: 1}\n"));
    row("integer over 2^63", config("image_size: 99999999999999999999\n"));
    row("NaN for a number (.nan)", config("lambda_geo: .nan\n"));
    row("infinity for a number (.inf)", config("confidence_alpha: .inf\n"));
    row("negative size", config("image_size: -128\n"));
    row("key without a value", config("image_size:\n"));
    row("bad enum value", config("fusion: average\n"));
    row("bad boolean", config("aux_depth: maybe\n"));
    row("perspective index out of range", config("perspectives:\n  - {focal_alpha: 0.2}\nperspectives.99.focal_alpha: 0.2\n"));
    row("list item of the wrong type in trunk.stages", config("trunk:\n  stages: [1, x, 2, 1]\n"));
    row("a key that is a YAML list", config("? [a, b]\n: 1\n"));
    std::string bomb = "a0: &a0 [1, 1]\n";
    for (int i = 1; i < 24; ++i)
        bomb += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [*a" + std::to_string(i - 1) + ", *a" +
                std::to_string(i - 1) + "]\n";
    row("YAML aliases of aliases, 24 levels (2^24 values)", config(bomb));

    reader("vita::app::sam2_options_from_yaml", "apps/vita/sam2_config.hpp: official SAM2 YAML configs (`vita sam2 --config`).");
    const auto sam2 = [](const std::string& text) {
        return [p = file("sam2.yaml", text)] { (void)vita::app::sam2_options_from_yaml(p, std::nullopt); };
    };
    const std::string head = "model:\n  _target_: sam2.modeling.sam2_base.SAM2Base\n";
    const std::string enc = "  image_encoder:\n    _target_: sam2.modeling.backbones.image_encoder.ImageEncoder\n    scalp: 1\n";
    const std::string trunk = "    trunk:\n      _target_: sam2.modeling.backbones.hieradet.Hiera\n";
    const std::string neck = "    neck:\n      _target_: sam2.modeling.backbones.image_encoder.FpnNeck\n      d_model: 256\n"
                             "      backbone_channel_list: [768, 384, 192, 96]\n";
    row("missing file", [] { (void)vita::app::sam2_options_from_yaml((dir / "missing.yaml").string(), std::nullopt); });
    row("empty file", sam2(""));
    row("not YAML", sam2("model: [\n"));
    row("a scalar document", sam2("model\n"));
    row("missing key 'model'", sam2("other: 1\n"));
    row("a key that is a YAML list", sam2(head + "  ? [a, b]\n  : 1\n"));
    row("missing key 'model.image_encoder'", sam2(head + "  image_size: 1024\n"));
    row("wrong _target_ class", sam2("model:\n  _target_: os.system\n"));
    row("unknown key", sam2(head + "  imagesize: 1024\n"));
    row("wrong type: string for embed_dim", sam2(head + enc + trunk + "      embed_dim: wide\n" + neck));
    row("NaN for an integer (.nan)", sam2(head + enc + trunk + "      embed_dim: .nan\n" + neck));
    row("negative image_size", sam2(head + enc + trunk + neck + "  image_size: -1\n"));
    row("--size 512 against image_size 1024", [p = file("sized.yaml", head + enc + trunk + neck + "  image_size: 1024\n")] {
        (void)vita::app::sam2_options_from_yaml(p, 512);
    });
}

}  // namespace

int main(int argc, char** argv)
{
    if (argc != 2) {
        std::cerr << "usage: bad_inputs <scratch folder>\n";
        return 2;
    }
    dir = fs::absolute(argv[1]);
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::cout << "<!-- Generated by fuzz/bad_inputs.cpp (scripts/fuzz.sh --table); do not edit: the smoke run of "
                 "scripts/test.sh fails when this file differs from the program's output. -->\n"
                 "# Bad inputs: what each reader says\n\n"
                 "Every reader of untrusted bytes, given each class of malformed input that was tried, and the "
                 "exception it throws: its dynamic type and its message, as produced by running the reader on that "
                 "input (file names relative to the scratch folder). A row whose type is not a vita error is a bug. "
                 "The fuzzing campaign behind these rows is in [fuzzing.md](fuzzing.md).\n";
    npy_rows();
    image_rows();
    json_rows();
    checkpoint_rows();
    config_rows();
    fs::remove_all(dir);
    return any_escape ? 1 : 0;
}
