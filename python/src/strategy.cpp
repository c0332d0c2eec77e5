// vita.strategy: vita::strategy on torch.Tensor, composable with any vita.loss object (or a Python
// loss with per_image) as in C++: vita.strategy.wta()(vita.loss.pdt(), logits, target).
#include "bindings.hpp"

#include <vita/backend/torch.hpp>
#include <vita/strategy/amcl.hpp>
#include <vita/strategy/independent.hpp>
#include <vita/strategy/relaxed_wta.hpp>
#include <vita/strategy/schedule/constant.hpp>
#include <vita/strategy/schedule/exponential.hpp>
#include <vita/strategy/schedule/linear.hpp>
#include <vita/strategy/wta.hpp>

#include <vita_python/docstrings.hpp>

namespace vita_python {

namespace {

/// Adds the calls of vita::strategy::hypothesis_weighting to a bound strategy.
template <class Strategy>
void add_strategy_calls(py::class_<Strategy>& cls)
{
    cls.def(
        "__call__", [](const Strategy& s, const tensor& per_hypothesis) { return s(per_hypothesis); },
        py::arg("per_hypothesis"), py::call_guard<py::gil_scoped_release>(),
        "The 0-d training scalar for per-image, per-hypothesis losses (B, K).");
    cls.def(
        "__call__",
        [](const Strategy& s, py::handle loss, const tensor& logits, const tensor& target,
           const std::optional<tensor>& valid) {
            const erased_loss l = as_loss(loss);
            py::gil_scoped_release release;
            return valid ? s(l, logits, target, *valid) : s(l, logits, target);
        },
        py::arg("loss"), py::arg("logits"), py::arg("target"), py::arg("valid") = py::none(),
        "The 0-d training scalar of a per-hypothesis loss on logits (B, K, H, W) and a target (B, H, W).");
    cls.def(
        "breakdown",
        [](const Strategy& s, const tensor& per_hypothesis) {
            auto r = s.breakdown(per_hypothesis);
            return py::make_tuple(r.value, r.per_image, r.weights);
        },
        py::arg("per_hypothesis"),
        "(value, per_image (B,), weights (B, K), detached) for losses (B, K): which hypothesis each image trained.");
    cls.def(
        "value_and_grad",
        [](const Strategy& s, py::handle loss, const tensor& logits, const tensor& target,
           const std::optional<tensor>& valid) {
            const erased_loss l = as_loss(loss);
            py::gil_scoped_release release;
            auto r = valid ? s.value_and_grad(l, logits, target, *valid) : s.value_and_grad(l, logits, target);
            return std::make_pair(std::move(r.value), std::move(r.grad));
        },
        py::arg("loss"), py::arg("logits"), py::arg("target"), py::arg("valid") = py::none(),
        "The training scalar and its analytic gradient with respect to the logits (outside autograd).");
}

template <class Schedule>
void add_schedule_call(py::class_<Schedule>& cls)
{
    cls.def("__call__", &Schedule::operator(), py::arg("step"), "The value at `step` (an epoch or iteration, >= 0).");
}

}  // namespace

void bind_strategy(py::module_& m)
{
    namespace s = vita::strategy;
    auto independent = policy_class<s::independent>(m, "independent", doc::strategy::independent_weights);
    add_strategy_calls(independent);
    auto wta = policy_class<s::wta>(m, "wta", doc::strategy::wta_weights);
    add_strategy_calls(wta);
    auto relaxed_wta = policy_class<s::relaxed_wta>(m, "relaxed_wta", doc::strategy::relaxed_wta_weights,
                                                    param<s::relaxed_wta>("epsilon", &s::relaxed_wta::epsilon));
    add_strategy_calls(relaxed_wta);
    auto amcl = policy_class<s::amcl>(m, "amcl", doc::strategy::amcl_weights,
                                      param<s::amcl>("temperature", &s::amcl::temperature),
                                      param<s::amcl>("wta_below", &s::amcl::wta_below));
    add_strategy_calls(amcl);

    auto schedule = m.def_submodule("schedule", "vita::strategy::schedule: temperatures over training (aMCL).");
    namespace sc = s::schedule;
    auto constant = policy_class<sc::constant>(schedule, "constant", doc::strategy::schedule::constant,
                                               param<sc::constant>("value", &sc::constant::value));
    add_schedule_call(constant);
    auto exponential = policy_class<sc::exponential>(
        schedule, "exponential", doc::strategy::schedule::exponential, param<sc::exponential>("t0", &sc::exponential::t0),
        param<sc::exponential>("rate", &sc::exponential::rate), param<sc::exponential>("floor", &sc::exponential::floor));
    add_schedule_call(exponential);
    auto linear = policy_class<sc::linear>(schedule, "linear", doc::strategy::schedule::linear,
                                           param<sc::linear>("start", &sc::linear::start),
                                           param<sc::linear>("end", &sc::linear::end),
                                           param<sc::linear>("steps", &sc::linear::steps),
                                           param<sc::linear>("floor", &sc::linear::floor));
    add_schedule_call(linear);
}

}  // namespace vita_python
