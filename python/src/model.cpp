// vita.nn.ViTA: the ViTA model (vita::nn::vita_model, a LibTorch C++-frontend module) from Python:
// model files, the presets, inference to the five maps, and forward/parameters/state_dict on
// the model's own tensors, so that a PyTorch loop can fine-tune it. Its own translation unit (not
// in the unity batch): <torch/torch.h> and the SAM2 port compile beside the other bindings.
#include "bindings.hpp"

#include <vita/nn/sam2/transforms.hpp>
#include <vita/nn/vita_model/checkpoint.hpp>
#include <vita/nn/vita_model/config.hpp>
#include <vita/nn/vita_model/inference.hpp>
#include <vita/nn/vita_model/vita_model.hpp>

#include <memory>

namespace vita_python {

namespace {

namespace vn = vita::nn::vita_model;

/// A model with the configuration it was built from.
struct model_handle
{
    vn::VitaConfig config;
    vn::VitaModel model;
};

py::dict maps_of(const vn::VitaInference& m)
{
    py::dict out;  // P, C, R_slope, R_elev, T (the geometric maps only with geometric tokens)
    out["P"] = m.probability;
    out["uncertainty"] = m.uncertainty;
    out["C"] = m.confidence;
    if (m.r_slope.defined()) {
        out["R_slope"] = m.r_slope;
        out["R_elev"] = m.r_elev;
    }
    out["T"] = m.traversability;
    return out;
}

py::dict outputs_of(const vn::VitaOutput& o)
{
    py::dict out;
    out["semantic_logits"] = o.semantic_logits;
    if (o.geometric_logits.defined())
        out["geometric_logits"] = o.geometric_logits;
    if (o.aux_depth.defined())
        out["aux_depth"] = o.aux_depth;
    return out;
}

std::shared_ptr<model_handle> adopt(vn::VitaConfig config, vn::VitaModel model)
{
    model->eval();
    return std::make_shared<model_handle>(model_handle{std::move(config), std::move(model)});
}

}  // namespace

void bind_model(py::module_& m)
{
    py::class_<model_handle, std::shared_ptr<model_handle>>(
        m, "ViTA",
        "The ViTA model (docs/nn/vita.md): a SAM2 image path, a cross-modal transformer with prompt, semantic and "
        "geometric tokens, and their heads. Built from a model file (load) or a preset (from_config); in eval mode "
        "after either. forward(x) carries autograd on the model's own parameters (parameters(), state_dict()), so a "
        "PyTorch optimiser over parameters() fine-tunes it.")
        .def_static(
            "load",
            [](const std::string& path) {
                auto [config, model] = vn::load_vita_model(path);
                return adopt(std::move(config), std::move(model));
            },
            py::arg("path"), py::call_guard<py::gil_scoped_release>(),
            "A ViTA model file (`vita model init`, `vita train`): its configuration and weights.")
        .def_static(
            "from_config",
            [](const std::string& name, const std::optional<std::string>& init, std::uint64_t seed) {
                auto config = vn::preset(name);
                torch::manual_seed(seed);
                vn::VitaModel model(config.model);
                if (init)
                    vn::init_from_sam2(*model, vita::nn::checkpoint::load_checkpoint(*init), "checkpoint '" + *init + "'");
                return adopt(std::move(config), std::move(model));
            },
            py::arg("name"), py::arg("init") = py::none(), py::arg("seed") = 0, py::call_guard<py::gil_scoped_release>(),
            "A preset (a1-genie … a5-vita, and their -cpu variants: Hiera-T at 256), random with torch seed `seed`, "
            "then initialised from an official SAM2 checkpoint `init` where given (as `vita model init`).")
        .def(
            "save", [](const model_handle& h, const std::string& path) { vn::save_vita_model(path, h.config, *h.model); },
            py::arg("path"), py::call_guard<py::gil_scoped_release>(), "Writes a model file (configuration and weights).")
        .def(
            "forward", [](model_handle& h, const tensor& x) { return outputs_of(h.model->forward(x)); }, py::arg("x"),
            "The raw outputs on a preprocessed batch x (B, 3, S, S): semantic_logits (B, K_s, S/4, S/4), "
            "geometric_logits (B, 2, S/4, S/4) where the model has geometric tokens, aux_depth in training mode. "
            "Autograd flows to parameters().")
        .def(
            "__call__", [](model_handle& h, const tensor& x) { return outputs_of(h.model->forward(x)); }, py::arg("x"))
        .def(
            "infer",
            [](model_handle& h, const tensor& image) {
                py::gil_scoped_release release;
                torch::NoGradGuard no_grad;
                const auto s = h.config.model.image_size();
                const auto x = vita::nn::sam2::preprocess_image(image, s);
                const auto maps = vn::infer(h.model->forward(x), image.size(0), image.size(1), h.config.uncertainty,
                                            h.config.fusion, h.config.confidence_alpha);
                py::gil_scoped_acquire gil;
                return maps_of(maps);
            },
            py::arg("image"),
            "The five maps of one RGB image (H, W, 3) uint8 (a torch tensor; torch.from_numpy for an array): "
            "P, C, R_slope, R_elev, T (and the uncertainty u), each (1, H, W), with the configuration's uncertainty, "
            "fusion and α. The image is stretched to S × S as SAM2 does (vita::nn::sam2::preprocess_image); "
            "`vita infer` letterboxes instead, so its maps differ near the borders.")
        .def(
            "parameters",
            [](const model_handle& h) {
                py::list out;
                for (const auto& p : h.model->parameters())
                    out.append(p);
                return out;
            },
            "The model's parameters, the tensors the C++ module computes with (an optimiser step changes the model).")
        .def(
            "state_dict",
            [](const model_handle& h) {
                py::dict out;
                for (const auto& p : h.model->named_parameters())
                    out[py::str(p.key())] = p.value();
                for (const auto& b : h.model->named_buffers())
                    out[py::str(b.key())] = b.value();
                return out;
            },
            "name -> tensor, the keys of the model file, sharing the model's memory.")
        .def(
            "train", [](model_handle& h, bool mode) { h.model->train(mode); }, py::arg("mode") = true)
        .def("eval", [](model_handle& h) { h.model->eval(); })
        .def_property_readonly("name", [](const model_handle& h) { return h.config.name; })
        .def_property_readonly("image_size", [](const model_handle& h) { return h.config.model.image_size(); })
        .def("__repr__", [](const model_handle& h) {
            return "vita.nn.ViTA('" + h.config.name + "', image_size=" + std::to_string(h.config.model.image_size()) +
                   ")";
        });
}

}  // namespace vita_python
