#pragma once
/// @file
/// The dataset interface that the trainer and evaluator consume, and `validate`, which opens
/// every file of a dataset up front so that a broken tree fails before training starts, with an
/// error naming the file.
///
/// A dataset is an indexed list of samples, each a set of files (image, label, optional depth),
/// with a domain name used in reports ("test-snow") and the kind of its teacher depth. Readers
/// (`open_synth_split`, `open_folder`, …) derive from it; `load` is thread-safe.
///
/// @code
/// auto d = vita::data::open_synth_split("synth", "train");
/// vita::data::validate(*d, /*need_depth=*/true);
/// vita::data::sample s = d->load(0);
/// @endcode

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <set>
#include <string>

#include <vita/core/error.hpp>
#include <vita/data/sample.hpp>
#include <vita/geometry/depth_kind.hpp>

namespace vita::data {

/// The files of one sample.
struct sample_files
{
    std::string id;                ///< unique in the dataset, e.g. "train/000012"
    std::filesystem::path image;   ///< RGB image
    std::filesystem::path label;   ///< raw label (decoded by the dataset's label encoding)
    std::filesystem::path depth;   ///< teacher depth; empty when the sample has none
};

/// Called with (done, total) as work advances; may be empty.
using progress_callback = std::function<void(std::size_t done, std::size_t total)>;

/// An indexed list of samples.
class dataset
{
public:
    virtual ~dataset() = default;
    /// The domain name used in reports, e.g. "test-snow".
    virtual std::string name() const = 0;
    virtual std::size_t size() const = 0;
    /// The files of sample `i` < `size()`.
    virtual const sample_files& files(std::size_t i) const = 0;
    /// What the teacher depth holds; none when the dataset has no teacher depth.
    virtual std::optional<geometry::depth_kind> depth_kind() const = 0;
    /// Decodes sample `i`: image, label, depth (when it has one) and attached pseudo-labels.
    /// Thread-safe. Throws, naming the file, `vita::io_error` for a missing one,
    /// `vita::corrupt_file_error` for one whose bytes do not decode and `vita::argument_error` for
    /// content that does not fit (a size, a label value); see data/read.hpp.
    virtual sample load(std::size_t i) const = 0;
};

/// Opens every sample of `d` once: the image and label decode, their sizes agree, every label
/// value is mapped by the encoding, ids are unique and, when `need_depth`, every sample has a
/// readable depth map of the image's size. Throws `load`'s errors, which name the file, and
/// `vita::argument_error` for an empty dataset, a repeated id or a missing depth map (naming the
/// dataset or the image). `progress` is called after each sample.
inline void validate(const dataset& d, bool need_depth, const progress_callback& progress = {})
{
    const std::size_t n = d.size();
    if (n == 0)
        throw argument_error("dataset '" + d.name() + "' has no samples");
    if (need_depth && !d.depth_kind())
        throw argument_error("dataset '" + d.name() + "' has no teacher depth, which is needed here");
    std::set<std::string> ids;
    for (std::size_t i = 0; i < n; ++i) {
        const sample_files& f = d.files(i);
        if (!ids.insert(f.id).second)
            throw argument_error("dataset '" + d.name() + "' has the sample id '" + f.id + "' twice (second: '" +
                                 f.image.string() + "')");
        if (need_depth && f.depth.empty())
            throw argument_error("image '" + f.image.string() + "' of dataset '" + d.name() +
                                 "' has no depth map, which is needed here");
        const sample s = d.load(i);
        if (need_depth && s.depth.empty())
            throw argument_error("depth map '" + f.depth.string() + "' of dataset '" + d.name() + "' gave no values");
        if (progress)
            progress(i + 1, n);
    }
}

}  // namespace vita::data
