#pragma once
/// @file
/// Reading and writing NumPy `.npy` files (format versions 1.0–3.0, C order, little-endian).
///
/// Supported element types: float32, float64, uint8, uint16, int32, int64, bool (read as uint8).
/// `read_npy` converts to the requested element type, so a float64 depth map can be read as float.
/// Fortran-order and big-endian files, object arrays and truncated data are rejected with a
/// `vita::io_error` naming the file and what was found. The declared shape is checked against the
/// bytes the file holds before anything is allocated, so a 100-byte file that declares 2^40
/// elements is refused at once; a floating-point value that is NaN or outside the range of an
/// integer `T` (a float file read as labels) is refused rather than converted (undefined in C++).
///
/// @code
/// vita::io::npy_array<float> depth = vita::io::read_npy<float>("depth/000001.npy");   // shape {H, W}
/// vita::io::write_npy("slope.npy", risk.data(), {H, W});
/// @endcode

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include <vita/core/error.hpp>
#include <vita/core/shape.hpp>

namespace vita::io {

/// An owning n-d array read from a `.npy` file: row-major `values` of extents `shape`.
template <class T>
struct npy_array
{
    shape_t shape;
    std::vector<T> values;
};

namespace detail {

template <class T>
constexpr const char* npy_descr()
{
    if constexpr (std::is_same_v<T, float>)
        return "<f4";
    else if constexpr (std::is_same_v<T, double>)
        return "<f8";
    else if constexpr (std::is_same_v<T, std::uint8_t>)
        return "|u1";
    else if constexpr (std::is_same_v<T, std::uint16_t>)
        return "<u2";
    else if constexpr (std::is_same_v<T, std::int32_t>)
        return "<i4";
    else if constexpr (std::is_same_v<T, std::int64_t>)
        return "<i8";
    else
        static_assert(sizeof(T) == 0, "vita: write_npy supports float, double, uint8, uint16, int32 and int64");
}

inline std::string header_value(const std::string& header, const std::string& key, const std::string& file)
{
    const auto k = header.find("'" + key + "'");
    if (k == std::string::npos)
        throw corrupt_file_error("'" + file + "' is not a valid .npy file: header has no '" + key + "' entry");
    auto colon = header.find(':', k);
    auto begin = header.find_first_not_of(' ', colon + 1);
    if (colon == std::string::npos || begin == std::string::npos)
        throw corrupt_file_error("'" + file + "' is not a valid .npy file: malformed header entry '" + key + "'");
    std::size_t end;
    if (header[begin] == '(')
        end = header.find(')', begin) + 1;
    else if (header[begin] == '\'')
        end = header.find('\'', begin + 1) + 1;
    else
        end = header.find_first_of(",}", begin);
    if (end == std::string::npos || end == 0)
        throw corrupt_file_error("'" + file + "' is not a valid .npy file: malformed header entry '" + key + "'");
    return header.substr(begin, end - begin);
}

inline shape_t parse_shape(const std::string& text, const std::string& file)
{
    shape_t shape;
    std::size_t i = 1;  // after '('
    while (i < text.size()) {
        while (i < text.size() && (text[i] == ' ' || text[i] == ','))
            ++i;
        if (i >= text.size() || text[i] == ')')
            break;
        std::size_t used = 0;
        long long v;
        try {
            v = std::stoll(text.substr(i), &used);
        } catch (const std::exception&) {
            throw corrupt_file_error("'" + file + "' has a malformed shape " + text);
        }
        if (v < 0)
            throw corrupt_file_error("'" + file + "' has a negative extent in shape " + text);
        shape.push_back(v);
        if (shape.size() > 32)
            throw corrupt_file_error("'" + file + "' has more than 32 dimensions in shape " + text);
        i += used;
    }
    return shape;
}

/// The number of elements of `shape`, or an `io_error` when it does not fit in 64 bits.
inline std::uint64_t checked_numel(const shape_t& shape, const std::string& file)
{
    std::uint64_t n = 1;
    for (const auto d : shape) {
        const auto e = static_cast<std::uint64_t>(d);
        if (e != 0 && n > std::numeric_limits<std::uint64_t>::max() / e)
            throw corrupt_file_error("'" + file + "' declares shape " + to_string(shape) +
                                     ", more elements than 64 bits count");
        n *= e;
    }
    return n;
}

template <class Dst, class Src>
void convert(const char* bytes, std::size_t n, std::vector<Dst>& out, const std::string& file)
{
    out.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        Src v;
        std::memcpy(&v, bytes + i * sizeof(Src), sizeof(Src));
        if constexpr (std::is_floating_point_v<Src> && std::is_integral_v<Dst>) {
            // [lowest, max + 1): both bounds are powers of two, exact in double.
            const double lo = static_cast<double>(std::numeric_limits<Dst>::lowest());
            const double hi = 2.0 * static_cast<double>(std::numeric_limits<Dst>::max() / 2 + 1);
            if (!(v >= lo && v < hi)) {
                char text[32];
                std::snprintf(text, sizeof text, "%g", static_cast<double>(v));
                throw io_error("'" + file + "' holds the value " + text + " at element " + std::to_string(i) +
                               ", which an integer array of this type cannot hold");
            }
        }
        out[i] = static_cast<Dst>(v);
    }
}

}  // namespace detail

