// The extension module vita._vita: one submodule per C++ module, mirroring the namespaces.
#include "bindings.hpp"

#include <vita/core/memory.hpp>
#include <vita/version.hpp>

namespace {

/// `vita.<path>`: a submodule named as users import it (not `vita._vita.<path>`), so that classes
/// and reprs read `vita.loss.pdt`.
pybind11::module_ submodule(pybind11::module_& parent, const char* name, const char* doc)
{
    auto sub = parent.def_submodule(name, doc);
    const std::string parent_name = parent.attr("__name__").cast<std::string>();
    sub.attr("__name__") = (parent_name == "vita._vita" || parent_name == "_vita" ? std::string("vita") : parent_name) +
                           "." + name;
    return sub;
}

}  // namespace

PYBIND11_MODULE(_vita, m)
{
    namespace vp = vita_python;
    m.doc() = "vita: reliable traversability estimation (the C++ templates of include/vita/, bound once).";
    m.attr("__version__") = std::to_string(VITA_VERSION_MAJOR) + "." + std::to_string(VITA_VERSION_MINOR) + "." +
                            std::to_string(VITA_VERSION_PATCH);
    vp::bind_errors(m);
    m.def(
        "keep_large_allocations_in_heap", [] { return vita::keep_large_allocations_in_heap(); },
        "glibc: keep freed blocks up to 256 MiB in the heap instead of unmapping them (vita::"
        "keep_large_allocations_in_heap, which the C++ programs and benchmarks call). Returns whether it applied. "
        "A training loop over 512x512 maps allocates and frees many 1 MiB arrays; without it each is an mmap, "
        "a munmap and fresh page faults.");
    auto loss = submodule(m, "loss", "vita::loss: the losses on torch.Tensor (autograd through the torch backend).");
    vp::bind_loss(loss);
    auto strategy = submodule(m, "strategy", "vita::strategy: the multi-hypothesis strategies and their schedules.");
    vp::bind_strategy(strategy);
    auto uncertainty = submodule(m, "uncertainty", "vita::uncertainty: uncertainty measures and the confidence.");
    vp::bind_uncertainty(uncertainty);
    auto fusion = submodule(m, "fusion", "vita::fusion: the traversability score fusion policies.");
    vp::bind_fusion(fusion);
    vp::bind_pipeline(m);  // vita.postprocess (vita::pipeline), after the policies it takes as defaults
    auto metrics = submodule(m, "metrics", "vita::metrics: IoU, precision, recall and PR curves.");
    vp::bind_metrics(metrics);
    auto geometry = submodule(m, "geometry", "vita::geometry: the geometric pseudo-labels on numpy arrays.");
    vp::bind_geometry(geometry);
    auto synth = submodule(m, "synth", "vita::synth: the synthetic off-road world.");
    vp::bind_synth(synth);
    auto nn = submodule(m, "nn", "vita::nn: the ViTA model.");
    vp::bind_model(nn);
#if VITA_WITH_OPENCV
    auto data = submodule(m, "_data", "vita::data: the dataset readers (see vita.data).");
    vp::bind_data(data);
#endif
}
