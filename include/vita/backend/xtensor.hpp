#pragma once
/// @file
/// The xtensor backend: arguments are any xtensor expression (`xt::xarray`, `xt::xtensor`,
/// `xt::adapt` views of the caller's buffers, lazy functions); every primitive evaluates and
/// returns an owning row-major `xt::xarray<T>`. `T` is float or double.
///
/// Reductions accumulate in double whatever `T` is (see docs/backends.md).
///
/// @code
/// std::vector<double> buf(6);
/// auto x = vita::backend::xtensor::view(buf.data(), {2, 3});   // xt::adapt, no copy
/// xt::xarray<double> p = vita::backend::xtensor::sigmoid(x);
/// @endcode

#include <xtensor/xadapt.hpp>
#include <xtensor/xarray.hpp>
#include <xtensor/xbroadcast.hpp>
#include <xtensor/xexpression.hpp>
#include <xtensor/xmanipulation.hpp>
#include <xtensor/xmath.hpp>
#include <xtensor/xoperation.hpp>
#include <xtensor/xreducer.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <type_traits>
#include <vector>

#include <vita/backend/backend.hpp>
#include <vita/backend/scalar_math.hpp>
#include <vita/backend/strided.hpp>
#include <vita/core/error.hpp>
#include <vita/core/shape.hpp>

namespace vita::backend {

namespace detail {

/// True for xtensor containers and adaptors of row-major layout (contiguous host memory).
template <class X, bool = std::is_base_of_v<xt::xcontainer<X>, X>>
struct is_row_major_container : std::false_type
{
};
template <class X>
struct is_row_major_container<X, true> : std::bool_constant<X::static_layout == xt::layout_type::row_major>
{
};

}  // namespace detail

/// Primitives over xtensor expressions (see docs/backends.md for the contract).
struct xtensor
{
    /// Checked by tests/backend/test_contract.cpp for every value type it serves: deduction skips
    /// the contract check (<vita/backend/contract.hpp>).
    static constexpr bool verified_contract = true;

    template <class X>
    using scalar_type = std::remove_const_t<typename std::decay_t<X>::value_type>;

    template <class T>
    using array = xt::xarray<T, xt::layout_type::row_major>;

    /// Containers and adaptors of row-major layout are contiguous host memory (`data()`): on them
    /// `lazy<xtensor>` defers its element-wise chains (<vita/backend/lazy.hpp>); other
    /// expressions (xtensor's own lazy functions, strided views) are evaluated when wrapped.
    static constexpr bool host_contiguous = true;
    template <class X>
    static constexpr bool is_host_contiguous = detail::is_row_major_container<X>::value;

    /// An uninitialised array of `shape` (N: the rank where known at compile time; unused).
    template <class T, int N>
    static auto empty(const shape_t& shape)
    {
        return array<T>::from_shape(std::vector<std::size_t>(shape.begin(), shape.end()));
    }

    // --- introspection and conversion ---------------------------------------------------------

    template <class X>
    static shape_t shape(const X& x)
    {
        const auto& s = x.shape();
        return shape_t(s.begin(), s.end());
    }

    /// A zero-copy view of row-major values at `data` (the caller keeps ownership).
    template <class T>
    static auto view(T* data, const shape_t& dims)
    {
        std::vector<std::size_t> s(dims.begin(), dims.end());
        return xt::adapt(data, static_cast<std::size_t>(vita::numel(dims)), xt::no_ownership(), s);
    }

    template <class X>
    static auto eval(const X& x)
    {
        return array<scalar_type<X>>(x);
    }

    /// A contiguous row-major host copy of `x`, converted to `T`.
    template <class T, class X>
    static std::vector<T> to_host(const X& x)
    {
        const auto e = eval(x);
        return std::vector<T>(e.data(), e.data() + e.size());
    }

    template <class X, class T>
    static auto from_host(const std::vector<T>& values, const shape_t& shape, const X&)
    {
        detail::check_fill(values.size(), shape);
        array<scalar_type<X>> out = array<scalar_type<X>>::from_shape(std::vector<std::size_t>(shape.begin(), shape.end()));
        std::transform(values.begin(), values.end(), out.data(), [](T v) { return static_cast<scalar_type<X>>(v); });
        return out;
    }

    template <class X>
    static auto full_like(const X& x, double value)
    {
        array<scalar_type<X>> out = array<scalar_type<X>>::from_shape(x.shape());
        out.fill(static_cast<scalar_type<X>>(value));
        return out;
    }

    template <class X>
    static double item(const X& x)
    {
        detail::check_single(shape(x));
        return static_cast<double>(*eval(x).data());
    }

    template <class X>
    static bool all_finite(const X& x)
    {
        const auto e = eval(x);
        return detail::all_finite(e.data(), e.size());
    }

    template <class X>
    static X stop_gradient(X x)
    {
        return x;
    }

    // --- element-wise -------------------------------------------------------------------------

