#pragma once
/// @file
/// The Eigen backend: values are row-major `Eigen::Tensor<T, N, Eigen::RowMajor>` (owning, the
/// results of every primitive) and `Eigen::TensorMap` of them (zero-copy views of the caller's
/// buffers, see `view`). `T` is float or double. Every primitive returns an evaluated tensor; no
/// primitive returns an expression that refers to its arguments.
///
/// Reductions accumulate in double whatever `T` is (see docs/backends.md).
///
/// @code
/// float buf[6] = {...};
/// auto x = vita::backend::eigen::view(buf, std::array<Eigen::Index, 2>{2, 3});  // TensorMap, no copy
/// auto p = vita::backend::eigen::sigmoid(x);                                     // Eigen::Tensor<float, 2, RowMajor>
/// @endcode

#include <unsupported/Eigen/CXX11/Tensor>

#include <algorithm>
#include <array>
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

template <class T>
struct is_eigen_tensor : std::false_type
{
};
template <class S, int N, class I>
struct is_eigen_tensor<Eigen::Tensor<S, N, Eigen::RowMajor, I>> : std::true_type
{
};
template <class S, int N, class I, int Options, template <class> class MakePointer>
struct is_eigen_tensor<Eigen::TensorMap<Eigen::Tensor<S, N, Eigen::RowMajor, I>, Options, MakePointer>>
    : std::true_type
{
};

template <class X>
using eigen_scalar_t = std::remove_const_t<typename Eigen::internal::traits<X>::Scalar>;
template <class X>
inline constexpr int eigen_rank_v = Eigen::internal::traits<X>::NumDimensions;

}  // namespace detail

/// Primitives over row-major Eigen tensors (see docs/backends.md for the contract).
struct eigen
{
    /// Checked by tests/backend/test_contract.cpp for every value type it serves: deduction skips
    /// the contract check (<vita/backend/contract.hpp>).
    static constexpr bool verified_contract = true;

    /// Values are contiguous row-major host memory (`data()`): `lazy<eigen>` defers its
    /// element-wise chains and evaluates them in one vectorised pass (<vita/backend/lazy.hpp>).
    static constexpr bool host_contiguous = true;
    template <class X>
    static constexpr bool is_host_contiguous = true;

    template <class X>
    using scalar_type = detail::eigen_scalar_t<X>;

    /// The owning result type of rank N.
    template <class T, int N>
    using tensor = Eigen::Tensor<T, N, Eigen::RowMajor>;

    // --- introspection and conversion ---------------------------------------------------------

    template <class X>
    static shape_t shape(const X& x)
    {
        shape_t s(detail::eigen_rank_v<X>);
        for (int i = 0; i < detail::eigen_rank_v<X>; ++i)
            s[i] = x.dimension(i);
        return s;
    }

    /// A zero-copy view of `n` row-major values at `data`.
    template <class T, std::size_t N>
    static auto view(T* data, const std::array<Eigen::Index, N>& dims)
    {
        return Eigen::TensorMap<Eigen::Tensor<T, static_cast<int>(N), Eigen::RowMajor>>(data, dims);
    }

    template <class X>
    static auto eval(const X& x)
    {
        return tensor<scalar_type<X>, detail::eigen_rank_v<X>>(x);
    }

    /// A contiguous row-major host copy of `x`, converted to `T`.
    template <class T, class X>
    static std::vector<T> to_host(const X& x)
    {
        return std::vector<T>(x.data(), x.data() + x.size());
    }

    /// A tensor of `shape` holding `values`; `like` fixes the rank and element type.
    template <class X, class T>
    static auto from_host(const std::vector<T>& values, const shape_t& shape, const X&)
    {
        constexpr int N = detail::eigen_rank_v<X>;
        detail::check_fill(values.size(), shape);
        if (static_cast<int>(shape.size()) != N)
            throw shape_error("from_host: shape " + to_string(shape) + " is not of rank " + std::to_string(N));
        std::array<Eigen::Index, N> dims{};
        for (int i = 0; i < N; ++i)
            dims[i] = shape[i];
        tensor<scalar_type<X>, N> out(dims);
        std::transform(values.begin(), values.end(), out.data(), [](T v) { return static_cast<scalar_type<X>>(v); });
        return out;
    }

