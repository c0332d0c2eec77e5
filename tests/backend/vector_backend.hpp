#pragma once
// A fourth backend, written in the test suite to prove the contract of docs/backends.md: values are
// a shape and a row-major std::vector, and nothing outside this file knows it exists. Every
// algorithm of the library runs on it unchanged, because the typed tests (support/backends.hpp)
// include it in vita::test::all_makers. It is also the worked example of docs/backends.md.
//
// The backend is deliberately plain: one loop per primitive, reductions accumulated in double like
// the library's host backends, and its argument errors worded by <vita/backend/primitive_checks.hpp>
// like every other backend's.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <vita/backend/backend.hpp>
#include <vita/backend/primitive_checks.hpp>
#include <vita/backend/scalar_math.hpp>
#include <vita/core/error.hpp>
#include <vita/core/shape.hpp>

namespace vita::test {

/// An owning row-major array: the value type of the vector backend.
template <class T>
struct vec_tensor
{
    using value_type = T;
    shape_t shape;
    std::vector<T> data;
};

/// The primitives over vec_tensor<T> (T float or double).
struct vector_backend
{
    template <class X>
    using scalar_type = typename X::value_type;

    // --- introspection and conversion ---------------------------------------------------------

    template <class T> static shape_t shape(const vec_tensor<T>& x) { return x.shape; }
    template <class T> static vec_tensor<T> eval(const vec_tensor<T>& x) { return x; }
    template <class T> static vec_tensor<T> stop_gradient(const vec_tensor<T>& x) { return x; }

    template <class U, class T>
    static std::vector<U> to_host(const vec_tensor<T>& x)
    {
        return std::vector<U>(x.data.begin(), x.data.end());
    }

    template <class T, class U>
    static vec_tensor<T> from_host(const std::vector<U>& values, const shape_t& s, const vec_tensor<T>&)
    {
        backend::detail::check_fill(values.size(), s);
        return {s, std::vector<T>(values.begin(), values.end())};
    }

    template <class T>
    static vec_tensor<T> full_like(const vec_tensor<T>& x, double v)
    {
        return {x.shape, std::vector<T>(x.data.size(), static_cast<T>(v))};
    }

    template <class T>
    static double item(const vec_tensor<T>& x)
    {
        backend::detail::check_single(x.shape);
        return static_cast<double>(x.data[0]);
    }

    template <class T>
    static bool all_finite(const vec_tensor<T>& x)
    {
        return backend::detail::all_finite(x.data.data(), x.data.size());
    }

    // --- element-wise -------------------------------------------------------------------------

    template <class T, class F>
    static vec_tensor<T> map(const vec_tensor<T>& x, F f)
    {
        vec_tensor<T> out{x.shape, std::vector<T>(x.data.size())};
        std::transform(x.data.begin(), x.data.end(), out.data.begin(), f);
        return out;
    }

    template <class T> static vec_tensor<T> neg(const vec_tensor<T>& x) { return map(x, [](T v) { return -v; }); }
    template <class T> static vec_tensor<T> exp(const vec_tensor<T>& x) { return map(x, [](T v) { return std::exp(v); }); }
    template <class T> static vec_tensor<T> log(const vec_tensor<T>& x) { return map(x, [](T v) { return std::log(v); }); }
    template <class T> static vec_tensor<T> log1p(const vec_tensor<T>& x) { return map(x, [](T v) { return std::log1p(v); }); }
    template <class T> static vec_tensor<T> abs(const vec_tensor<T>& x) { return map(x, [](T v) { return std::abs(v); }); }
    template <class T> static vec_tensor<T> sqrt(const vec_tensor<T>& x) { return map(x, [](T v) { return std::sqrt(v); }); }
    template <class T> static vec_tensor<T> square(const vec_tensor<T>& x) { return map(x, [](T v) { return v * v; }); }
    template <class T> static vec_tensor<T> sigmoid(const vec_tensor<T>& x) { return map(x, backend::scalar_math::sigmoid<T>); }
    template <class T> static vec_tensor<T> log_sigmoid(const vec_tensor<T>& x) { return map(x, backend::scalar_math::log_sigmoid<T>); }
    template <class T> static vec_tensor<T> sign(const vec_tensor<T>& x) { return map(x, backend::scalar_math::sign<T>); }