    template <class X, class F>
    static auto map(const X& x, F f)
    {
        auto out = eval(x);
        std::transform(out.data(), out.data() + out.size(), out.data(), f);
        return out;
    }

    template <class X> static auto neg(const X& x) { return eval(-x); }
    template <class X> static auto exp(const X& x) { return eval(xt::exp(x)); }
    template <class X> static auto log(const X& x) { return eval(xt::log(x)); }
    template <class X> static auto log1p(const X& x) { return eval(xt::log1p(x)); }
    template <class X> static auto abs(const X& x) { return eval(xt::abs(x)); }
    template <class X> static auto sqrt(const X& x) { return eval(xt::sqrt(x)); }
    template <class X> static auto square(const X& x) { return eval(xt::square(x)); }
    template <class X> static auto sigmoid(const X& x) { return map(x, scalar_math::sigmoid<scalar_type<X>>); }
    template <class X> static auto log_sigmoid(const X& x) { return map(x, scalar_math::log_sigmoid<scalar_type<X>>); }
    template <class X> static auto sign(const X& x) { return map(x, scalar_math::sign<scalar_type<X>>); }
    template <class X> static auto pow(const X& x, double p) { return eval(xt::pow(x, static_cast<scalar_type<X>>(p))); }

    template <class X>
    static auto clamp(const X& x, double lo, double hi)
    {
        using T = scalar_type<X>;
        return eval(xt::clip(x, static_cast<T>(lo), static_cast<T>(hi)));
    }

    // Each binary primitive takes two arrays of the same shape, or an array and a scalar (either side).
    template <class A, class Bv> static auto add(const A& a, const Bv& b) { return binary(a, b, [](const auto& u, const auto& v) { return u + v; }); }
    template <class A, class Bv> static auto sub(const A& a, const Bv& b) { return binary(a, b, [](const auto& u, const auto& v) { return u - v; }); }
    template <class A, class Bv> static auto mul(const A& a, const Bv& b) { return binary(a, b, [](const auto& u, const auto& v) { return u * v; }); }
    template <class A, class Bv> static auto div(const A& a, const Bv& b) { return binary(a, b, [](const auto& u, const auto& v) { return u / v; }); }
    template <class A, class Bv> static auto maximum(const A& a, const Bv& b) { return binary(a, b, [](const auto& u, const auto& v) { return xt::maximum(u, v); }); }
    template <class A, class Bv> static auto minimum(const A& a, const Bv& b) { return binary(a, b, [](const auto& u, const auto& v) { return xt::minimum(u, v); }); }

    template <class X>
    static auto greater(const X& x, double s)
    {
        using T = scalar_type<X>;
        return map(x, [c = static_cast<T>(s)](T v) { return v > c ? T(1) : T(0); });
    }

    template <class X>
    static auto equal(const X& x, double s)
    {
        using T = scalar_type<X>;
        return map(x, [c = static_cast<T>(s)](T v) { return v == c ? T(1) : T(0); });
    }

    template <class M, class A, class Bv>
    static auto where(const M& mask, const A& a, const Bv& b)
    {
        check_same(mask, a, "where");
        check_same(mask, b, "where");
        return eval(xt::where(xt::not_equal(mask, scalar_type<M>(0)), a, b));
    }

    // --- reductions (accumulated in double) ---------------------------------------------------

    template <class X>
    static auto sum(const X& x)
    {
        return scalar_array<X>(xt::sum(xt::cast<double>(x), xt::evaluation_strategy::immediate)());
    }
    template <class X>
    static auto mean(const X& x)
    {
        return scalar_array<X>(xt::sum(xt::cast<double>(x), xt::evaluation_strategy::immediate)() /
                               static_cast<double>(x.size()));
    }
    template <class X>
    static auto max(const X& x)
    {
        nonempty(x, "max");
        return scalar_array<X>(xt::amax(x, xt::evaluation_strategy::immediate)());
    }
    template <class X>
    static auto min(const X& x)
    {
        nonempty(x, "min");
        return scalar_array<X>(xt::amin(x, xt::evaluation_strategy::immediate)());
    }

    template <class X>
    static auto sum(const X& x, int axis)
    {
        const std::size_t a = checked_axis(x, axis);
        return eval(xt::cast<scalar_type<X>>(xt::sum(xt::cast<double>(x), {a}, xt::evaluation_strategy::immediate)));
    }
    template <class X>
    static auto mean(const X& x, int axis)
    {
        const std::size_t a = checked_axis(x, axis);
        return eval(xt::cast<scalar_type<X>>(xt::mean(xt::cast<double>(x), {a}, xt::evaluation_strategy::immediate)));
    }
    template <class X>
    static auto max(const X& x, int axis)
    {
        const std::size_t a = checked_axis(x, axis);
        nonempty(x, "max");
        return eval(xt::amax(x, {a}, xt::evaluation_strategy::immediate));
    }
    template <class X>
    static auto min(const X& x, int axis)
    {
        const std::size_t a = checked_axis(x, axis);
        nonempty(x, "min");
        return eval(xt::amin(x, {a}, xt::evaluation_strategy::immediate));
    }

