// vita.data: the dataset readers of vita::data (OpenCV) as indexable datasets of numpy arrays,
// usable with torch.utils.data.DataLoader. Built only with OpenCV (VITA_WITH_OPENCV).
#include "bindings.hpp"

#if VITA_WITH_OPENCV
#include <vita/data/acdc.hpp>
#include <vita/data/cityscapes.hpp>
#include <vita/data/dataset.hpp>
#include <vita/data/folder.hpp>
#include <vita/data/goose.hpp>
#include <vita/data/orfd.hpp>
#include <vita/data/synth_split.hpp>

#include <memory>

namespace vita_python {

namespace {

/// A cv::Mat as a numpy array sharing its buffer (the Mat's reference count keeps it alive).
template <class T>
py::array mat_array(const cv::Mat& mat)
{
    const cv::Mat continuous = mat.isContinuous() ? mat : mat.clone();
    auto* owner = new cv::Mat(continuous);
    py::capsule free(owner, [](void* p) { delete static_cast<cv::Mat*>(p); });
    std::vector<py::ssize_t> shape{owner->rows, owner->cols};
    if (owner->channels() > 1)
        shape.push_back(owner->channels());
    return py::array_t<T>(shape, owner->ptr<T>(), free);
}

using dataset_ptr = std::shared_ptr<vita::data::dataset>;

py::dict load(const vita::data::dataset& d, std::int64_t index)
{
    const auto n = static_cast<std::int64_t>(d.size());
    if (index < 0)
        index += n;
    if (index < 0 || index >= n)
        throw py::index_error("index " + std::to_string(index) + " is out of range for a dataset of " +
                              std::to_string(n) + " samples");
    vita::data::sample s;
    {
        py::gil_scoped_release release;
        s = d.load(static_cast<std::size_t>(index));
    }
    py::dict out;  // only the maps the sample has, so that DataLoader's default collate stacks every key
    out["id"] = s.id;
    out["image"] = mat_array<std::uint8_t>(s.image);
    out["label"] = mat_array<std::uint8_t>(s.label);
    if (!s.depth.empty())
        out["depth"] = mat_array<float>(s.depth);
    if (!s.slope.empty())
        out["slope"] = mat_array<float>(s.slope);
    if (!s.elevation.empty())
        out["elevation"] = mat_array<float>(s.elevation);
    return out;
}

template <class Reader>
dataset_ptr shared(Reader&& reader)
{
    return dataset_ptr(std::forward<Reader>(reader));
}

}  // namespace

void bind_data(py::module_& m)
{
    namespace d = vita::data;
    py::enum_<d::synth_label>(m, "synth_label", "Which label a `vita synth` split provides.")
        .value("train", d::synth_label::train, "traversable/: the picked annotator's label (the training label)")
        .value("eval", d::synth_label::eval, "eval/: traversable, gentle and not elevated (the evaluation label)");

    py::class_<d::dataset, dataset_ptr>(m, "dataset",
                                        "An indexed list of samples: dataset[i] is a dict of id, image (H, W, 3) "
                                        "uint8 RGB, label (H, W) uint8 {0, 1, 255 = ignore} and, where the dataset "
                                        "has them, depth, slope and elevation (H, W) float32. Usable as a "
                                        "torch.utils.data.Dataset.")
        .def("__len__", &d::dataset::size)
        .def("__getitem__", &load, py::arg("index"))
        .def_property_readonly("name", &d::dataset::name, "The domain name used in reports, e.g. 'test-snow'.")
        .def_property_readonly("depth_kind", &d::dataset::depth_kind, "What the teacher depth holds, or None.")
        .def("files", [](const d::dataset& ds, std::size_t i) {
            if (i >= ds.size())
                throw py::index_error("index " + std::to_string(i) + " is out of range");
            const auto& f = ds.files(i);
            return py::dict(py::arg("id") = f.id, py::arg("image") = f.image.string(),
                            py::arg("label") = f.label.string(), py::arg("depth") = f.depth.string());
        }, py::arg("index"), "The files of sample `index`.")
        .def("validate", [](const d::dataset& ds, bool need_depth) { d::validate(ds, need_depth); },
             py::arg("need_depth") = false, py::call_guard<py::gil_scoped_release>(),
             "Opens every sample once; raises naming the first broken file.");

    m.def("open_synth", [](const std::string& root, const std::string& split, d::synth_label which) {
        return shared(d::open_synth_split(root, split, which));
    }, py::arg("root"), py::arg("split"), py::arg("label") = d::synth_label::train, "A split of a `vita synth` folder.");
    m.def("open_goose", [](const std::string& root, const std::string& split, const std::string& remap) {
        return shared(d::open_goose(root, split, remap));
    }, py::arg("root"), py::arg("split"), py::arg("remap"),
          "GOOSE in its published layout; `remap` is a class remap file (data/remaps/goose_traversable.json).");
    m.def("open_orfd", [](const std::string& root, const std::string& split, double depth_scale) {
        return shared(d::open_orfd(root, split, depth_scale));
    }, py::arg("root"), py::arg("split"), py::arg("depth_scale") = 1.0 / 256.0, "ORFD in its published layout.");
    m.def("open_cityscapes", [](const std::string& root, const std::string& split) {
        return shared(d::open_cityscapes(root, split));
    }, py::arg("root"), py::arg("split"), "Cityscapes in its published layout.");
    m.def("open_acdc", [](const std::string& root, const std::string& condition, const std::string& split) {
        return shared(d::open_acdc(root, condition, split));
    }, py::arg("root"), py::arg("condition"), py::arg("split"), "ACDC in its published layout.");
}

}  // namespace vita_python
#endif  // VITA_WITH_OPENCV