    template <class T>
    static vec_tensor<T> pow(const vec_tensor<T>& x, double p)
    {
        return map(x, [e = static_cast<T>(p)](T v) { return std::pow(v, e); });
    }

    template <class T>
    static vec_tensor<T> clamp(const vec_tensor<T>& x, double lo, double hi)
    {
        return map(x, [l = static_cast<T>(lo), h = static_cast<T>(hi)](T v) { return std::min(std::max(v, l), h); });
    }

    // Binary primitives: two arrays of one shape, or an array and a double on either side.
    template <class A, class Bv> static auto add(const A& a, const Bv& b) { return binary(a, b, [](auto u, auto v) { return u + v; }); }
    template <class A, class Bv> static auto sub(const A& a, const Bv& b) { return binary(a, b, [](auto u, auto v) { return u - v; }); }
    template <class A, class Bv> static auto mul(const A& a, const Bv& b) { return binary(a, b, [](auto u, auto v) { return u * v; }); }
    template <class A, class Bv> static auto div(const A& a, const Bv& b) { return binary(a, b, [](auto u, auto v) { return u / v; }); }
    template <class A, class Bv> static auto maximum(const A& a, const Bv& b) { return binary(a, b, [](auto u, auto v) { return std::max(u, v); }); }
    template <class A, class Bv> static auto minimum(const A& a, const Bv& b) { return binary(a, b, [](auto u, auto v) { return std::min(u, v); }); }

    template <class T>
    static vec_tensor<T> greater(const vec_tensor<T>& x, double s)
    {
        return map(x, [c = static_cast<T>(s)](T v) { return v > c ? T(1) : T(0); });
    }

    template <class T>
    static vec_tensor<T> equal(const vec_tensor<T>& x, double s)
    {
        return map(x, [c = static_cast<T>(s)](T v) { return v == c ? T(1) : T(0); });
    }

    template <class T>
    static vec_tensor<T> where(const vec_tensor<T>& mask, const vec_tensor<T>& a, const vec_tensor<T>& b)
    {
        same(mask, a, "where");
        same(mask, b, "where");
        vec_tensor<T> out = a;
        for (std::size_t i = 0; i < out.data.size(); ++i)
            if (mask.data[i] == T(0))
                out.data[i] = b.data[i];
        return out;
    }

    // --- reductions (accumulated in double) ---------------------------------------------------

    template <class T> static vec_tensor<T> sum(const vec_tensor<T>& x) { return reduce_all(x, total(x)); }
    template <class T> static vec_tensor<T> mean(const vec_tensor<T>& x) { return reduce_all(x, total(x) / static_cast<double>(x.data.size())); }
    template <class T> static vec_tensor<T> max(const vec_tensor<T>& x) { nonempty(x, "max"); return reduce_all(x, *std::max_element(x.data.begin(), x.data.end())); }
    template <class T> static vec_tensor<T> min(const vec_tensor<T>& x) { nonempty(x, "min"); return reduce_all(x, *std::min_element(x.data.begin(), x.data.end())); }

    template <class T> static vec_tensor<T> sum(const vec_tensor<T>& x, int axis) { return reduce_axis(x, axis, [](const std::vector<double>& v) { return sum_of(v); }); }
    template <class T> static vec_tensor<T> mean(const vec_tensor<T>& x, int axis) { return reduce_axis(x, axis, [](const std::vector<double>& v) { return sum_of(v) / static_cast<double>(v.size()); }); }
    template <class T> static vec_tensor<T> max(const vec_tensor<T>& x, int axis) { nonempty(x, "max"); return reduce_axis(x, axis, [](const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }); }
    template <class T> static vec_tensor<T> min(const vec_tensor<T>& x, int axis) { nonempty(x, "min"); return reduce_axis(x, axis, [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }); }

