// vita.fusion: the fusion policies of vita::fusion on torch.Tensor.
#include "bindings.hpp"

#include <vita/backend/torch.hpp>
#include <vita/fusion/conservative_product.hpp>
#include <vita/fusion/min_of_factors.hpp>
#include <vita/fusion/semantic_only.hpp>
#include <vita/fusion/weighted_geometric_mean.hpp>

#include <vita_python/docstrings.hpp>

namespace vita_python {

namespace {

template <class Fusion>
void add_fusion_call(py::class_<Fusion>& cls)
{
    cls.def(
        "__call__",
        [](const Fusion& fuse, const tensor& confidence, const tensor& p, const tensor& r_slope, const tensor& r_elev) {
            return fuse(confidence, p, r_slope, r_elev);
        },
        py::arg("confidence"), py::arg("p"), py::arg("r_slope"), py::arg("r_elev"),
        py::call_guard<py::gil_scoped_release>(), "T = fuse(C, P, R_slope, R_elev), four maps of one shape.");
}

}  // namespace

void bind_fusion(py::module_& m)
{
    namespace f = vita::fusion;
    auto conservative = policy_class<f::conservative_product>(m, "conservative_product", doc::fusion::conservative_product);
    add_fusion_call(conservative);
    auto min_of = policy_class<f::min_of_factors>(m, "min_of_factors", doc::fusion::min_of_factors);
    add_fusion_call(min_of);
    auto semantic = policy_class<f::semantic_only>(m, "semantic_only", doc::fusion::semantic_only);
    add_fusion_call(semantic);
    using wgm = f::weighted_geometric_mean;
    auto weighted = policy_class<wgm>(m, "weighted_geometric_mean", doc::fusion::weighted_geometric_mean,
                                      param<wgm>("confidence_weight", &wgm::confidence_weight),
                                      param<wgm>("semantic_weight", &wgm::semantic_weight),
                                      param<wgm>("slope_weight", &wgm::slope_weight),
                                      param<wgm>("elevation_weight", &wgm::elevation_weight));
    add_fusion_call(weighted);
}

}  // namespace vita_python
