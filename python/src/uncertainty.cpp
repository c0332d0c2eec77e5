// vita.uncertainty: the measures, the moments over the hypotheses, the normalisation and the
// confidence of vita::uncertainty on torch.Tensor.
#include "bindings.hpp"

#include <vita/backend/torch.hpp>
#include <vita/uncertainty/confidence.hpp>
#include <vita/uncertainty/entropy.hpp>
#include <vita/uncertainty/moments.hpp>
#include <vita/uncertainty/normalization.hpp>
#include <vita/uncertainty/stddev.hpp>
#include <vita/uncertainty/variance.hpp>

#include <vita_python/docstrings.hpp>

namespace vita_python {

namespace {

template <class Measure>
void add_measure_call(py::class_<Measure>& cls)
{
    cls.def(
        "__call__", [](const Measure& u, const tensor& mean, const tensor& variance) { return u(mean, variance); },
        py::arg("mean"), py::arg("variance"), py::call_guard<py::gil_scoped_release>(),
        "u = measure(P, p_var) from the moments over the hypotheses, each (H, W) or (B, H, W).");
}

}  // namespace

void bind_uncertainty(py::module_& m)
{
    namespace u = vita::uncertainty;
    using release = py::call_guard<py::gil_scoped_release>;
    auto variance = policy_class<u::variance>(m, "variance", doc::uncertainty::variance);
    add_measure_call(variance);
    auto stddev = policy_class<u::stddev>(m, "stddev", doc::uncertainty::stddev);
    add_measure_call(stddev);
    auto entropy = policy_class<u::entropy>(m, "entropy", doc::uncertainty::entropy);
    add_measure_call(entropy);

    auto normalize = policy_class<u::per_image_max>(m, "per_image_max", doc::uncertainty::per_image_max,
                                                    param<u::per_image_max>("eps", &u::per_image_max::eps));
    normalize.def(
        "__call__", [](const u::per_image_max& n, const tensor& x) { return n(x); }, py::arg("u"), release(),
        "ũ = u / (max u + ε) with the maximum per image; u (H, W) or (B, H, W).");
    auto confidence = policy_class<u::confidence>(m, "confidence", doc::uncertainty::confidence,
                                                  param<u::confidence>("alpha", &u::confidence::alpha));
    confidence.def(
        "__call__", [](const u::confidence& c, const tensor& normalized) { return c(normalized); },
        py::arg("normalized"), release(), "C = 1 − α·ũ.");

    m.def(
        "moments",
        [](const tensor& logits) {
            auto r = u::moments_of_logits(logits);
            return std::make_pair(std::move(r.mean), std::move(r.variance));
        },
        py::arg("logits"), release(), doc::uncertainty::moments_of_logits);
    m.def(
        "moments_of_probabilities",
        [](const tensor& probabilities) {
            auto r = u::moments_of_probabilities(probabilities);
            return std::make_pair(std::move(r.mean), std::move(r.variance));
        },
        py::arg("probabilities"), release(), doc::uncertainty::moments_of_probabilities);
}

}  // namespace vita_python
