#pragma once
/// @file
/// Values of N pixels, `lanes<T, N>`, and their backend: the element-wise primitives as plain
/// inline arithmetic on which any element-wise policy written with `B::` primitives runs
/// unchanged. The fused post-processing and the lazy chains (<vita/backend/lazy.hpp>) use
/// `lanes<T, 1>` inside plain loops over pixels, which the compiler vectorises across pixels;
/// for that `exp` and `sigmoid` use a branch-free exponential (Cephes' range reduction and
/// polynomial, about 1 ulp) instead of the library call, which GCC does not vectorise without
/// -ffast-math.
///
/// @code
/// using V = vita::backend::lanes<float, 1>;
/// for (std::size_t i = 0; i < n; ++i)  // vectorised across i (inside vita::isa::run: for the CPU)
///     p[i] = vita::backend::lanes_backend::sigmoid(V{{logit[i]}}).v[0];
/// @endcode

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <type_traits>

#include <vita/backend/backend.hpp>
#include <vita/config.hpp>
#include <vita/core/bits.hpp>
#include <vita/core/exp.hpp>
#include <vita/core/error.hpp>
#include <vita/core/shape.hpp>

namespace vita::backend {

/// N values of type T (float or double), one per pixel.
template <class T, int N>
struct lanes
{
    using value_type = T;
    std::array<T, N> v;
};

/// The element-wise primitives over lanes<T, N> (the element-wise part of docs/backends.md).
struct lanes_backend
{
    /// Checked by tests/backend/test_contract.cpp for every value type it serves: deduction skips
    /// the contract check (<vita/backend/contract.hpp>).
    static constexpr bool verified_contract = true;

    /// Only the element-wise part of the contract (values of a fixed shape).
    static constexpr bool elementwise_only = true;

    template <class X>
    using scalar_type = typename X::value_type;

    template <class T, int N> VITA_INLINE static shape_t shape(const lanes<T, N>&) { return {N}; }
    template <class T, int N> VITA_INLINE static lanes<T, N> eval(const lanes<T, N>& x) { return x; }
    template <class T, int N> VITA_INLINE static lanes<T, N> stop_gradient(const lanes<T, N>& x) { return x; }
    template <class T, int N> VITA_INLINE static lanes<T, N> full_like(const lanes<T, N>&, double v) { return map(lanes<T, N>{}, [v](T) { return static_cast<T>(v); }); }

    template <class T, int N>
    VITA_INLINE static double item(const lanes<T, N>& x)
    {
        if (N != 1)
            throw shape_error("item: expected a single value but got " + std::to_string(N) + " lanes");
        return static_cast<double>(x.v[0]);
    }

    template <class T, int N>
    VITA_INLINE static bool all_finite(const lanes<T, N>& x)
    {
        bool ok = true;
        for (int i = 0; i < N; ++i)
            ok &= vita::detail::is_finite(x.v[i]);
        return ok;
    }

    template <class T, int N, class F>
    VITA_INLINE static lanes<T, N> map(const lanes<T, N>& x, F f)
    {
        lanes<T, N> out;
        for (int i = 0; i < N; ++i)
            out.v[i] = f(x.v[i]);
        return out;
    }

    template <class T, int N> VITA_INLINE static lanes<T, N> neg(const lanes<T, N>& x) { return map(x, [](T a) { return -a; }); }
    template <class T, int N> VITA_INLINE static lanes<T, N> exp(const lanes<T, N>& x) { return map(x, [](T a) { return vita::detail::exp_no_libm(a); }); }
    template <class T, int N> VITA_INLINE static lanes<T, N> log(const lanes<T, N>& x) { return map(x, [](T a) { return std::log(a); }); }
    template <class T, int N> VITA_INLINE static lanes<T, N> log1p(const lanes<T, N>& x) { return map(x, [](T a) { return std::log1p(a); }); }
    template <class T, int N> VITA_INLINE static lanes<T, N> abs(const lanes<T, N>& x) { return map(x, [](T a) { return std::abs(a); }); }
    template <class T, int N> VITA_INLINE static lanes<T, N> sqrt(const lanes<T, N>& x) { return map(x, [](T a) { return std::sqrt(a); }); }
    template <class T, int N> VITA_INLINE static lanes<T, N> square(const lanes<T, N>& x) { return map(x, [](T a) { return a * a; }); }
    template <class T, int N> VITA_INLINE static lanes<T, N> sign(const lanes<T, N>& x) { return map(x, [](T a) { return static_cast<T>((T(0) < a) - (a < T(0))); }); }
    template <class T, int N> VITA_INLINE static lanes<T, N> pow(const lanes<T, N>& x, double p) { return map(x, [e = static_cast<T>(p)](T a) { return std::pow(a, e); }); }

