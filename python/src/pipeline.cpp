// vita.postprocess: vita::pipeline::postprocess. CPU tensors of the library's policies take the
// fused host pass on the tensors' own memory (no copy in, none out); tensors that carry autograd,
// live on another device or are not contiguous, and fusion policies written in Python, take the
// generic path on the torch backend. The result says which path ran.
#include "bindings.hpp"

#include <vita/backend/torch.hpp>
#include <vita/fusion/conservative_product.hpp>
#include <vita/fusion/min_of_factors.hpp>
#include <vita/fusion/semantic_only.hpp>
#include <vita/fusion/weighted_geometric_mean.hpp>
#include <vita/pipeline/postprocess.hpp>
#include <vita/uncertainty/entropy.hpp>
#include <vita/uncertainty/stddev.hpp>
#include <vita/uncertainty/variance.hpp>

#include <memory>
#include <vector>

#include <vita_python/docstrings.hpp>

namespace vita_python {

namespace {

/// The maps of vita.postprocess, with the path that computed them.
struct postprocess_maps
{
    tensor probability, uncertainty, confidence, r_slope, r_elev, traversability;
    std::string path;  ///< "fused" (host pass) or "generic" (torch backend)
};

/// A fusion policy written in Python: any callable (confidence, p, r_slope, r_elev) -> tensor.
/// A borrowed handle (the call's argument keeps it alive), so copies need no GIL.
struct python_fusion
{
    py::handle fuse;

