// vita.metrics: confusion counts, IoU/precision/recall (micro or macro, torchmetrics' zero_division)
// and the PR curve with its AP, of vita::metrics, on torch.Tensor scores and targets.
#include "bindings.hpp"

#include <vita/backend/torch.hpp>
#include <vita/metrics/confusion.hpp>
#include <vita/metrics/pr_curve.hpp>

#include <vita_python/docstrings.hpp>

namespace vita_python {

void bind_metrics(py::module_& m)
{
    namespace me = vita::metrics;
    py::enum_<me::zero_division>(m, "zero_division", doc::metrics::zero_division)
        .value("skip", me::zero_division::skip, "undefined: left out of a macro average; a single ratio throws")
        .value("zero", me::zero_division::zero, "0, torchmetrics' and scikit-learn's zero_division=0")
        .value("one", me::zero_division::one, "1, torchmetrics' zero_division=1");
    py::enum_<me::average>(m, "average", doc::metrics::average)
        .value("micro", me::average::micro, "from the dataset-level pixel counts (the paper's tables)")
        .value("macro", me::average::macro, "the mean of the per-image scores");

    py::class_<me::binary_scores>(m, "binary_scores", doc::metrics::binary_scores)
        .def_readonly("iou", &me::binary_scores::iou)
        .def_readonly("precision", &me::binary_scores::precision)
        .def_readonly("recall", &me::binary_scores::recall)
        .def_property_readonly("images",
                               [](const me::binary_scores& s) {
                                   return py::dict(py::arg("iou") = s.images.iou, py::arg("precision") = s.images.precision,
                                                   py::arg("recall") = s.images.recall);
                               })
        .def("__repr__", [](const me::binary_scores& s) {
            return "vita.metrics.binary_scores(iou=" + python_repr(s.iou) + ", precision=" + python_repr(s.precision) +
                   ", recall=" + python_repr(s.recall) + ")";
        });

    auto counts = policy_class<me::binary_counts>(
        m, "binary_counts", doc::metrics::binary_counts, param<me::binary_counts>("tp", &me::binary_counts::tp),
        param<me::binary_counts>("fp", &me::binary_counts::fp), param<me::binary_counts>("fn", &me::binary_counts::fn),
        param<me::binary_counts>("tn", &me::binary_counts::tn));
    counts.def("iou", &me::binary_counts::iou, py::arg("zero_division"))
        .def("precision", &me::binary_counts::precision, py::arg("zero_division"))
        .def("recall", &me::binary_counts::recall, py::arg("zero_division"))
        .def("scores", &me::binary_counts::scores, py::arg("zero_division"));

    const me::confusion_options confusion_defaults{};
    py::class_<me::confusion>(m, "confusion", doc::metrics::confusion)
        .def(py::init([](double threshold, int ignore_label) { return me::confusion({threshold, ignore_label}); }),
             py::arg("threshold") = confusion_defaults.threshold, py::arg("ignore_label") = confusion_defaults.ignore_label)
        .def("add", &me::confusion::add<tensor, tensor>, py::arg("score"), py::arg("target"),
             py::call_guard<py::gil_scoped_release>(), "Counts one image (H, W) or a batch (B, H, W).")
        .def("counts", &me::confusion::counts, "The dataset-level counts (the sum over images).")
        .def("per_image", &me::confusion::per_image, "The counts of each image added so far, in order.")
        .def("scores", &me::confusion::scores, py::arg("average") = me::average::micro,
             py::arg("zero_division") = me::zero_division::skip,
             "IoU, precision and recall averaged as `average` says, 0/0 resolved by `zero_division`.");

    const me::pr_curve_options pr_defaults{};
    py::class_<me::pr_curve>(m, "pr_curve", doc::metrics::pr_curve)
        .def(py::init([](int thresholds, int ignore_label) { return me::pr_curve({thresholds, ignore_label}); }),
             py::arg("thresholds") = pr_defaults.thresholds, py::arg("ignore_label") = pr_defaults.ignore_label)
        .def("add", &me::pr_curve::add<tensor, tensor>, py::arg("score"), py::arg("target"),
             py::call_guard<py::gil_scoped_release>(), "Adds one image (H, W) or a batch (B, H, W).")
        .def(
            "points",
            [](const me::pr_curve& c) {
                py::list out;
                for (const auto& p : c.points())
                    out.append(py::make_tuple(p.threshold, p.precision, p.recall));
                return out;
            },
            "(threshold, precision, recall) at every threshold, ascending.")
        .def("average_precision", &me::pr_curve::average_precision, "AP = Σ_j (r_j − r_{j+1}) · p_j.")
        .def("thresholds", &me::pr_curve::thresholds);
}

}  // namespace vita_python