    // --- shape manipulation -------------------------------------------------------------------

    /// Inserts `axis` into x and repeats x along it to the shape of `like`.
    template <class T, class Like>
    static vec_tensor<T> expand(const vec_tensor<T>& x, int axis, const Like& like)
    {
        const shape_t ls = like.shape;
        const int a = backend::detail::check_expand(x.shape, axis, ls);
        const auto [outer, n, inner] = split(ls, a);
        vec_tensor<T> out{ls, std::vector<T>(static_cast<std::size_t>(numel(ls)))};
        for (std::int64_t o = 0; o < outer; ++o)
            for (std::int64_t k = 0; k < n; ++k)
                std::copy_n(x.data.begin() + o * inner, inner, out.data.begin() + (o * n + k) * inner);
        return out;
    }

    /// Repeats x over the trailing axes of `like` (x's shape is a prefix of like's shape).
    template <class T, class Like>
    static vec_tensor<T> expand_trailing(const vec_tensor<T>& x, const Like& like)
    {
        const shape_t& ls = like.shape;
        backend::detail::check_trailing(x.shape, ls);
        const auto repeat = static_cast<std::size_t>(numel(ls) / std::max<std::int64_t>(numel(x.shape), 1));
        vec_tensor<T> out{ls, std::vector<T>(static_cast<std::size_t>(numel(ls)))};
        for (std::size_t i = 0; i < out.data.size(); ++i)
            out.data[i] = x.data[i / repeat];
        return out;
    }

    /// The slice `index` along `axis` (rank − 1), copied.
    template <class T>
    static vec_tensor<T> select(const vec_tensor<T>& x, int axis, std::int64_t index)
    {
        const int a = normalize(axis, x.shape.size());
        if (index < 0 || index >= x.shape[a])
            throw shape_error("select: index " + std::to_string(index) + " is out of range for axis " +
                              std::to_string(a) + " of shape " + to_string(x.shape));
        const auto [outer, n, inner] = split(x.shape, a);
        shape_t s = x.shape;
        s.erase(s.begin() + a);
        vec_tensor<T> out{s, std::vector<T>(static_cast<std::size_t>(outer * inner))};
        for (std::int64_t o = 0; o < outer; ++o)
            std::copy_n(x.data.begin() + (o * n + index) * inner, inner, out.data.begin() + o * inner);
        return out;
    }

    /// Stacks equally shaped arrays along a new axis.
    template <class T>
    static vec_tensor<T> stack(const std::vector<vec_tensor<T>>& parts, int axis)
    {
        if (parts.empty())
            throw shape_error("stack: no arrays to stack");
        shape_t s = parts.front().shape;
        for (const auto& p : parts)
            if (p.shape != s)
                throw shape_error("stack: arrays have shapes " + to_string(s) + " and " + to_string(p.shape));
        const int a = normalize(axis, s.size() + 1);
        s.insert(s.begin() + a, static_cast<std::int64_t>(parts.size()));
        const auto [outer, n, inner] = split(s, a);
        vec_tensor<T> out{s, std::vector<T>(static_cast<std::size_t>(numel(s)))};
        for (std::int64_t k = 0; k < n; ++k)
            for (std::int64_t o = 0; o < outer; ++o)
                std::copy_n(parts[k].data.begin() + o * inner, inner, out.data.begin() + (o * n + k) * inner);
        return out;
    }

