#pragma once
/// @file
/// The zip container of `torch.save` files, read and written through LibTorch's stream classes.
///
/// Since PyTorch 1.6, `torch.save` writes a zip archive (stored, not compressed, records aligned to
/// 64 bytes) whose records all lie in one folder, the archive name: `<archive>/data.pkl` (the
/// pickled object), `<archive>/data/<key>` (the bytes of each storage), `<archive>/version` and,
/// from PyTorch 2, `<archive>/byteorder` and `<archive>/.data/...`. The archive name is the saved
/// file's stem or `archive`; records are named here without it (`data.pkl`), whatever it is.
///
/// Both classes wrap `caffe2::serialize::PyTorchStreamReader`/`PyTorchStreamWriter`, present with
/// the same interface in LibTorch 1.13 and 2.x, and turn their errors into `vita::io_error`s that
/// name the file.
///
/// @code
/// vita::nn::checkpoint::archive_reader zip{"sam2.1_hiera_base_plus.pt"};
/// torch::Tensor pickle = zip.read_record("data.pkl");   // uint8, one element per byte
/// @endcode

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <caffe2/serialize/inline_container.h>
#include <torch/types.h>

#include <vita/core/error.hpp>

namespace vita::nn::checkpoint {

namespace detail {

/// The little-endian unsigned integer of `n` bytes at `p`.
inline std::uint64_t read_le(const unsigned char* p, int n)
{
    std::uint64_t v = 0;
    for (int i = n - 1; i >= 0; --i)
        v = v << 8 | p[i];
    return v;
}

/// Checks the central directory of the zip archive `path` (of `file_size` bytes) before LibTorch
/// reads it: the directory lies inside the file, and every record declares sizes that the file can
/// hold (a stored record at most the file's size, a deflated one at most 1032 times its compressed
/// size, deflate's limit), with the zip64 extra field read where a size is 0xFFFFFFFF. LibTorch 1.13
/// allocates a record's declared size before reading it (a 2 KB file declaring a 4 GiB record made
/// it allocate 4 GiB, docs/fuzzing.md #17). Throws `corrupt_file_error` naming the file and the record.
inline void check_zip_directory(const std::string& path, std::ifstream& in, std::uint64_t file_size)
{
    const auto corrupt = [&](const std::string& what) {
        return corrupt_file_error("cannot read checkpoint '" + path + "' (truncated or corrupt): " + what);
    };
    const auto read_at = [&](std::uint64_t offset, std::uint64_t n) {
        std::string bytes(static_cast<std::size_t>(n), '\0');
        in.clear();
        in.seekg(static_cast<std::streamoff>(offset));
        in.read(bytes.data(), static_cast<std::streamsize>(n));
        if (static_cast<std::uint64_t>(in.gcount()) != n)
            throw corrupt("cannot read " + std::to_string(n) + " bytes at offset " + std::to_string(offset));
        return bytes;
    };
    constexpr std::uint64_t eocd_size = 22, max_comment = 0xFFFF;
    if (file_size < eocd_size)
        throw corrupt("no end of central directory");
    const auto tail_size = std::min<std::uint64_t>(file_size, eocd_size + max_comment);
    const auto tail = read_at(file_size - tail_size, tail_size);
    const auto* t = reinterpret_cast<const unsigned char*>(tail.data());
    std::int64_t eocd = -1;
    for (auto i = static_cast<std::int64_t>(tail_size - eocd_size); i >= 0 && eocd < 0; --i)
        if (read_le(t + i, 4) == 0x06054b50)
            eocd = i;
    if (eocd < 0)
        throw corrupt("no end of central directory");
    // The directory ends where the end record (or the zip64 end record) starts; like miniz and
    // Python's zipfile, its position is taken from there, not from the stored offset (which is
    // wrong in an archive with bytes prepended).
    const auto eocd_at = file_size - tail_size + static_cast<std::uint64_t>(eocd);
    std::uint64_t entries = read_le(t + eocd + 10, 2), dir_size = read_le(t + eocd + 12, 4),
                  dir_end = eocd_at;
    // A zip64 archive (PyTorch's writer makes one whenever a size needs it) has a zip64 end record
    // and its locator (20 bytes) before the end record; the directory then ends at the zip64 record.
    std::string locator;
    if (eocd_at >= 20)
        locator = read_at(eocd_at - 20, 20);
    if (!locator.empty() && read_le(reinterpret_cast<const unsigned char*>(locator.data()), 4) == 0x07064b50) {
        const auto record_offset = read_le(reinterpret_cast<const unsigned char*>(locator.data()) + 8, 8);
        if (record_offset > eocd_at - 20 || eocd_at - 20 - record_offset < 56)
            throw corrupt("the zip64 end of directory lies outside the file");
        const auto rec = read_at(record_offset, 56);
        const auto* r = reinterpret_cast<const unsigned char*>(rec.data());
        if (read_le(r, 4) != 0x06064b50)
            throw corrupt("no zip64 end of central directory where its locator points");
        entries = read_le(r + 32, 8);
        dir_size = read_le(r + 40, 8);
        dir_end = record_offset;
    } else if (entries == 0xFFFF || dir_size == 0xFFFFFFFF || read_le(t + eocd + 16, 4) == 0xFFFFFFFF) {
        throw corrupt("a zip64 archive without its end-of-directory locator");
    }
    if (dir_size > dir_end)
        throw corrupt("the central directory (" + std::to_string(dir_size) + " bytes before offset " +
                      std::to_string(dir_end) + ") lies outside the file of " + std::to_string(file_size) + " bytes");
    const auto dir_offset = dir_end - dir_size;
    const auto dir = read_at(dir_offset, dir_size);
    const auto* d = reinterpret_cast<const unsigned char*>(dir.data());
    std::uint64_t pos = 0;
    for (std::uint64_t e = 0; e < entries; ++e) {
        if (dir_size - pos < 46 || read_le(d + pos, 4) != 0x02014b50)
            throw corrupt("central directory entry " + std::to_string(e) + " is cut or malformed");
        const auto method = read_le(d + pos + 10, 2);
        std::uint64_t compressed = read_le(d + pos + 20, 4), size = read_le(d + pos + 24, 4);
        const auto name_length = read_le(d + pos + 28, 2), extra_length = read_le(d + pos + 30, 2),
                   comment_length = read_le(d + pos + 32, 2);
        if (dir_size - pos - 46 < name_length + extra_length + comment_length)
            throw corrupt("central directory entry " + std::to_string(e) + " is cut");
        const std::string name(dir.data() + pos + 46, static_cast<std::size_t>(name_length));
        // zip64: the 8-byte values of the fields that are 0xFFFFFFFF, in the order size, compressed.
        for (std::uint64_t x = pos + 46 + name_length; x + 4 <= pos + 46 + name_length + extra_length;) {
            const auto id = read_le(d + x, 2), n = read_le(d + x + 2, 2);
            if (x + 4 + n > pos + 46 + name_length + extra_length)
                break;
            if (id == 0x0001) {
                std::uint64_t at = x + 4;
                if (size == 0xFFFFFFFF && at + 8 <= x + 4 + n)
                    size = read_le(d + at, 8), at += 8;
                if (compressed == 0xFFFFFFFF && at + 8 <= x + 4 + n)
                    compressed = read_le(d + at, 8);
            }
            x += 4 + n;
        }
        const bool fits = compressed <= file_size &&
                          (method == 0 ? size == compressed : size / 1032 <= compressed);
        if (!fits)
            throw corrupt("record '" + name + "' declares " + std::to_string(size) + " bytes (" +
                          std::to_string(compressed) + " stored, method " + std::to_string(method) +
                          "), which a file of " + std::to_string(file_size) + " bytes cannot hold");
        pos += 46 + name_length + extra_length + comment_length;
    }
}

}  // namespace detail

/// Reads the records of a `torch.save` zip archive.
class archive_reader
{
public:
    /// Opens `path`; throws `vita::io_error` if it cannot be read, is not a zip archive (a bare
    /// pickle, such as a legacy pre-1.6 `torch.save` file, is recognised and named as such) or is
    /// truncated or corrupt, including a record whose declared size the file cannot hold
    /// (`detail::check_zip_directory`, before LibTorch allocates it).
    explicit archive_reader(std::string path) : path_(std::move(path))
    {
        std::ifstream in(path_, std::ios::binary);
        if (!in)
            throw io_error("cannot open checkpoint '" + path_ + "'");
        char magic[4] = {};
        in.read(magic, sizeof magic);
        if (in.gcount() == 4 && magic[0] == 'P' && magic[1] == 'K') {
            // a zip archive: local file header or (empty archive) end of central directory
        } else if (in.gcount() >= 2 && static_cast<unsigned char>(magic[0]) == 0x80 && magic[1] <= 5) {
            throw io_error("'" + path_ + "' is a bare pickle, not a zip archive: a legacy torch.save file (the " +
                           "format before PyTorch 1.6) or a plain pickle, which vita does not read; load it in " +
                           "Python and save it again with torch.save");
        } else {
            throw corrupt_file_error("'" + path_ + "' is not a checkpoint: a torch.save file is a zip archive");
        }
        in.clear();
        in.seekg(0, std::ios::end);
        detail::check_zip_directory(path_, in, static_cast<std::uint64_t>(in.tellg()));
        try {
            reader_ = std::make_unique<caffe2::serialize::PyTorchStreamReader>(path_);
        } catch (const c10::Error& e) {
            throw corrupt_file_error("cannot read checkpoint '" + path_ + "' (truncated or corrupt): " +
                           e.what_without_backtrace());
        }
    }

