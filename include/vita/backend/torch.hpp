#pragma once
/// @file
/// The LibTorch backend: values are `torch::Tensor` on any device, float or double. Every
/// primitive is an ATen operation, so autograd flows through the algorithms and the losses train
/// a model; `stop_gradient` is `detach()`. Reductions accumulate in double (`dtype=kDouble`) and
/// cast back, which autograd differentiates exactly.
///
/// @code
/// auto logits = torch::randn({2, 3, 64, 64}, torch::requires_grad());
/// auto p = vita::backend::torch::sigmoid(logits);   // differentiable
/// @endcode

#include <torch/types.h>

#include <cstdint>
#include <type_traits>
#include <vector>

#include <vita/backend/backend.hpp>
#include <vita/backend/primitive_checks.hpp>
#include <vita/core/error.hpp>
#include <vita/core/shape.hpp>

namespace vita::backend {

/// Primitives over `torch::Tensor` (see docs/backends.md for the contract).
struct torch
{
    /// Checked by tests/backend/test_contract.cpp for every value type it serves: deduction skips
    /// the contract check (<vita/backend/contract.hpp>).
    static constexpr bool verified_contract = true;

    /// The element type is a run-time property of a tensor (its dtype); code that needs a
    /// compile-time type names it, as in `to_host<double>(x)`.
    template <class X>
    using scalar_type = void;

    using tensor_type = ::torch::Tensor;

    // --- introspection and conversion ---------------------------------------------------------

    static shape_t shape(const tensor_type& x)
    {
        const auto s = x.sizes();
        return shape_t(s.begin(), s.end());
    }

    /// A zero-copy CPU view of row-major values at `data` (the caller keeps ownership).
    template <class T>
    static tensor_type view(T* data, const shape_t& dims)
    {
        return ::torch::from_blob(const_cast<std::remove_const_t<T>*>(data), dims, dtype_of<std::remove_const_t<T>>());
    }

    static tensor_type eval(const tensor_type& x) { return x.contiguous(); }

    /// A contiguous row-major host copy of `x`, converted to `T`.
    template <class T>
    static std::vector<T> to_host(const tensor_type& x)
    {
        const auto c = x.detach().to(::torch::kCPU, dtype_of<T>()).contiguous();
        return std::vector<T>(c.template data_ptr<T>(), c.template data_ptr<T>() + c.numel());
    }

    /// A tensor of `shape` holding `values`, with the dtype and device of `like`.
    template <class T>
    static tensor_type from_host(const std::vector<T>& values, const shape_t& shape, const tensor_type& like)
    {
        detail::check_fill(values.size(), shape);
        return ::torch::from_blob(const_cast<T*>(values.data()), shape, dtype_of<T>())
            .to(like.options().requires_grad(false), /*non_blocking=*/false, /*copy=*/true);
    }

    static tensor_type full_like(const tensor_type& x, double value) { return ::torch::full_like(x, value); }

    static double item(const tensor_type& x)
    {
        detail::check_single(shape(x));
        return x.item<double>();
    }

    static bool all_finite(const tensor_type& x) { return ::torch::isfinite(x).all().item<bool>(); }
    static tensor_type stop_gradient(const tensor_type& x) { return x.detach(); }

    // --- element-wise -------------------------------------------------------------------------

    static tensor_type neg(const tensor_type& x) { return -x; }
    static tensor_type exp(const tensor_type& x) { return x.exp(); }
    static tensor_type log(const tensor_type& x) { return x.log(); }
    static tensor_type log1p(const tensor_type& x) { return x.log1p(); }
    static tensor_type abs(const tensor_type& x) { return x.abs(); }
    static tensor_type sqrt(const tensor_type& x) { return x.sqrt(); }
    static tensor_type square(const tensor_type& x) { return x * x; }
    static tensor_type sigmoid(const tensor_type& x) { return x.sigmoid(); }
    static tensor_type log_sigmoid(const tensor_type& x) { return ::torch::log_sigmoid(x); }
    static tensor_type sign(const tensor_type& x) { return x.sign(); }
    static tensor_type pow(const tensor_type& x, double p) { return x.pow(p); }
    static tensor_type clamp(const tensor_type& x, double lo, double hi) { return x.clamp(lo, hi); }

    static tensor_type add(const tensor_type& a, const tensor_type& b) { same(a, b, "add"); return a + b; }
    static tensor_type sub(const tensor_type& a, const tensor_type& b) { same(a, b, "sub"); return a - b; }
    static tensor_type mul(const tensor_type& a, const tensor_type& b) { same(a, b, "mul"); return a * b; }
    static tensor_type div(const tensor_type& a, const tensor_type& b) { same(a, b, "div"); return a / b; }
    static tensor_type maximum(const tensor_type& a, const tensor_type& b) { same(a, b, "maximum"); return ::torch::max(a, b); }
    static tensor_type minimum(const tensor_type& a, const tensor_type& b) { same(a, b, "minimum"); return ::torch::min(a, b); }
    static tensor_type add(const tensor_type& x, double s) { return x + s; }
    static tensor_type add(double s, const tensor_type& x) { return x + s; }
    static tensor_type sub(const tensor_type& x, double s) { return x - s; }
    static tensor_type sub(double s, const tensor_type& x) { return s - x; }
    static tensor_type mul(const tensor_type& x, double s) { return x * s; }
    static tensor_type mul(double s, const tensor_type& x) { return x * s; }
    static tensor_type div(const tensor_type& x, double s) { return x / s; }
    static tensor_type div(double s, const tensor_type& x) { return s / x; }
    static tensor_type maximum(const tensor_type& x, double s) { return x.clamp_min(s); }
    static tensor_type minimum(const tensor_type& x, double s) { return x.clamp_max(s); }