    /// An uninitialised tensor of `shape` (of rank N).
    template <class T, int N>
    static auto empty(const shape_t& shape)
    {
        std::array<Eigen::Index, static_cast<std::size_t>(N)> dims{};
        for (int i = 0; i < N; ++i)
            dims[static_cast<std::size_t>(i)] = shape[static_cast<std::size_t>(i)];
        return tensor<T, N>(dims);
    }

    template <class X>
    static auto full_like(const X& x, double value)
    {
        auto out = eval(x);
        out.setConstant(static_cast<scalar_type<X>>(value));
        return out;
    }

    template <class X>
    static double item(const X& x)
    {
        detail::check_single(shape(x));
        return static_cast<double>(x.data()[0]);
    }

    template <class X>
    static bool all_finite(const X& x)
    {
        return detail::all_finite(x.data(), static_cast<std::size_t>(x.size()));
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
        return tensor<scalar_type<X>, detail::eigen_rank_v<X>>(x.unaryExpr(f));
    }

    template <class X> static auto neg(const X& x) { return eval(-x); }
    template <class X> static auto exp(const X& x) { return eval(x.exp()); }
    template <class X> static auto log(const X& x) { return eval(x.log()); }
    template <class X> static auto log1p(const X& x) { return eval(x.log1p()); }
    template <class X> static auto abs(const X& x) { return eval(x.abs()); }
    template <class X> static auto sqrt(const X& x) { return eval(x.sqrt()); }
    template <class X> static auto square(const X& x) { return eval(x.square()); }
    /// σ(x) = e^{min(x,0)} / (1 + e^{−|x|}): no overflow, full relative accuracy in both tails, and
    /// vectorised (Eigen's own logistic op clamps its float argument and loses the far tail).
    template <class X>
    static auto sigmoid(const X& x)
    {
        using T = scalar_type<X>;
        return eval(x.cwiseMin(T(0)).exp() / ((-x.abs()).exp() + T(1)));
    }
    /// log σ(x) = min(x, 0) − log1p(e^{−|x|}), vectorised.
    template <class X>
    static auto log_sigmoid(const X& x)
    {
        using T = scalar_type<X>;
        return eval(x.cwiseMin(T(0)) - (-x.abs()).exp().log1p());
    }
    template <class X> static auto sign(const X& x) { return map(x, scalar_math::sign<scalar_type<X>>); }

    template <class X>
    static auto pow(const X& x, double p)
    {
        const auto e = static_cast<scalar_type<X>>(p);
        return eval(x.pow(e));
    }

    template <class X>
    static auto clamp(const X& x, double lo, double hi)
    {
        using T = scalar_type<X>;
        const T l = static_cast<T>(lo), h = static_cast<T>(hi);
        return eval(x.cwiseMax(l).cwiseMin(h));
    }

    template <class A, class Bv, std::enable_if_t<!std::is_arithmetic_v<Bv> && !std::is_arithmetic_v<A>, int> = 0>
    static auto add(const A& a, const Bv& b) { check_same(a, b, "add"); return eval(a + b); }
    template <class A, class Bv, std::enable_if_t<!std::is_arithmetic_v<Bv> && !std::is_arithmetic_v<A>, int> = 0>
    static auto sub(const A& a, const Bv& b) { check_same(a, b, "sub"); return eval(a - b); }
    template <class A, class Bv, std::enable_if_t<!std::is_arithmetic_v<Bv> && !std::is_arithmetic_v<A>, int> = 0>
    static auto mul(const A& a, const Bv& b) { check_same(a, b, "mul"); return eval(a * b); }
    template <class A, class Bv, std::enable_if_t<!std::is_arithmetic_v<Bv> && !std::is_arithmetic_v<A>, int> = 0>
    static auto div(const A& a, const Bv& b) { check_same(a, b, "div"); return eval(a / b); }
    template <class A, class Bv, std::enable_if_t<!std::is_arithmetic_v<Bv> && !std::is_arithmetic_v<A>, int> = 0>
    static auto maximum(const A& a, const Bv& b) { check_same(a, b, "maximum"); return eval(a.cwiseMax(b)); }
    template <class A, class Bv, std::enable_if_t<!std::is_arithmetic_v<Bv> && !std::is_arithmetic_v<A>, int> = 0>
    static auto minimum(const A& a, const Bv& b) { check_same(a, b, "minimum"); return eval(a.cwiseMin(b)); }