/// Reads `path` and converts its elements to `T`. Throws `vita::io_error` on any malformed file.
template <class T>
npy_array<T> read_npy(const std::string& path)
{
    static_assert(std::is_arithmetic_v<T>, "vita: read_npy needs an arithmetic element type");
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw io_error("cannot open '" + path + "' for reading");
    char magic[8];
    if (!in.read(magic, 8) || std::memcmp(magic, "\x93NUMPY", 6) != 0)
        throw corrupt_file_error("'" + path + "' is not a .npy file (bad magic)");
    const int major = static_cast<unsigned char>(magic[6]);
    std::uint32_t header_len = 0;
    if (major == 1) {
        unsigned char b[2];
        if (!in.read(reinterpret_cast<char*>(b), 2))
            throw corrupt_file_error("'" + path + "' is truncated in its header");
        header_len = b[0] | (b[1] << 8);
    } else if (major == 2 || major == 3) {
        unsigned char b[4];
        if (!in.read(reinterpret_cast<char*>(b), 4))
            throw corrupt_file_error("'" + path + "' is truncated in its header");
        header_len = b[0] | (b[1] << 8) | (b[2] << 16) | (std::uint32_t(b[3]) << 24);
    } else {
        throw io_error("'" + path + "' has unsupported .npy format version " + std::to_string(major));
    }
    if (header_len > (1u << 20))
        throw corrupt_file_error("'" + path + "' has an implausible header length " + std::to_string(header_len));
    std::string header(header_len, '\0');
    if (!in.read(header.data(), header_len))
        throw corrupt_file_error("'" + path + "' is truncated in its header");

    const std::string descr = detail::header_value(header, "descr", path);
    const std::string fortran = detail::header_value(header, "fortran_order", path);
    if (fortran != "False")
        throw io_error("'" + path + "' is stored in Fortran order; expected C order (numpy.ascontiguousarray)");
    npy_array<T> result;
    result.shape = detail::parse_shape(detail::header_value(header, "shape", path), path);
    const std::uint64_t n = detail::checked_numel(result.shape, path);

    const std::string d = descr.size() >= 2 ? descr.substr(1, descr.size() - 2) : descr;  // strip quotes
    std::size_t elem = 0;
    if (d == "<f4" || d == "<i4")
        elem = 4;
    else if (d == "<f8" || d == "<i8")
        elem = 8;
    else if (d == "<u2" || d == "<i2")
        elem = 2;
    else if (d == "|u1" || d == "|b1" || d == "|i1")
        elem = 1;
    else
        throw io_error("'" + path + "' has element type " + descr +
                       "; supported: float32, float64, uint8, uint16, int16, int32, int64, bool (little-endian)");
    // The bytes the file holds after the header bound what the shape may declare: nothing is
    // allocated for a shape the file cannot hold.
    const auto data_start = in.tellg();
    in.seekg(0, std::ios::end);
    const auto available = static_cast<std::uint64_t>(in.tellg() - data_start);
    in.seekg(data_start);
    if (n > available / elem)
        throw corrupt_file_error("'" + path + "' is truncated: expected " + std::to_string(n) + " elements of shape " +
                                 to_string(result.shape) + " (" + std::to_string(elem) + " bytes each) but it holds " +
                                 std::to_string(available) + " bytes of data");
    std::vector<char> bytes(static_cast<std::size_t>(n * elem));
    if (!in.read(bytes.data(), static_cast<std::streamsize>(bytes.size())))
        throw corrupt_file_error("'" + path + "' is truncated: expected " + std::to_string(n) + " elements of shape " +
                       to_string(result.shape));
    if (d == "<f4")
        detail::convert<T, float>(bytes.data(), static_cast<std::size_t>(n), result.values, path);
    else if (d == "<f8")
        detail::convert<T, double>(bytes.data(), static_cast<std::size_t>(n), result.values, path);
    else if (d == "<i4")
        detail::convert<T, std::int32_t>(bytes.data(), static_cast<std::size_t>(n), result.values, path);
    else if (d == "<i8")
        detail::convert<T, std::int64_t>(bytes.data(), static_cast<std::size_t>(n), result.values, path);
    else if (d == "<u2")
        detail::convert<T, std::uint16_t>(bytes.data(), static_cast<std::size_t>(n), result.values, path);
    else if (d == "<i2")
        detail::convert<T, std::int16_t>(bytes.data(), static_cast<std::size_t>(n), result.values, path);
    else if (d == "|i1")
        detail::convert<T, std::int8_t>(bytes.data(), static_cast<std::size_t>(n), result.values, path);
    else
        detail::convert<T, std::uint8_t>(bytes.data(), static_cast<std::size_t>(n), result.values, path);
    return result;
}

/// Writes `numel(shape)` row-major values from `data` to `path` as a version 1.0 `.npy` file.
/// The file is written to `path + ".part"` first and renamed, so an interrupted run never leaves a
/// truncated file under the final name.
template <class T>
void write_npy(const std::string& path, const T* data, const shape_t& shape)
{
    std::string dims;
    for (std::size_t i = 0; i < shape.size(); ++i)
        dims += std::to_string(shape[i]) + (shape.size() == 1 || i + 1 < shape.size() ? "," : "");
    std::string header = "{'descr': '" + std::string(detail::npy_descr<T>()) +
                         "', 'fortran_order': False, 'shape': (" + dims + "), }";
    const std::size_t total = 10 + header.size() + 1;
    header.append((64 - total % 64) % 64, ' ');
    header.push_back('\n');
    const std::string tmp = path + ".part";
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out)
            throw io_error("cannot open '" + tmp + "' for writing");
        const unsigned char preamble[10] = {0x93, 'N', 'U', 'M', 'P', 'Y', 1, 0,
                                            static_cast<unsigned char>(header.size() & 0xff),
                                            static_cast<unsigned char>(header.size() >> 8)};
        out.write(reinterpret_cast<const char*>(preamble), 10);
        out.write(header.data(), static_cast<std::streamsize>(header.size()));
        out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(numel(shape) * sizeof(T)));
        if (!out)
            throw io_error("failed writing '" + tmp + "' (disk full?)");
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
        throw io_error("cannot rename '" + tmp + "' to '" + path + "'");
}

}  // namespace vita::io