    tensor operator()(const tensor& c, const tensor& p, const tensor& r_slope, const tensor& r_elev) const
    {
        py::gil_scoped_acquire gil;
        return fuse(c, p, r_slope, r_elev).cast<tensor>();
    }
};

/// A vector's values as a tensor that owns them (no copy).
template <class T>
tensor adopt(std::vector<T>&& values, at::IntArrayRef shape)
{
    auto* owner = new std::vector<T>(std::move(values));
    return torch::from_blob(owner->data(), shape, [owner](void*) { delete owner; },
                            torch::TensorOptions().dtype(c10::CppTypeToScalarType<T>::value));
}

bool fused_eligible(const tensor& semantic, const tensor& geometric)
{
    const auto host = [&](const tensor& x) {
        return x.device().is_cpu() && x.is_contiguous() && !x.requires_grad() &&
               (x.scalar_type() == at::kFloat || x.scalar_type() == at::kDouble);
    };
    return host(semantic) && host(geometric) && semantic.scalar_type() == geometric.scalar_type() &&
           (semantic.dim() == 3 || semantic.dim() == 4);
}

/// The hypothesis axis of (K, H, W) or (B, K, H, W) logits.
int hypothesis_axis(const tensor& semantic) { return semantic.dim() == 3 ? 0 : 1; }

/// R_slope and R_elev = σ(G), as the post-processing computes them.
std::pair<tensor, tensor> risks(const tensor& geometric, int axis)
{
    const auto risk = torch::sigmoid(geometric);
    return {risk.select(axis, 0), risk.select(axis, 1)};
}

template <class Post>
postprocess_maps run_generic(const Post& post, const tensor& semantic, const tensor& geometric)
{
    auto r = post(semantic, geometric);
    auto [r_slope, r_elev] = risks(geometric, hypothesis_axis(semantic));
    return {r.probability, r.uncertainty, r.confidence, r_slope, r_elev, r.traversability, "generic"};
}

template <class T, class Post>
postprocess_maps run_fused(const Post& post, const tensor& semantic, const tensor& geometric)
{
    const vita::shape_t shape(semantic.sizes().begin(), semantic.sizes().end());
    auto r = post.fused(semantic.data_ptr<T>(), geometric.data_ptr<T>(), shape);
    const int axis = hypothesis_axis(semantic);
    std::vector<std::int64_t> maps(shape.begin(), shape.end());
    maps.erase(maps.begin() + axis);
    auto [r_slope, r_elev] = risks(geometric, axis);
    return {adopt(std::move(r.probability), maps), adopt(std::move(r.uncertainty), maps),
            adopt(std::move(r.confidence), maps), r_slope, r_elev, adopt(std::move(r.traversability), maps), "fused"};
}

template <class Measure, class Fusion>
postprocess_maps run(const Measure& measure, const Fusion& fuse, double alpha, double eps, const tensor& semantic,
                     const tensor& geometric, bool allow_fused)
{
    vita::pipeline::postprocess<Measure, Fusion> post{measure, {eps}, {alpha}, fuse};
    if constexpr (!std::is_same_v<Fusion, python_fusion>)
        if (allow_fused && fused_eligible(semantic, geometric))
            return semantic.scalar_type() == at::kFloat ? run_fused<float>(post, semantic, geometric)
                                                        : run_fused<double>(post, semantic, geometric);
    return run_generic(post, semantic, geometric);
}

/// Calls `run` with the C++ type of `fusion`: a vita.fusion policy, or a Python callable.
template <class Measure>
postprocess_maps with_fusion(const Measure& measure, py::handle fusion, double alpha, double eps, const tensor& semantic,
                             const tensor& geometric, bool allow_fused)
{
    namespace f = vita::fusion;
    const auto call = [&](const auto& fuse) {
        py::gil_scoped_release release;
        return run(measure, fuse, alpha, eps, semantic, geometric, allow_fused);
    };
    if (py::isinstance<f::conservative_product>(fusion))
        return call(fusion.cast<f::conservative_product>());
    if (py::isinstance<f::min_of_factors>(fusion))
        return call(fusion.cast<f::min_of_factors>());
    if (py::isinstance<f::semantic_only>(fusion))
        return call(fusion.cast<f::semantic_only>());
    if (py::isinstance<f::weighted_geometric_mean>(fusion))
        return call(fusion.cast<f::weighted_geometric_mean>());
    if (!PyCallable_Check(fusion.ptr()))
        throw py::type_error("argument 'fusion' is a " + py::cast<std::string>(py::repr(py::type::of(fusion))) +
                             "; expected a vita.fusion policy or a callable (confidence, p, r_slope, r_elev)");
    return call(python_fusion{fusion});
}

}  // namespace

void bind_pipeline(py::module_& m)
{
    namespace u = vita::uncertainty;
    py::class_<postprocess_maps>(m, "postprocess_result",
                                 "The maps of vita.postprocess, each (H, W) or (B, H, W), and the path that ran.")
        .def_readonly("probability", &postprocess_maps::probability, "P = mean_k σ(M_k)")
        .def_readonly("uncertainty", &postprocess_maps::uncertainty, "u = measure(P, p_var) before normalisation")
        .def_readonly("confidence", &postprocess_maps::confidence, "C = 1 − α·u/(max u + ε)")
        .def_readonly("r_slope", &postprocess_maps::r_slope, "R_slope = σ(G_slope)")
        .def_readonly("r_elev", &postprocess_maps::r_elev, "R_elev = σ(G_elev)")
        .def_readonly("traversability", &postprocess_maps::traversability, "T = fusion(C, P, R_slope, R_elev)")
        .def_readonly("path", &postprocess_maps::path, "'fused' (the host pass) or 'generic' (the torch backend)")
        .def("__iter__", [](const postprocess_maps& r) {  // P, C, R_slope, R_elev, T = vita.postprocess(...)
            return py::iter(py::make_tuple(r.probability, r.confidence, r.r_slope, r.r_elev, r.traversability));
        });

    const vita::pipeline::postprocess<> defaults{};
    m.def(
        "postprocess",
        [](const tensor& semantic, const tensor& geometric, py::handle measure, py::handle fusion, double alpha,
           double eps, bool allow_fused) {
            if (py::isinstance<u::variance>(measure))
                return with_fusion(u::variance{}, fusion, alpha, eps, semantic, geometric, allow_fused);
            if (py::isinstance<u::stddev>(measure))
                return with_fusion(u::stddev{}, fusion, alpha, eps, semantic, geometric, allow_fused);
            if (py::isinstance<u::entropy>(measure))
                return with_fusion(u::entropy{}, fusion, alpha, eps, semantic, geometric, allow_fused);
            throw py::type_error("argument 'measure' is a " + py::cast<std::string>(py::repr(py::type::of(measure))) +
                                 "; expected vita.uncertainty.variance(), stddev() or entropy()");
        },
        py::arg("semantic_logits"), py::arg("geometric_logits"), py::arg("measure") = u::variance{},
        py::arg("fusion") = defaults.fuse, py::arg("alpha") = defaults.confidence.alpha,
        py::arg("eps") = defaults.normalize.eps, py::arg("allow_fused") = true, doc::pipeline::postprocess);
}

}  // namespace vita_python
