// vita/io: .npy round trips for every supported element type, corrupt files rejected with the reason;
// SHA-256 against the standard test vectors.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <vita/io/npy.hpp>
#include <vita/io/sha256.hpp>

#include "support/errors.hpp"

namespace {

std::string temp_path(const std::string& name)
{
    return (std::filesystem::temp_directory_path() / ("vita_test_npy_" + name)).string();
}

void write_bytes(const std::string& path, const std::string& bytes)
{
    std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

/// A version-1.0 header for `dict` (padded to 64 bytes) followed by `payload`.
std::string npy_bytes(const std::string& dict, const std::string& payload, char major = 1)
{
    std::string header = dict;
    const std::size_t total = 10 + header.size() + 1;
    header.append((64 - total % 64) % 64, ' ');
    header.push_back('\n');
    std::string out = "\x93NUMPY";
    out.push_back(major);
    out.push_back(0);
    out.push_back(static_cast<char>(header.size() & 0xff));
    out.push_back(static_cast<char>(header.size() >> 8));
    return out + header + payload;
}

}  // namespace

TEMPLATE_TEST_CASE("write_npy and read_npy round-trip values and shape exactly", "[io][npy]", float, double,
                   std::uint8_t, std::uint16_t, std::int32_t, std::int64_t)
{
    const std::string path = temp_path("roundtrip.npy");
    for (const vita::shape_t& shape : {vita::shape_t{5}, vita::shape_t{3, 4}, vita::shape_t{2, 3, 2}, vita::shape_t{0, 3}}) {
        std::vector<TestType> values(static_cast<std::size_t>(vita::numel(shape)));
        for (std::size_t i = 0; i < values.size(); ++i)
            values[i] = static_cast<TestType>(i * 7 % 251);
        vita::io::write_npy(path, values.data(), shape);
        const auto back = vita::io::read_npy<TestType>(path);
        CHECK(back.shape == shape);
        CHECK(back.values == values);
    }
    CHECK_FALSE(std::filesystem::exists(path + ".part"));
    std::remove(path.c_str());
}

TEST_CASE("read_npy converts the element type on reading", "[io][npy]")
{
    const std::string path = temp_path("convert.npy");
    const std::vector<double> values{0.5, -1.25, 3.0};
    vita::io::write_npy(path, values.data(), {3});
    CHECK(vita::io::read_npy<float>(path).values == std::vector<float>{0.5f, -1.25f, 3.0f});
    const std::vector<std::uint16_t> ids{1, 65535};
    vita::io::write_npy(path, ids.data(), {2});
    CHECK(vita::io::read_npy<std::int64_t>(path).values == std::vector<std::int64_t>{1, 65535});
    std::remove(path.c_str());
}

TEST_CASE("a version-2.0 header with a bool array is read", "[io][npy]")
{
    const std::string path = temp_path("v2.npy");
    std::string header = "{'descr': '|b1', 'fortran_order': False, 'shape': (2, 2), }";
    header.append((64 - (12 + header.size() + 1) % 64) % 64, ' ');
    header.push_back('\n');
    std::string bytes = "\x93NUMPY";
    bytes += std::string{'\x02', '\x00'};
    const auto n = static_cast<std::uint32_t>(header.size());
    for (int k = 0; k < 4; ++k)
        bytes.push_back(static_cast<char>((n >> (8 * k)) & 0xff));
    bytes += header + std::string{'\x01', '\x00', '\x00', '\x01'};
    write_bytes(path, bytes);
    const auto a = vita::io::read_npy<std::uint8_t>(path);
    CHECK(a.shape == vita::shape_t{2, 2});
    CHECK(a.values == std::vector<std::uint8_t>{1, 0, 0, 1});
    std::remove(path.c_str());
}

TEST_CASE("corrupt .npy files are rejected with the file and the reason named", "[io][npy][errors]")
{
    const std::string path = temp_path("corrupt.npy");
    const std::string f4 = "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }";
    const std::string payload(24, '\0');
    // corrupt: bytes that are no valid .npy file (vita::corrupt_file_error, an io_error); valid
    // .npy files that vita does not read (version, order, element type): io_error itself
    const auto rejects = [&](const std::string& bytes, const std::string& reason, bool corrupt) {
        write_bytes(path, bytes);
        CHECK_THROWS_AS(vita::io::read_npy<float>(path), vita::io_error);
        CHECK_THROWS_WITH(vita::io::read_npy<float>(path), Catch::Matchers::Contains(reason));
        const auto read = [&] { vita::io::read_npy<float>(path); };
        CHECK((corrupt ? vita::test::throws_exactly<vita::corrupt_file_error>(read)
                       : vita::test::throws_exactly<vita::io_error>(read)));
    };
    rejects("not a numpy file at all", "is not a .npy file (bad magic)", true);
    rejects(std::string("\x93NUMPY\x01\x00\x40", 9), "is truncated in its header", true);
    rejects(npy_bytes(f4, payload, 4), "unsupported .npy format version 4", false);
    rejects(npy_bytes(f4, payload.substr(0, 23)), "is truncated: expected 6 elements of shape (2, 3)", true);
    rejects(npy_bytes("{'descr': '<f4', 'fortran_order': True, 'shape': (2, 3), }", payload), "Fortran order", false);
    rejects(npy_bytes("{'descr': '>f4', 'fortran_order': False, 'shape': (2, 3), }", payload), "element type '>f4'",
            false);
    rejects(npy_bytes("{'descr': '|O', 'fortran_order': False, 'shape': (2, 3), }", payload), "element type '|O'", false);
    rejects(npy_bytes("{'fortran_order': False, 'shape': (2, 3), }", payload), "header has no 'descr' entry", true);
    rejects(npy_bytes("{'descr': '<f4', 'fortran_order': False, 'shape': (2, x), }", payload), "malformed shape", true);
    std::remove(path.c_str());
    CHECK_THROWS_AS(vita::io::read_npy<float>(temp_path("missing.npy")), vita::io_error);
    CHECK(vita::test::throws_exactly<vita::io_error>([&] { vita::io::read_npy<float>(temp_path("missing.npy")); }));
    CHECK_THROWS_WITH(vita::io::read_npy<float>(temp_path("missing.npy")), Catch::Matchers::Contains("cannot open"));
}

// SHA-256 (vita/io/sha256.hpp, the model hash of `vita eval` reports) against the test vectors of
// NIST's "Secure Hash Standard" examples (FIPS 180-4; csrc.nist.gov SHA256.pdf, SHA2_Additional.pdf).
TEST_CASE("sha256 gives the NIST test vectors, in one piece or many", "[io][sha256]")
{
    using vita::io::sha256_hex;
    CHECK(sha256_hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    CHECK(sha256_hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    // 56 bytes: the padding needs a second block
    CHECK(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
          "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
    const std::string a_million(1000000, 'a');
    CHECK(sha256_hex(a_million) == "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
    // the same million bytes in uneven pieces (1, 63, 64, 65, … bytes) across block boundaries
    vita::io::sha256 h;
    std::size_t at = 0;
    for (std::size_t piece = 1; at < a_million.size(); piece = piece * 3 % 197 + 1) {
        const std::size_t n = std::min(piece, a_million.size() - at);
        h.update(a_million.data() + at, n);
        at += n;
    }
    CHECK(vita::io::to_hex(h.finish()) == sha256_hex(a_million));
}

TEST_CASE("sha256_file hashes a file's bytes and names a file it cannot read", "[io][sha256]")
{
    const auto path = temp_path("sha256.bin");
    std::string bytes;
    for (int i = 0; i < 3 * 1024 * 1024 + 17; ++i)  // over three 1 MiB read buffers
        bytes += static_cast<char>((i * 7 + i / 251) & 0xff);
    write_bytes(path, bytes);
    CHECK(vita::io::sha256_file(path) == vita::io::sha256_hex(bytes));
    write_bytes(path, "abc");
    CHECK(vita::io::sha256_file(path) == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    std::remove(path.c_str());
    CHECK_THROWS_WITH(vita::io::sha256_file(path), Catch::Matchers::Contains("sha256.bin") &&
                                                     Catch::Matchers::Contains("cannot open"));
    CHECK_THROWS_WITH(vita::io::sha256_file(std::filesystem::temp_directory_path()), Catch::Matchers::Contains("cannot open"));
}

// Inputs of the fuzzing campaign (docs/fuzzing.md, "Findings"): each the smallest of its kind.
TEST_CASE("a declared shape is checked against the bytes the .npy file holds before allocating", "[io][npy][errors]")
{
    const std::string path = temp_path("huge.npy");
    const auto rejects = [&](const std::string& bytes, const std::string& reason) {
        write_bytes(path, bytes);
        CHECK_THROWS_AS(vita::io::read_npy<float>(path), vita::io_error);
        CHECK_THROWS_WITH(vita::io::read_npy<float>(path), Catch::Matchers::Contains(path) && Catch::Matchers::Contains(reason));
        CHECK(vita::test::throws_exactly<vita::corrupt_file_error>([&] { vita::io::read_npy<float>(path); }));
    };
    // 2^40 float32 elements (4 TiB) declared in a 100-byte file: refused, nothing allocated.
    rejects(npy_bytes("{'descr': '<f4', 'fortran_order': False, 'shape': (1048576, 1048576), }", std::string(36, '\0')),
            "is truncated: expected 1099511627776 elements of shape (1048576, 1048576) (4 bytes each) but it holds 36 "
            "bytes of data");
    // A shape whose product overflows 64 bits (2^65) once read as 0 elements.
    rejects(npy_bytes("{'descr': '|u1', 'fortran_order': False, 'shape': (4294967296, 4294967296, 2), }", ""),
            "declares shape (4294967296, 4294967296, 2), more elements than 64 bits count");
    std::string ones;
    for (int i = 0; i < 33; ++i)
        ones += "1,";
    rejects(npy_bytes("{'descr': '|u1', 'fortran_order': False, 'shape': (" + ones + "), }", std::string(1, '\0')),
            "more than 32 dimensions");
    std::remove(path.c_str());
}

TEST_CASE("a float .npy value that an integer type cannot hold is refused, not converted", "[io][npy][errors]")
{
    const std::string path = temp_path("float_as_int.npy");
    const auto f8 = [](double v) {
        std::string bytes(8, '\0');
        std::memcpy(bytes.data(), &v, 8);
        return bytes;
    };
    const std::string header = "{'descr': '<f8', 'fortran_order': False, 'shape': (2,), }";
    write_bytes(path, npy_bytes(header, f8(1.0) + f8(1e300)));
    CHECK_THROWS_AS(vita::io::read_npy<std::int64_t>(path), vita::io_error);
    CHECK_THROWS_WITH(vita::io::read_npy<std::int64_t>(path),
                      Catch::Matchers::Contains(path) && Catch::Matchers::Contains("at element 1, which an integer array"));
    CHECK(vita::io::read_npy<double>(path).values[1] == 1e300);
    write_bytes(path, npy_bytes(header, f8(255.0) + f8(256.0)));
    CHECK_THROWS_WITH(vita::io::read_npy<std::uint8_t>(path), Catch::Matchers::Contains("at element 1"));
    write_bytes(path, npy_bytes(header, f8(-1.0) + f8(std::nan(""))));
    CHECK_THROWS_WITH(vita::io::read_npy<std::int32_t>(path), Catch::Matchers::Contains("the value nan at element 1"));
    std::remove(path.c_str());
}