    // --- shape manipulation -------------------------------------------------------------------

    template <class X, class Like>
    static auto expand(const X& x, int axis, const Like& like)
    {
        const int a = detail::check_expand(shape(x), axis, shape(like));
        return eval(xt::broadcast(xt::expand_dims(x, static_cast<std::size_t>(a)), like.shape()));
    }

    template <class X>
    static auto stack(const std::vector<X>& parts, int axis)
    {
        using T = scalar_type<X>;
        if (parts.empty())
            throw shape_error("stack: no arrays to stack");
        const auto s0 = shape(parts.front());
        std::vector<array<T>> owned;
        owned.reserve(parts.size());
        std::vector<const T*> ptrs;
        for (const auto& p : parts) {
            if (shape(p) != s0)
                throw shape_error("stack: arrays have shapes " + to_string(s0) + " and " + to_string(shape(p)));
            owned.push_back(eval(p));
            ptrs.push_back(owned.back().data());
        }
        shape_t out_shape = s0;
        const int a = detail::normalize_axis(axis, s0.size() + 1);
        out_shape.insert(out_shape.begin() + a, static_cast<std::int64_t>(parts.size()));
        array<T> out = array<T>::from_shape(std::vector<std::size_t>(out_shape.begin(), out_shape.end()));
        detail::stack_into(ptrs, out.data(), detail::axis_split(out_shape, a));
        return out;
    }

    /// Repeats `x` over the trailing axes of `like` (x's shape is a prefix of like's shape).
    template <class X, class Like>
    static auto expand_trailing(const X& x, const Like& like)
    {
        const auto ls = shape(like);
        const auto xs = shape(x);
        detail::check_trailing(xs, ls);
        std::vector<std::size_t> reshaped(ls.size(), 1);
        std::copy(xs.begin(), xs.end(), reshaped.begin());
        auto e = eval(x);
        e.reshape(reshaped);
        return eval(xt::broadcast(e, like.shape()));
    }

    /// The slice `index` along `axis` (rank − 1), copied.
    template <class X>
    static auto select(const X& x, int axis, std::int64_t index)
    {
        const auto s = shape(x);
        const int a = detail::normalize_axis(axis, s.size());
        if (index < 0 || index >= s[a])
            throw shape_error("select: index " + std::to_string(index) + " is out of range for axis " +
                              std::to_string(a) + " of shape " + to_string(s));
        const auto in = eval(x);
        const detail::axis_split sp(s, a);
        shape_t out_shape = s;
        out_shape.erase(out_shape.begin() + a);
        array<scalar_type<X>> out = array<scalar_type<X>>::from_shape(std::vector<std::size_t>(out_shape.begin(), out_shape.end()));
        for (std::int64_t o = 0; o < sp.outer; ++o)
            std::copy_n(in.data() + (o * sp.n + index) * sp.inner, sp.inner, out.data() + o * sp.inner);
        return out;
    }

    template <class X>
    static auto one_hot_argmin(const X& x, int axis)
    {
        const auto s = shape(x);
        const auto in = eval(x);
        auto out = in;
        detail::one_hot_argmin(in.data(), out.data(), detail::axis_split(s, detail::normalize_axis(axis, s.size())));
        return out;
    }

private:
    template <class A, class Bv, class Op>
    static auto binary(const A& a, const Bv& b, Op op)
    {
        if constexpr (std::is_arithmetic_v<A>) {
            return eval(op(static_cast<scalar_type<Bv>>(a), b));
        } else if constexpr (std::is_arithmetic_v<Bv>) {
            return eval(op(a, static_cast<scalar_type<A>>(b)));
        } else {
            static_assert(std::is_same_v<scalar_type<A>, scalar_type<Bv>>, "vita: operands must have the same element type");
            check_same(a, b, "element-wise operation");
            return eval(op(a, b));
        }
    }

    template <class X>
    static array<scalar_type<X>> scalar_array(double v)
    {
        array<scalar_type<X>> out = array<scalar_type<X>>::from_shape(std::vector<std::size_t>{});
        out() = static_cast<scalar_type<X>>(v);
        return out;
    }

    template <class X>
    static void nonempty(const X& x, const char* what)
    {
        detail::check_nonempty(static_cast<std::int64_t>(x.size()), what);
    }

    template <class X>
    static std::size_t checked_axis(const X& x, int axis)
    {
        return static_cast<std::size_t>(detail::normalize_axis(axis, x.dimension()));
    }

    template <class A, class Bv>
    static void check_same(const A& a, const Bv& b, const char* what)
    {
        detail::check_operands(shape(a), shape(b), what);
    }
};

}  // namespace vita::backend

namespace vita {

template <class E>
struct backend_for<E, std::enable_if_t<xt::is_xexpression<E>::value>>
{
    using type = backend::xtensor;
};

}  // namespace vita
