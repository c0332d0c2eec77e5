// vita.loss: vita::loss on torch.Tensor. Every call runs the C++ loss on the torch backend, whose
// primitives are ATen operations, so autograd flows through loss.backward().
#include "bindings.hpp"

#include <vita/backend/torch.hpp>
#include <vita/loss/bce.hpp>
#include <vita/loss/focal.hpp>
#include <vita/loss/pdt.hpp>
#include <vita/loss/reduction.hpp>
#include <vita/loss/smooth_l1.hpp>
#include <vita/loss/ssi_depth.hpp>
#include <vita/loss/tversky.hpp>

#include <vector>

#include <vita_python/docstrings.hpp>

namespace vita_python {

namespace {

using loss_eraser = std::function<std::optional<erased_loss>(py::handle)>;

std::vector<loss_eraser>& loss_erasers()
{
    static std::vector<loss_eraser> erasers;
    return erasers;
}

std::optional<tensor> optional_tensor(const tensor* valid) { return valid ? std::optional<tensor>(*valid) : std::nullopt; }

template <class Loss>
tensor per_image(const Loss& loss, const tensor& x, const tensor& target, const std::optional<tensor>& valid)
{
    return valid ? loss.per_image(x, target, *valid) : loss.per_image(x, target);
}

template <class Loss>
erased_loss::gradient value_and_grad(const Loss& loss, const tensor& x, const tensor& target,
                                     const std::optional<tensor>& valid)
{
    auto r = valid ? loss.value_and_grad(x, target, *valid) : loss.value_and_grad(x, target);
    return {std::move(r.value), std::move(r.grad)};
}

/// Adds the calls of vita::loss::loss_interface to a bound loss, and registers it for strategies.
template <class Loss>
void add_loss_calls(py::class_<Loss>& cls)
{
    using release = py::call_guard<py::gil_scoped_release>;
    cls.def("per_image", &per_image<Loss>, py::arg("logits"), py::arg("target"), py::arg("valid") = py::none(), release(),
            "Per-image losses: (B, K) for logits (B, K, H, W), (B,) for (B, H, W); differentiable.");
    cls.def(
        "value_and_grad",
        [](const Loss& loss, const tensor& x, const tensor& target, const std::optional<tensor>& valid) {
            auto r = value_and_grad(loss, x, target, valid);
            return std::make_pair(std::move(r.value), std::move(r.grad));
        },
        py::arg("logits"), py::arg("target"), py::arg("valid") = py::none(), release(),
        "The per-image losses and their analytic gradient d value[b, k] / d logits[b, k, h, w].");
    cls.def(
        "__call__",
        [](const Loss& loss, const tensor& x, const tensor& target, const std::optional<tensor>& valid,
           vita::loss::reduction r) { return vita::loss::reduce(per_image(loss, x, target, valid), r); },
        py::arg("logits"), py::arg("target"), py::arg("valid") = py::none(),
        py::arg("reduction") = vita::loss::reduction::mean, release(),
        "The reduced 0-d loss: the mean (default) or sum of the per-image losses.");
    loss_erasers().push_back([](py::handle h) -> std::optional<erased_loss> {
        if (!py::isinstance<Loss>(h))
            return std::nullopt;
        const Loss loss = h.cast<Loss>();
        return erased_loss{[loss](const tensor& x, const tensor& y, const tensor* valid) {
                               return valid ? loss.per_image(x, y, *valid) : loss.per_image(x, y);
                           },
                           [loss](const tensor& x, const tensor& y, const tensor* valid) {
                               return value_and_grad(loss, x, y, optional_tensor(valid));
                           }};
    });
}

}  // namespace

erased_loss as_loss(py::handle loss)
{
    for (const auto& erase : loss_erasers())
        if (auto erased = erase(loss))
            return *erased;
    if (!py::hasattr(loss, "per_image"))
        throw py::type_error("argument 'loss' is a " + py::cast<std::string>(py::repr(py::type::of(loss))) +
                             "; expected a vita.loss object or an object with per_image(logits, target, valid=None)");
    const auto object = py::reinterpret_borrow<py::object>(loss);
    return erased_loss{[object](const tensor& x, const tensor& y, const tensor* valid) {
                           py::gil_scoped_acquire gil;
                           return object.attr("per_image")(x, y, optional_tensor(valid)).cast<tensor>();
                       },
                       [object](const tensor& x, const tensor& y, const tensor* valid) {
                           py::gil_scoped_acquire gil;
                           auto r = object.attr("value_and_grad")(x, y, optional_tensor(valid))
                                        .cast<std::pair<tensor, tensor>>();
                           return erased_loss::gradient{std::move(r.first), std::move(r.second)};
                       }};
}

void bind_loss(py::module_& m)
{
    namespace l = vita::loss;
    py::enum_<l::reduction>(m, "reduction", "How per-image losses become the returned value.")
        .value("mean", l::reduction::mean, "the mean of the per-image losses: a 0-d value")
        .value("sum", l::reduction::sum, "their sum: a 0-d value");

    auto focal = policy_class<l::focal>(m, "focal", doc::loss::focal_formula, param<l::focal>("alpha", &l::focal::alpha),
                                        param<l::focal>("gamma", &l::focal::gamma));
    add_loss_calls(focal);

    auto bce = policy_class<l::bce>(m, "bce", doc::loss::bce_formula);
    add_loss_calls(bce);

    auto tversky = policy_class<l::tversky>(m, "tversky", doc::loss::tversky_formula,
                                            param<l::tversky>("alpha_fp", &l::tversky::alpha_fp),
                                            param<l::tversky>("alpha_fn", &l::tversky::alpha_fn),
                                            param<l::tversky>("eps", &l::tversky::eps));
    add_loss_calls(tversky);

    auto smooth_l1 = policy_class<l::smooth_l1>(m, "smooth_l1", doc::loss::smooth_l1_formula,
                                                param<l::smooth_l1>("beta", &l::smooth_l1::beta));
    add_loss_calls(smooth_l1);

    auto ssi_depth = policy_class<l::ssi_depth>(m, "ssi_depth", doc::loss::ssi_depth_formula,
                                                param<l::ssi_depth>("constant_ulps", &l::ssi_depth::constant_ulps));
    add_loss_calls(ssi_depth);

    policy_class<l::perspective>(
        m, "perspective", doc::loss::perspective, param<l::perspective>("focal_alpha", &l::perspective::focal_alpha),
        param<l::perspective>("focal_gamma", &l::perspective::focal_gamma),
        param<l::perspective>("alpha_fp", &l::perspective::alpha_fp),
        param<l::perspective>("alpha_fn", &l::perspective::alpha_fn),
        param<l::perspective>("focal_weight", &l::perspective::focal_weight),
        param<l::perspective>("tversky_weight", &l::perspective::tversky_weight));
    auto pdt = policy_class<l::pdt>(m, "pdt", doc::loss::pdt, param<l::pdt>("perspectives", &l::pdt::perspectives),
                                    param<l::pdt>("tversky_eps", &l::pdt::tversky_eps));
    add_loss_calls(pdt);
    pdt.def_static("gamma_as_focusing", &l::pdt::gamma_as_focusing,
                   "The literal reading of the paper: γ_k ∈ {0.2, 0.5, 0.8} as focusing exponents, no class balance.");
    m.def("sam2_mask", &l::pdt::sam2_mask,
          "SAM2's mask loss (GeNIE's A1 baseline) as a one-perspective pdt: 20 · focal(α 0.25, γ 2) + Dice with "
          "SAM2's +1 smoothing (Tversky α_FP = α_FN = 0.5, ε = 0.5).");
}

}  // namespace vita_python