    template <class X> static auto add(const X& x, double s) { return eval(x + cast<X>(s)); }
    template <class X> static auto add(double s, const X& x) { return add(x, s); }
    template <class X> static auto sub(const X& x, double s) { return eval(x - cast<X>(s)); }
    template <class X> static auto sub(double s, const X& x) { return eval(x.constant(cast<X>(s)) - x); }
    template <class X> static auto mul(const X& x, double s) { return eval(x * cast<X>(s)); }
    template <class X> static auto mul(double s, const X& x) { return mul(x, s); }
    template <class X> static auto div(const X& x, double s) { return eval(x / cast<X>(s)); }
    template <class X> static auto div(double s, const X& x) { return eval(x.constant(cast<X>(s)) / x); }
    template <class X> static auto maximum(const X& x, double s) { return eval(x.cwiseMax(cast<X>(s))); }
    template <class X> static auto minimum(const X& x, double s) { return eval(x.cwiseMin(cast<X>(s))); }

    /// 1 where x > s, else 0 (same element type).
    template <class X>
    static auto greater(const X& x, double s)
    {
        return map(x, [c = cast<X>(s)](auto v) { return v > c ? scalar_type<X>(1) : scalar_type<X>(0); });
    }

    /// 1 where x == s, else 0.
    template <class X>
    static auto equal(const X& x, double s)
    {
        return map(x, [c = cast<X>(s)](auto v) { return v == c ? scalar_type<X>(1) : scalar_type<X>(0); });
    }

    /// a where mask is nonzero, else b (a true select: NaN in the unselected operand stays out).
    template <class M, class A, class Bv>
    static auto where(const M& mask, const A& a, const Bv& b)
    {
        check_same(mask, a, "where");
        check_same(mask, b, "where");
        auto out = eval(a);
        const auto* m = mask.data();
        const auto* pb = b.data();
        auto* o = out.data();
        for (Eigen::Index i = 0; i < out.size(); ++i)
            if (m[i] == 0)
                o[i] = pb[i];
        return out;
    }

    // --- reductions (accumulated in double) ---------------------------------------------------

    template <class X>
    static auto sum(const X& x)
    {
        tensor<scalar_type<X>, 0> out;
        out() = static_cast<scalar_type<X>>(accumulate(x));
        return out;
    }
    template <class X>
    static auto mean(const X& x)
    {
        tensor<scalar_type<X>, 0> out;
        out() = static_cast<scalar_type<X>>(accumulate(x) / static_cast<double>(x.size()));
        return out;
    }
    template <class X>
    static auto max(const X& x)
    {
        nonempty(x, "max");
        tensor<scalar_type<X>, 0> out;
        out() = *std::max_element(x.data(), x.data() + x.size());
        return out;
    }
    template <class X>
    static auto min(const X& x)
    {
        nonempty(x, "min");
        tensor<scalar_type<X>, 0> out;
        out() = *std::min_element(x.data(), x.data() + x.size());
        return out;
    }

