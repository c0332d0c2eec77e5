#pragma once
/// @file
/// A fixed number of pixels processed together: the value type `lanes<T, N>` and its backend,
/// which the fused post-processing uses for the body of its loops (the scalar backend takes the
/// remainder). Every element-wise primitive is a loop over the N lanes that the compiler
/// vectorises; `exp` and `sigmoid` use a branch-free exponential (Cephes' range reduction and
/// polynomial, about 1 ulp) instead of the library call, which GCC does not vectorise without
/// -ffast-math. Any element-wise policy written with `B::` primitives runs on it unchanged. Not
/// part of the public API.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include <vita/backend/backend.hpp>
#include <vita/core/error.hpp>
#include <vita/core/shape.hpp>
#include <vita/fusion/detail/check_factors.hpp>

namespace vita::pipeline::detail {

/// N values of type T (float or double), one per pixel.
template <class T, int N>
struct lanes
{
    using value_type = T;
    std::array<T, N> v;
};

/// The unsigned integer of T's size, for bit-level operations that vectorise without floating-point
/// comparisons (which -ftrapping-math, GCC's default, keeps out of vectorised loops).
template <class T>
using bits_t = std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>;

template <class T>
inline bits_t<T> to_bits(T x)
{
    bits_t<T> b;
    std::memcpy(&b, &x, sizeof x);
    return b;
}

template <class T>
inline T from_bits(bits_t<T> b)
{
    T x;
    std::memcpy(&x, &b, sizeof x);
    return x;
}

/// True unless x is NaN or ±Inf (all exponent bits set), from the bits.
template <class T>
inline bool finite_bits(T x)
{
    constexpr bits_t<T> exponent = sizeof(T) == 4 ? bits_t<T>(0x7f800000u) : bits_t<T>(0x7ff0000000000000ull);
    return (to_bits(x) & exponent) != exponent;
}

/// e^x without a library call, vectorisable: x = n ln 2 + r, |r| <= ln 2 / 2, then Cephes'
/// polynomial (float) or Padé form (double) of e^r, scaled by 2^n built in the exponent bits.
/// |x| is clamped to 88.37 (float) or 708.3 (double) by an integer min on its bits: large results
/// saturate (about 2.5e38 or 1e308) instead of overflowing, float results below about 1e-38 are 0
/// and double ones stop at about 1e-308; within that range the relative error is about 1 ulp.
/// NaN is not propagated (it is clamped like a large |x|): the fused pass checks its inputs first.
template <class T>
inline T exp_no_libm(T x)
{
    constexpr T limit = sizeof(T) == 4 ? T(88.37) : T(708.3);
    const T magnitude = from_bits<T>(std::min(to_bits(std::abs(x)), to_bits(limit)));  // |x| >= 0: bits are ordered
    x = std::copysign(magnitude, x);
    if constexpr (std::is_same_v<T, float>) {
        const float z = x * 1.44269504088896341f;
        const auto n = static_cast<std::int32_t>(z + std::copysign(0.5f, z));
        const float fn = static_cast<float>(n);
        const float r = (x - fn * 0.693359375f) - fn * -2.12194440e-4f;
        float y = 1.9875691500e-4f;
        y = y * r + 1.3981999507e-3f;
        y = y * r + 8.3334519073e-3f;
        y = y * r + 4.1665795894e-2f;
        y = y * r + 1.6666665459e-1f;
        y = y * r + 5.0000001201e-1f;
        y = y * (r * r) + r + 1.0f;
        return y * from_bits<float>(static_cast<std::uint32_t>(n + 127) << 23);  // n = −127 gives 0
    } else {
        static_assert(std::is_same_v<T, double>, "vita: lanes hold float or double");
        const double z = x * 1.4426950408889634074;
        const auto n = static_cast<std::int64_t>(z + std::copysign(0.5, z));
        const double fn = static_cast<double>(n);
        const double r = (x - fn * 6.93145751953125e-1) - fn * 1.42860682030941723212e-6;
        const double rr = r * r;
        const double p = r * ((1.26177193074810590878e-4 * rr + 3.02994407707441961300e-2) * rr + 9.99999999999999999910e-1);
        const double q = ((3.00198505138664455042e-6 * rr + 2.52448340349684104192e-3) * rr + 2.27265548208155028766e-1) * rr +
                         2.00000000000000000009e0;
        return (1.0 + 2.0 * p / (q - p)) * from_bits<double>(static_cast<std::uint64_t>(n + 1023) << 52);
    }
}

/// The element-wise primitives over lanes<T, N> (the element-wise part of docs/backends.md).
struct lanes_backend
{
    template <class X>
    using scalar_type = typename X::value_type;

    template <class T, int N> static shape_t shape(const lanes<T, N>&) { return {N}; }
    template <class T, int N> static lanes<T, N> eval(const lanes<T, N>& x) { return x; }
    template <class T, int N> static lanes<T, N> stop_gradient(const lanes<T, N>& x) { return x; }
    template <class T, int N> static lanes<T, N> full_like(const lanes<T, N>&, double v) { return map(lanes<T, N>{}, [v](T) { return static_cast<T>(v); }); }

    template <class T, int N>
    static double item(const lanes<T, N>& x)
    {
        if (N != 1)
            throw shape_error("item: expected a single value but got " + std::to_string(N) + " lanes");
        return static_cast<double>(x.v[0]);
    }

    template <class T, int N>
    static bool all_finite(const lanes<T, N>& x)
    {
        bool ok = true;
        for (int i = 0; i < N; ++i)
            ok &= finite_bits(x.v[i]);
        return ok;
    }