    static tensor_type greater(const tensor_type& x, double s) { return (x > s).to(x.scalar_type()); }
    static tensor_type equal(const tensor_type& x, double s) { return (x == s).to(x.scalar_type()); }

    static tensor_type where(const tensor_type& mask, const tensor_type& a, const tensor_type& b)
    {
        same(mask, a, "where");
        same(mask, b, "where");
        return ::torch::where(mask != 0, a, b);
    }

    // --- reductions (accumulated in double) ---------------------------------------------------

    static tensor_type sum(const tensor_type& x) { return x.sum(::torch::kDouble).to(x.scalar_type()); }
    static tensor_type mean(const tensor_type& x) { return (x.sum(::torch::kDouble) / static_cast<double>(x.numel())).to(x.scalar_type()); }
    static tensor_type max(const tensor_type& x) { nonempty(x, "max"); return x.max(); }
    static tensor_type min(const tensor_type& x) { nonempty(x, "min"); return x.min(); }

    static tensor_type sum(const tensor_type& x, int axis)
    {
        return x.sum({checked_axis(x, axis)}, false, ::torch::kDouble).to(x.scalar_type());
    }
    static tensor_type mean(const tensor_type& x, int axis)
    {
        const auto a = checked_axis(x, axis);
        return (x.sum({a}, false, ::torch::kDouble) / static_cast<double>(x.size(a))).to(x.scalar_type());
    }
    static tensor_type max(const tensor_type& x, int axis) { nonempty(x, "max"); return std::get<0>(x.max(checked_axis(x, axis))); }
    static tensor_type min(const tensor_type& x, int axis) { nonempty(x, "min"); return std::get<0>(x.min(checked_axis(x, axis))); }

    // --- shape manipulation -------------------------------------------------------------------

    static tensor_type expand(const tensor_type& x, int axis, const tensor_type& like)
    {
        const int a = detail::check_expand(shape(x), axis, shape(like));
        return x.unsqueeze(a).expand(like.sizes());
    }

    static tensor_type stack(const std::vector<tensor_type>& parts, int axis)
    {
        if (parts.empty())
            throw shape_error("stack: no tensors to stack");
        for (const auto& p : parts)
            if (!p.sizes().equals(parts.front().sizes()))
                throw shape_error("stack: tensors have shapes " + to_string(shape(parts.front())) + " and " +
                                  to_string(shape(p)));
        return ::torch::stack(parts, axis);
    }

    /// Repeats `x` over the trailing axes of `like` (x's shape is a prefix of like's shape).
    static tensor_type expand_trailing(const tensor_type& x, const tensor_type& like)
    {
        const auto ls = shape(like);
        const auto xs = shape(x);
        detail::check_trailing(xs, ls);
        shape_t reshaped(ls.size(), 1);
        std::copy(xs.begin(), xs.end(), reshaped.begin());
        return x.reshape(reshaped).expand(like.sizes());
    }

    /// The slice `index` along `axis` (rank − 1), a view.
    static tensor_type select(const tensor_type& x, int axis, std::int64_t index)
    {
        const auto a = checked_axis(x, axis);
        if (index < 0 || index >= x.size(a))
            throw shape_error("select: index " + std::to_string(index) + " is out of range for axis " +
                              std::to_string(a) + " of shape " + to_string(shape(x)));
        return x.select(a, index);
    }

    static tensor_type one_hot_argmin(const tensor_type& x, int axis)
    {
        const auto a = checked_axis(x, axis);
        const auto d = x.detach();
        return ::torch::zeros_like(d).scatter_(a, d.argmin(a, /*keepdim=*/true), 1.0);
    }

private:
    template <class T>
    static ::torch::Dtype dtype_of()
    {
        return ::c10::CppTypeToScalarType<T>::value;
    }

    static void same(const tensor_type& a, const tensor_type& b, const char* what)
    {
        if (!a.sizes().equals(b.sizes()))
            detail::check_operands(shape(a), shape(b), what);
    }

    static void nonempty(const tensor_type& x, const char* what)
    {
        detail::check_nonempty(x.numel(), what);
    }

    static std::int64_t checked_axis(const tensor_type& x, int axis)
    {
        return detail::normalize_axis(axis, static_cast<std::size_t>(x.dim()));
    }
};

}  // namespace vita::backend

namespace vita {

template <>
struct backend_for<::torch::Tensor>
{
    using type = backend::torch;
};

}  // namespace vita