    template <class X> static auto sum(const X& x, int axis) { return reduce_axis(x, axis, reduction::sum); }
    template <class X> static auto mean(const X& x, int axis) { return reduce_axis(x, axis, reduction::mean); }
    template <class X> static auto max(const X& x, int axis) { return reduce_axis(x, axis, reduction::max); }
    template <class X> static auto min(const X& x, int axis) { return reduce_axis(x, axis, reduction::min); }

    // --- shape manipulation -------------------------------------------------------------------

    /// Inserts `axis` into `x` and repeats it to the shape of `like` (x's shape is like's without axis).
    template <class X, class Like>
    static auto expand(const X& x, int axis, const Like& like)
    {
        constexpr int N = detail::eigen_rank_v<Like>;
        static_assert(detail::eigen_rank_v<X> + 1 == N, "vita: expand needs x of rank one less than like");
        const auto ls = shape(like);
        const int a = detail::check_expand(shape(x), axis, ls);
        std::array<Eigen::Index, N> reshaped{}, bcast{};
        for (int i = 0, j = 0; i < N; ++i) {
            reshaped[i] = i == a ? 1 : x.dimension(j++);
            bcast[i] = i == a ? ls[a] : 1;
        }
        return tensor<scalar_type<X>, N>(x.reshape(reshaped).broadcast(bcast));
    }

    /// Stacks equally shaped tensors along a new axis.
    template <class X>
    static auto stack(const std::vector<X>& parts, int axis)
    {
        constexpr int N = detail::eigen_rank_v<X>;
        if (parts.empty())
            throw shape_error("stack: no tensors to stack");
        const auto s0 = shape(parts.front());
        std::vector<const scalar_type<X>*> ptrs;
        for (const auto& p : parts) {
            if (shape(p) != s0)
                throw shape_error("stack: tensors have shapes " + to_string(s0) + " and " + to_string(shape(p)));
            ptrs.push_back(p.data());
        }
        shape_t out_shape = s0;
        const int a = detail::normalize_axis(axis, s0.size() + 1);
        out_shape.insert(out_shape.begin() + a, static_cast<std::int64_t>(parts.size()));
        std::array<Eigen::Index, N + 1> dims{};
        for (int i = 0; i <= N; ++i)
            dims[i] = out_shape[i];
        tensor<scalar_type<X>, N + 1> out(dims);
        detail::stack_into(ptrs, out.data(), detail::axis_split(out_shape, a));
        return out;
    }

    /// Repeats `x` over the trailing axes of `like` (x's shape is a prefix of like's shape):
    /// broadcasts a per-image value (B, K) over its pixels (B, K, H, W).
    template <class X, class Like>
    static auto expand_trailing(const X& x, const Like& like)
    {
        constexpr int N = detail::eigen_rank_v<Like>;
        constexpr int M = detail::eigen_rank_v<X>;
        static_assert(M <= N, "vita: expand_trailing needs x of rank at most that of like");
        const auto ls = shape(like);
        detail::check_trailing(shape(x), ls);
        std::array<Eigen::Index, N> reshaped{}, bcast{};
        for (int i = 0; i < N; ++i) {
            reshaped[i] = i < M ? ls[i] : 1;
            bcast[i] = i < M ? 1 : ls[i];
        }
        return tensor<scalar_type<X>, N>(x.reshape(reshaped).broadcast(bcast));
    }

    /// The slice `index` along `axis` (rank − 1), copied.
    template <class X>
    static auto select(const X& x, int axis, std::int64_t index)
    {
        constexpr int N = detail::eigen_rank_v<X>;
        static_assert(N >= 1, "vita: cannot select from a rank-0 tensor");
        const auto s = shape(x);
        const int a = detail::normalize_axis(axis, s.size());
        if (index < 0 || index >= s[a])
            throw shape_error("select: index " + std::to_string(index) + " is out of range for axis " +
                              std::to_string(a) + " of shape " + to_string(s));
        const detail::axis_split sp(s, a);
        std::array<Eigen::Index, N - 1> dims{};
        for (int i = 0, j = 0; i < N; ++i)
            if (i != a)
                dims[j++] = s[i];
        tensor<scalar_type<X>, N - 1> out(dims);
        for (std::int64_t o = 0; o < sp.outer; ++o)
            std::copy_n(x.data() + (o * sp.n + index) * sp.inner, sp.inner, out.data() + o * sp.inner);
        return out;
    }