    template <class T, int N, class F>
    static lanes<T, N> map(const lanes<T, N>& x, F f)
    {
        lanes<T, N> out;
        for (int i = 0; i < N; ++i)
            out.v[i] = f(x.v[i]);
        return out;
    }

    template <class T, int N> static lanes<T, N> neg(const lanes<T, N>& x) { return map(x, [](T a) { return -a; }); }
    template <class T, int N> static lanes<T, N> exp(const lanes<T, N>& x) { return map(x, [](T a) { return exp_no_libm(a); }); }
    template <class T, int N> static lanes<T, N> log(const lanes<T, N>& x) { return map(x, [](T a) { return std::log(a); }); }
    template <class T, int N> static lanes<T, N> log1p(const lanes<T, N>& x) { return map(x, [](T a) { return std::log1p(a); }); }
    template <class T, int N> static lanes<T, N> abs(const lanes<T, N>& x) { return map(x, [](T a) { return std::abs(a); }); }
    template <class T, int N> static lanes<T, N> sqrt(const lanes<T, N>& x) { return map(x, [](T a) { return std::sqrt(a); }); }
    template <class T, int N> static lanes<T, N> square(const lanes<T, N>& x) { return map(x, [](T a) { return a * a; }); }
    template <class T, int N> static lanes<T, N> sign(const lanes<T, N>& x) { return map(x, [](T a) { return static_cast<T>((T(0) < a) - (a < T(0))); }); }
    template <class T, int N> static lanes<T, N> pow(const lanes<T, N>& x, double p) { return map(x, [e = static_cast<T>(p)](T a) { return std::pow(a, e); }); }

    /// σ(x) = 1 / (1 + e^{−x}) as e^{min(x,0)} / (1 + e^{−|x|}), selected on the sign bit.
    template <class T, int N>
    static lanes<T, N> sigmoid(const lanes<T, N>& x)
    {
        return map(x, [](T a) {
            const T e = exp_no_libm(-std::abs(a));
            return (std::signbit(a) ? e : T(1)) / (T(1) + e);
        });
    }

    template <class T, int N>
    static lanes<T, N> log_sigmoid(const lanes<T, N>& x)
    {
        return map(x, [](T a) { return std::min(a, T(0)) - std::log1p(exp_no_libm(-std::abs(a))); });
    }

    template <class T, int N>
    static lanes<T, N> clamp(const lanes<T, N>& x, double lo, double hi)
    {
        return map(x, [l = static_cast<T>(lo), h = static_cast<T>(hi)](T a) { return std::min(std::max(a, l), h); });
    }

    template <class A, class Bv> static auto add(const A& a, const Bv& b) { return zip(a, b, [](auto u, auto w) { return u + w; }); }
    template <class A, class Bv> static auto sub(const A& a, const Bv& b) { return zip(a, b, [](auto u, auto w) { return u - w; }); }
    template <class A, class Bv> static auto mul(const A& a, const Bv& b) { return zip(a, b, [](auto u, auto w) { return u * w; }); }
    template <class A, class Bv> static auto div(const A& a, const Bv& b) { return zip(a, b, [](auto u, auto w) { return u / w; }); }
    template <class A, class Bv> static auto maximum(const A& a, const Bv& b) { return zip(a, b, [](auto u, auto w) { return std::max(u, w); }); }
    template <class A, class Bv> static auto minimum(const A& a, const Bv& b) { return zip(a, b, [](auto u, auto w) { return std::min(u, w); }); }

    template <class T, int N>
    static lanes<T, N> greater(const lanes<T, N>& x, double s)
    {
        return map(x, [c = static_cast<T>(s)](T a) { return a > c ? T(1) : T(0); });
    }

    template <class T, int N>
    static lanes<T, N> equal(const lanes<T, N>& x, double s)
    {
        return map(x, [c = static_cast<T>(s)](T a) { return a == c ? T(1) : T(0); });
    }

    template <class T, int N>
    static lanes<T, N> where(const lanes<T, N>& mask, const lanes<T, N>& a, const lanes<T, N>& b)
    {
        lanes<T, N> out;
        for (int i = 0; i < N; ++i)
            out.v[i] = mask.v[i] != T(0) ? a.v[i] : b.v[i];
        return out;
    }

private:
    /// lanes ∘ lanes, lanes ∘ double or double ∘ lanes, lane by lane in T.
    template <class A, class Bv, class Op>
    static auto zip(const A& a, const Bv& b, Op op)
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

/// Loads `width_v<V>` consecutive values at `p` as V (a scalar or lanes).
template <class V>
inline constexpr int width_v = 1;
template <class T, int N>
inline constexpr int width_v<lanes<T, N>> = N;

template <class V, class T>
V load(const T* p)
{
    if constexpr (std::is_floating_point_v<V>) {
        return *p;
    } else {
        V x;
        std::copy_n(p, width_v<V>, x.v.data());
        return x;
    }
}

template <class T>
void store(T* p, T x)
{
    *p = x;
}
template <class T, int N>
void store(T* p, const lanes<T, N>& x)
{
    std::copy_n(x.v.data(), N, p);
}

template <class T>
T max_lane(T x)
{
    return x;
}
template <class T, int N>
T max_lane(const lanes<T, N>& x)
{
    return *std::max_element(x.v.begin(), x.v.end());
}

}  // namespace vita::pipeline::detail

template <class T, int N>
struct vita::fusion::detail::fixed_shape<vita::pipeline::detail::lanes<T, N>> : std::true_type
{
};

namespace vita {

template <class T, int N>
struct backend_for<pipeline::detail::lanes<T, N>>
{
    using type = pipeline::detail::lanes_backend;
};

}  // namespace vita
