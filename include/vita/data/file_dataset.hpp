#pragma once
/// @file
/// A dataset of listed files: the common base of the readers. A reader lists the files of every
/// sample (image, label, optional depth) and names the label encoding and depth kind; loading
/// decodes them (`read.hpp`), checks that the maps have the image's size and encodes the label.
/// A listed file that is gone is a `vita::io_error` and one whose bytes do not decode a
/// `vita::corrupt_file_error` (both `std::runtime_error`s); maps of another size than their
/// image, and label values the encoding does not map, are `vita::argument_error`s. Each names the
/// file.
///
/// @code
/// auto d = std::make_unique<vita::data::file_dataset>("val", files, vita::data::label_encoding::binary_0_255(),
///                                                     vita::geometry::depth_kind::inverse_depth);
/// @endcode

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <vita/core/error.hpp>
#include <vita/data/dataset.hpp>
#include <vita/data/label_encoding.hpp>
#include <vita/data/read.hpp>

namespace vita::data {

/// Reads the raw label of a file (1-channel 8/16-bit) for a `label_encoding`; throws, naming the
/// file, as `read_raw_label` does (`corrupt_file_error`, `io_error`, `argument_error`).
using raw_label_reader = std::function<::cv::Mat(const std::filesystem::path&)>;

/// A dataset over a list of `sample_files`.
class file_dataset : public dataset
{
public:
    /// `depth_kind`: what the depth files hold, none when there are none (a sample with a depth
    /// file then is an `argument_error`). `depth_scale` (> 0): the factor of 16-bit PNG depth.
    /// `read_label`: how a label file becomes raw label values (default `read_raw_label`; ORFD's
    /// colour masks need their own).
    file_dataset(std::string name, std::vector<sample_files> files, label_encoding encoding,
                 std::optional<geometry::depth_kind> depth_kind, double depth_scale = 1.0,
                 raw_label_reader read_label = read_raw_label)
        : name_(std::move(name)), files_(std::move(files)), encoding_(std::move(encoding)), depth_kind_(depth_kind),
          depth_scale_(depth_scale), read_label_(std::move(read_label))
    {
        if (!(depth_scale_ > 0))
            throw argument_error("argument 'depth_scale' of dataset '" + name_ + "' is " + std::to_string(depth_scale_) +
                                 " but must be > 0");
        if (!depth_kind_)
            for (const auto& f : files_)
                if (!f.depth.empty())
                    throw argument_error("dataset '" + name_ + "' lists the depth map '" + f.depth.string() +
                                         "' but no depth kind (depth or inverse depth) was given");
    }

    std::string name() const override { return name_; }
    std::size_t size() const override { return files_.size(); }
    const sample_files& files(std::size_t i) const override { return files_.at(i); }
    std::optional<geometry::depth_kind> depth_kind() const override { return depth_kind_; }
    /// The encoding of the raw labels.
    const label_encoding& encoding() const { return encoding_; }
    /// The raw label values of sample `i` (before the encoding), e.g. for class statistics.
    ::cv::Mat raw_label(std::size_t i) const { return read_label_(files_.at(i).label); }

    sample load(std::size_t i) const override
    {
        const sample_files& f = files_.at(i);
        sample s;
        s.id = f.id;
        s.image = read_rgb(f.image);
        s.label = encoding_.apply(read_label_(f.label), f.label.string());
        check_size(s.label, f.label, s.image, f.image);
        if (!f.depth.empty()) {
            s.depth = read_depth(f.depth, depth_scale_);
            check_size(s.depth, f.depth, s.image, f.image);
        }
        return s;
    }

private:
    static void check_size(const ::cv::Mat& m, const std::filesystem::path& file, const ::cv::Mat& image,
                           const std::filesystem::path& image_file)
    {
        if (m.rows != image.rows || m.cols != image.cols)
            throw argument_error("'" + file.string() + "' is " + std::to_string(m.rows) + " x " + std::to_string(m.cols) +
                                 " but its image '" + image_file.string() + "' is " + std::to_string(image.rows) + " x " +
                                 std::to_string(image.cols) + " (rows x columns)");
    }

    std::string name_;
    std::vector<sample_files> files_;
    label_encoding encoding_;
    std::optional<geometry::depth_kind> depth_kind_;
    double depth_scale_;
    raw_label_reader read_label_;
};

}  // namespace vita::data