    /// σ(x) = 1 / (1 + e^{−x}) as e^{min(x,0)} / (1 + e^{−|x|}), selected on the sign bit.
    template <class T, int N>
    VITA_INLINE static lanes<T, N> sigmoid(const lanes<T, N>& x)
    {
        return map(x, [](T a) {
            const T e = vita::detail::exp_no_libm(-std::abs(a));
            return (std::signbit(a) ? e : T(1)) / (T(1) + e);
        });
    }

    template <class T, int N>
    VITA_INLINE static lanes<T, N> log_sigmoid(const lanes<T, N>& x)
    {
        return map(x, [](T a) { return std::min(a, T(0)) - std::log1p(vita::detail::exp_no_libm(-std::abs(a))); });
    }

    template <class T, int N>
    VITA_INLINE static lanes<T, N> clamp(const lanes<T, N>& x, double lo, double hi)
    {
        return map(x, [l = static_cast<T>(lo), h = static_cast<T>(hi)](T a) { return std::min(std::max(a, l), h); });
    }

    template <class A, class Bv> VITA_INLINE static auto add(const A& a, const Bv& b) { return zip(a, b, [](auto u, auto w) { return u + w; }); }
    template <class A, class Bv> VITA_INLINE static auto sub(const A& a, const Bv& b) { return zip(a, b, [](auto u, auto w) { return u - w; }); }
    template <class A, class Bv> VITA_INLINE static auto mul(const A& a, const Bv& b) { return zip(a, b, [](auto u, auto w) { return u * w; }); }
    template <class A, class Bv> VITA_INLINE static auto div(const A& a, const Bv& b) { return zip(a, b, [](auto u, auto w) { return u / w; }); }
    template <class A, class Bv> VITA_INLINE static auto maximum(const A& a, const Bv& b) { return zip(a, b, [](auto u, auto w) { return std::max(u, w); }); }
    template <class A, class Bv> VITA_INLINE static auto minimum(const A& a, const Bv& b) { return zip(a, b, [](auto u, auto w) { return std::min(u, w); }); }

    template <class T, int N>
    VITA_INLINE static lanes<T, N> greater(const lanes<T, N>& x, double s)
    {
        return map(x, [c = static_cast<T>(s)](T a) { return a > c ? T(1) : T(0); });
    }

    template <class T, int N>
    VITA_INLINE static lanes<T, N> equal(const lanes<T, N>& x, double s)
    {
        return map(x, [c = static_cast<T>(s)](T a) { return a == c ? T(1) : T(0); });
    }

    template <class T, int N>
    VITA_INLINE static lanes<T, N> where(const lanes<T, N>& mask, const lanes<T, N>& a, const lanes<T, N>& b)
    {
        lanes<T, N> out;
        for (int i = 0; i < N; ++i)
            out.v[i] = mask.v[i] != T(0) ? a.v[i] : b.v[i];
        return out;
    }

private:
    /// lanes ∘ lanes, lanes ∘ double or double ∘ lanes, lane by lane in T.
    template <class A, class Bv, class Op>
    VITA_INLINE static auto zip(const A& a, const Bv& b, Op op)
    {
        if constexpr (std::is_arithmetic_v<A>) {
            using T = typename Bv::value_type;
            return map(b, [c = static_cast<T>(a), op](T w) { return static_cast<T>(op(c, w)); });
        } else if constexpr (std::is_arithmetic_v<Bv>) {
            using T = typename A::value_type;
            return map(a, [c = static_cast<T>(b), op](T u) { return static_cast<T>(op(u, c)); });
        } else {
            static_assert(std::is_same_v<A, Bv>, "vita: lanes operands must have the same type and width");
            A out;
            for (std::size_t i = 0; i < out.v.size(); ++i)
                out.v[i] = op(a.v[i], b.v[i]);
            return out;
        }
    }
};

}  // namespace vita::backend

namespace vita {

template <class T, int N>
struct backend_for<backend::lanes<T, N>>
{
    using type = backend::lanes_backend;
};

}  // namespace vita
