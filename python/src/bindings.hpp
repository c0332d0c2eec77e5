#pragma once
/// @file
/// What every binding file of the Python module shares: the tensor caster, the generic binding of
/// a policy struct (keyword constructor with the C++ defaults, read-write parameters, `__repr__`,
/// equality), and one `bind_<module>` function per C++ module, called by module.cpp.
///
/// A binding calls the one C++ implementation; no formula is restated here.

#include <torch/csrc/utils/pybind.h>  // at::Tensor <-> torch.Tensor (THPVariable), autograd intact
#include <torch/types.h>

#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <functional>
#include <optional>
#include <sstream>
#include <string>
#include <utility>

#include <vita/loss/value_and_grad.hpp>

namespace vita_python {

namespace py = pybind11;
using tensor = at::Tensor;

/// One public parameter of a policy struct: its Python name and its member.
template <class Policy, class Value>
struct field
{
    const char* name;
    Value Policy::*member;
};

template <class Policy, class Base, class Value>
field<Policy, Value> param(const char* name, Value Base::*member)
{
    return {name, static_cast<Value Policy::*>(member)};
}

/// `repr(value)` of a parameter as Python writes it.
template <class Value>
std::string python_repr(const Value& value)
{
    return py::repr(py::cast(value)).template cast<std::string>();
}

/// Binds `Policy` as the class `name` of `scope`: a constructor taking every field as a keyword
/// argument whose default is the field's value in a default-constructed `Policy` (the C++
/// defaults, never restated), the fields as read-write attributes, `__repr__` showing them, and
/// `==` on them. The caller adds the call operators.
template <class Policy, class... Values>
py::class_<Policy> policy_class(py::handle scope, const char* name, const char* doc, field<Policy, Values>... fields)
{
    py::class_<Policy> cls(scope, name, doc);
    [[maybe_unused]] const Policy defaults{};
    cls.def(py::init([fields...](Values... values) {
                Policy p{};
                ((p.*(fields.member) = std::move(values)), ...);
                return p;
            }),
            py::arg_v(fields.name, defaults.*(fields.member), python_repr(defaults.*(fields.member)).c_str())...);
    (cls.def_readwrite(fields.name, fields.member), ...);
    const std::string qualified = py::cast<std::string>(scope.attr("__name__")) + "." + name;
    cls.def("__repr__", [qualified, fields...](const Policy& p) {
        std::ostringstream out;
        out << qualified << "(";
        [[maybe_unused]] const char* separator = "";
        ((out << separator << fields.name << "=" << python_repr(p.*(fields.member)), separator = ", "), ...);
        out << ")";
        return out.str();
    });
    // Equal when of one class with the same parameters (their exact reprs: floats print round-trip).
    cls.def("__eq__", [](const py::object& a, const py::object& b) {
        return py::type::of(a).is(py::type::of(b)) && py::repr(a).equal(py::repr(b));
    });
    return cls;
}

/// Any per-hypothesis loss behind one type, so that each strategy is instantiated once: a bound
/// vita.loss object (its C++ code, called without the GIL) or a Python object with
/// `per_image(logits, target, valid=None)` and, for `value_and_grad`, `value_and_grad(...)`
/// (called with the GIL re-acquired). Built and destroyed with the GIL held.
struct erased_loss
{
    using gradient = vita::loss::value_and_grad_result<tensor, tensor>;
    std::function<tensor(const tensor&, const tensor&, const tensor*)> per_image_of;
    std::function<gradient(const tensor&, const tensor&, const tensor*)> value_and_grad_of;

    tensor per_image(const tensor& x, const tensor& target) const { return per_image_of(x, target, nullptr); }
    tensor per_image(const tensor& x, const tensor& target, const tensor& valid) const
    {
        return per_image_of(x, target, &valid);
    }
    gradient value_and_grad(const tensor& x, const tensor& target) const { return value_and_grad_of(x, target, nullptr); }
    gradient value_and_grad(const tensor& x, const tensor& target, const tensor& valid) const
    {
        return value_and_grad_of(x, target, &valid);
    }
};

/// `loss` as an erased_loss (defined in loss.cpp).
erased_loss as_loss(py::handle loss);

void bind_errors(py::module_& m);
void bind_loss(py::module_& m);
void bind_strategy(py::module_& m);
void bind_uncertainty(py::module_& m);
void bind_fusion(py::module_& m);
void bind_pipeline(py::module_& m);
void bind_metrics(py::module_& m);
void bind_geometry(py::module_& m);
void bind_synth(py::module_& m);
void bind_data(py::module_& m);  // with OpenCV only (VITA_WITH_OPENCV)
void bind_model(py::module_& m);

}  // namespace vita_python