    /// 1 at the first minimum along `axis`, 0 elsewhere (the winner of winner-takes-all).
    template <class X>
    static auto one_hot_argmin(const X& x, int axis)
    {
        const auto s = shape(x);
        auto out = eval(x);
        detail::one_hot_argmin(x.data(), out.data(), detail::axis_split(s, detail::normalize_axis(axis, s.size())));
        return out;
    }

private:
    enum class reduction { sum, mean, max, min };

    template <class X>
    static scalar_type<X> cast(double s)
    {
        return static_cast<scalar_type<X>>(s);
    }

    template <class X>
    static void nonempty(const X& x, const char* what)
    {
        detail::check_nonempty(x.size(), what);
    }

    template <class A, class Bv>
    static void check_same(const A& a, const Bv& b, const char* what)
    {
        static_assert(std::is_same_v<scalar_type<A>, scalar_type<Bv>>, "vita: operands must have the same element type");
        detail::check_operands(shape(a), shape(b), what);
    }

    template <class X>
    static double accumulate(const X& x)
    {
        double s = 0;
        for (Eigen::Index i = 0; i < x.size(); ++i)
            s += static_cast<double>(x.data()[i]);
        return s;
    }

    template <class X>
    static auto reduce_axis(const X& x, int axis, reduction r)
    {
        constexpr int N = detail::eigen_rank_v<X>;
        static_assert(N >= 1, "vita: cannot reduce a rank-0 tensor along an axis");
        using T = scalar_type<X>;
        const auto s = shape(x);
        const int a = detail::check_reduction_axis(s, axis, r == reduction::max || r == reduction::min);
        const detail::axis_split sp(s, a);
        std::array<Eigen::Index, N - 1> dims{};
        for (int i = 0, j = 0; i < N; ++i)
            if (i != a)
                dims[j++] = s[i];
        tensor<T, N - 1> out(dims);
        const T* in = x.data();
        T* o = out.data();
        std::vector<double> acc(static_cast<std::size_t>(sp.inner));
        for (std::int64_t outer = 0; outer < sp.outer; ++outer) {
            const T* block = in + outer * sp.n * sp.inner;
            T* dst = o + outer * sp.inner;
            if (r == reduction::sum || r == reduction::mean) {
                std::fill(acc.begin(), acc.end(), 0.0);
                for (std::int64_t k = 0; k < sp.n; ++k)
                    for (std::int64_t i = 0; i < sp.inner; ++i)
                        acc[i] += static_cast<double>(block[k * sp.inner + i]);
                const double scale = r == reduction::mean ? 1.0 / static_cast<double>(sp.n) : 1.0;
                for (std::int64_t i = 0; i < sp.inner; ++i)
                    dst[i] = static_cast<T>(acc[i] * scale);
            } else {
                std::copy(block, block + sp.inner, dst);
                for (std::int64_t k = 1; k < sp.n; ++k)
                    for (std::int64_t i = 0; i < sp.inner; ++i) {
                        const T v = block[k * sp.inner + i];
                        dst[i] = r == reduction::max ? std::max(dst[i], v) : std::min(dst[i], v);
                    }
            }
        }
        return out;
    }
};

}  // namespace vita::backend

namespace vita {

template <class X>
struct backend_for<X, std::enable_if_t<backend::detail::is_eigen_tensor<X>::value>>
{
    using type = backend::eigen;
};

}  // namespace vita

namespace vita {

template <class X>
struct static_rank<X, std::enable_if_t<backend::detail::is_eigen_tensor<X>::value>>
    : std::integral_constant<int, backend::detail::eigen_rank_v<X>>
{
};

}  // namespace vita