    const std::string& path() const noexcept { return path_; }

    /// The record names, without the archive folder.
    std::vector<std::string> records() const { return guarded([&] { return reader_->getAllRecords(); }); }

    bool has_record(const std::string& name) const
    {
        return guarded([&] { return reader_->hasRecord(name); });
    }

    /// The bytes of record `name` as a 1-D uint8 tensor that owns them; throws `vita::io_error`
    /// naming the record when it is missing or unreadable.
    torch::Tensor read_record(const std::string& name) const
    {
        if (!has_record(name))
            throw missing_key_error("checkpoint '" + path_ + "' has no record '" + name + "'");
        return guarded([&] {
            auto [data, size] = reader_->getRecord(name);
            // The tensor's deleter owns the record's buffer.
            auto owner = std::make_shared<at::DataPtr>(std::move(data));
            return torch::from_blob(
                owner->get(), {static_cast<std::int64_t>(size)}, [owner](void*) {}, torch::kByte);
        });
    }

private:
    template <class F>
    auto guarded(F&& f) const -> decltype(f())
    {
        try {
            return f();
        } catch (const c10::Error& e) {
            throw corrupt_file_error("cannot read checkpoint '" + path_ + "' (truncated or corrupt): " +
                           e.what_without_backtrace());
        }
    }

