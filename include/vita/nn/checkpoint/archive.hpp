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

#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <caffe2/serialize/inline_container.h>
#include <torch/types.h>

#include <vita/core/error.hpp>

namespace vita::nn::checkpoint {

/// Reads the records of a `torch.save` zip archive.
class archive_reader
{
public:
    /// Opens `path`; throws `vita::io_error` if it cannot be read, is not a zip archive (a bare
    /// pickle, such as a legacy pre-1.6 `torch.save` file, is recognised and named as such) or is
    /// truncated or corrupt.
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