    /// 1 at the first minimum along `axis`, 0 elsewhere.
    template <class T>
    static vec_tensor<T> one_hot_argmin(const vec_tensor<T>& x, int axis)
    {
        const auto [outer, n, inner] = split(x.shape, normalize(axis, x.shape.size()));
        vec_tensor<T> out{x.shape, std::vector<T>(x.data.size(), T(0))};
        for (std::int64_t o = 0; o < outer; ++o)
            for (std::int64_t i = 0; i < inner; ++i) {
                auto at = [&](std::int64_t k) { return (o * n + k) * inner + i; };
                std::int64_t best = 0;
                for (std::int64_t k = 1; k < n; ++k)
                    if (x.data[at(k)] < x.data[at(best)])
                        best = k;
                out.data[at(best)] = T(1);
            }
        return out;
    }

private:
    struct extents
    {
        std::int64_t outer, n, inner;
    };

    static int normalize(int axis, std::size_t rank) { return backend::detail::normalize_axis(axis, rank); }

    static extents split(const shape_t& s, int axis)
    {
        extents e{1, s[axis], 1};
        for (int i = 0; i < axis; ++i)
            e.outer *= s[i];
        for (std::size_t i = axis + 1; i < s.size(); ++i)
            e.inner *= s[i];
        return e;
    }

    template <class T>
    static void same(const vec_tensor<T>& a, const vec_tensor<T>& b, const char* what)
    {
        backend::detail::check_operands(a.shape, b.shape, what);
    }

    template <class T>
    static void nonempty(const vec_tensor<T>& x, const char* what)
    {
        backend::detail::check_nonempty(static_cast<std::int64_t>(x.data.size()), what);
    }

    template <class A, class Bv, class Op>
    static auto binary(const A& a, const Bv& b, Op op)
    {
        if constexpr (std::is_arithmetic_v<A>) {
            using T = typename Bv::value_type;
            return map(b, [c = static_cast<T>(a), op](T v) { return static_cast<T>(op(c, v)); });
        } else if constexpr (std::is_arithmetic_v<Bv>) {
            using T = typename A::value_type;
            return map(a, [c = static_cast<T>(b), op](T v) { return static_cast<T>(op(v, c)); });
        } else {
            static_assert(std::is_same_v<A, Bv>, "vita: operands must have the same element type");
            same(a, b, "element-wise operation");
            A out = a;
            for (std::size_t i = 0; i < out.data.size(); ++i)
                out.data[i] = op(a.data[i], b.data[i]);
            return out;
        }
    }

    template <class T>
    static double total(const vec_tensor<T>& x)
    {
        double s = 0;
        for (T v : x.data)
            s += static_cast<double>(v);
        return s;
    }

    static double sum_of(const std::vector<double>& v)
    {
        double s = 0;
        for (double e : v)
            s += e;
        return s;
    }

    template <class T>
    static vec_tensor<T> reduce_all(const vec_tensor<T>&, double v)
    {
        return {shape_t{}, std::vector<T>{static_cast<T>(v)}};
    }

    /// out[o, i] = r({x[o, k, i] for k}) with the values in double.
    template <class T, class R>
    static vec_tensor<T> reduce_axis(const vec_tensor<T>& x, int axis, R r)
    {
        const int a = normalize(axis, x.shape.size());
        const auto [outer, n, inner] = split(x.shape, a);
        shape_t s = x.shape;
        s.erase(s.begin() + a);
        vec_tensor<T> out{s, std::vector<T>(static_cast<std::size_t>(outer * inner))};
        std::vector<double> along(static_cast<std::size_t>(n));
        for (std::int64_t o = 0; o < outer; ++o)
            for (std::int64_t i = 0; i < inner; ++i) {
                for (std::int64_t k = 0; k < n; ++k)
                    along[k] = static_cast<double>(x.data[(o * n + k) * inner + i]);
                out.data[o * inner + i] = static_cast<T>(r(along));
            }
        return out;
    }
};

}  // namespace vita::test

namespace vita {

/// The hook that makes vec_tensor<T> a backend value: one specialisation, no algorithm touched.
template <class T>
struct backend_for<test::vec_tensor<T>>
{
    using type = test::vector_backend;
};

}  // namespace vita