    std::string path_;
    std::unique_ptr<caffe2::serialize::PyTorchStreamReader> reader_;
};

/// Writes a `torch.save`-compatible zip archive (archive name `archive`) to a file. The archive is
/// assembled in memory and written by `finish()`, so a failed write never leaves LibTorch's
/// writer half done.
class archive_writer
{
public:
    explicit archive_writer(std::string path)
        : path_(std::move(path)),
          writer_(std::make_unique<caffe2::serialize::PyTorchStreamWriter>([this](const void* data, std::size_t n) {
              bytes_.append(static_cast<const char*>(data), n);
              return n;
          }))
    {}
    archive_writer(const archive_writer&) = delete;
    archive_writer& operator=(const archive_writer&) = delete;

    /// Adds record `name` (without the archive folder), e.g. "data.pkl" or "data/0".
    void write_record(const std::string& name, const void* data, std::size_t size)
    {
        writer_->writeRecord(name, data, size);
    }

    /// Ends the archive (LibTorch adds the `version` record) and writes the file; throws
    /// `vita::io_error` naming the file when it cannot be written.
    void finish()
    {
        writer_->writeEndOfFile();
        std::ofstream out(path_, std::ios::binary | std::ios::trunc);
        out.write(bytes_.data(), static_cast<std::streamsize>(bytes_.size()));
        out.close();
        if (!out)
            throw io_error("cannot write checkpoint '" + path_ + "'");
    }

private:
    std::string path_;
    std::string bytes_;
    std::unique_ptr<caffe2::serialize::PyTorchStreamWriter> writer_;
};

}  // namespace vita::nn::checkpoint
