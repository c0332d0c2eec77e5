#pragma once
/// @file
/// Branch-free arithmetic for the per-pixel pass, so that compilers vectorise it with default
/// flags. Under the default `-ftrapping-math` a compiler will not evaluate the floating-point work
/// of both sides of a branch, so `c ? f(x) : g(x)` stays a branch and the loop stays scalar;
/// `std::sqrt` and `std::expm1` keep library-call paths (errno, special cases) that stop
/// vectorisation as well. The helpers here are plain arithmetic and bit operations, forced inline
/// (`[[gnu::always_inline]]`, ignored by compilers that do not know it) because a call in the
/// loop body stops vectorisation too. Internal.

#include <cstdint>
#include <cstring>
#include <type_traits>

#include <vita/geometry/vec3.hpp>

namespace vita::geometry::detail {

template <class T>
using uint_of_t = std::conditional_t<sizeof(T) == 8, std::uint64_t, std::uint32_t>;

template <class T>
[[gnu::always_inline]] inline uint_of_t<T> to_bits(T x)
{
    uint_of_t<T> b;
    std::memcpy(&b, &x, sizeof b);
    return b;
}

template <class T>
[[gnu::always_inline]] inline T from_bits(uint_of_t<T> b)
{
    T x;
    std::memcpy(&x, &b, sizeof x);
    return x;
}

/// `c ? a : b` as a bit-mask blend of two evaluated values (never compiled to a branch).
template <class T>
[[gnu::always_inline]] inline T blend(bool c, T a, T b)
{
    const uint_of_t<T> m = uint_of_t<T>(0) - uint_of_t<T>(c);
    return from_bits<T>((to_bits(a) & m) | (to_bits(b) & ~m));
}

template <class T>
[[gnu::always_inline]] inline basic_vec3<T> blend(bool c, const basic_vec3<T>& a, const basic_vec3<T>& b)
{
    return {blend(c, a.x, b.x), blend(c, a.y, b.y), blend(c, a.z, b.z)};
}

/// x clamped to [lo, hi] (NaN stays NaN).
template <class T>
[[gnu::always_inline]] inline T clamp(T x, T lo, T hi)
{
    x = blend(x < lo, lo, x);
    return blend(x > hi, hi, x);
}

/// 1/√x for finite x > 0: Newton's iteration from the bit-pattern estimate (relative error
/// 3.5% → 10⁻³ → 10⁻⁶ → 10⁻¹¹, float stops here → 10⁻²¹), i.e. to a few ulp.
template <class T>
[[gnu::always_inline]] inline T reciprocal_sqrt(T x)
{
    constexpr bool is_double = std::is_same_v<T, double>;
    constexpr uint_of_t<T> magic = is_double ? uint_of_t<T>(0x5FE6EB50C7B537A9ull) : uint_of_t<T>(0x5F375A86u);
    T y = from_bits<T>(magic - (to_bits(x) >> 1));
    const T half = T(0.5) * x;
    y = y * (T(1.5) - half * y * y);
    y = y * (T(1.5) - half * y * y);
    y = y * (T(1.5) - half * y * y);
    if constexpr (is_double)
        y = y * (T(1.5) - half * y * y);
    return y;
}

/// 1 − e^{−x} for x ≥ 0, to a few ulp of 1: the Taylor series x − x²/2 + x³/6 below 10⁻³ (error
/// < x⁴/24 < 5·10⁻¹⁴, keeping the relative accuracy of tiny risks), else 1 − 2^k·p(r) with
/// x = −(k ln 2 + r), |r| ≤ ln 2 / 2, p the Taylor polynomial of e^r to degree 12 (double) or 7
/// (float). x is clamped at 708 (double) or 87 (float), where the result is 1 to the last digit.
template <class T>
[[gnu::always_inline]] inline T one_minus_exp_neg(T x)
{
    constexpr bool is_double = std::is_same_v<T, double>;
    constexpr T largest = is_double ? T(708) : T(87);
    constexpr T ln2_hi = is_double ? T(6.93147180369123816490e-01) : T(0.693145751953125);
    constexpr T ln2_lo = is_double ? T(1.90821492927058770002e-10) : T(1.428606765330187045e-06);
    constexpr T exponent_magic = is_double ? T(4503599627371519.0) : T(8388735.0);  // 2^mantissa + bias
    constexpr int mantissa_bits = is_double ? 52 : 23;
    const T small = x * (T(1) - x * (T(0.5) - x * T(1.0 / 6)));
    const T y = -blend(x > largest, largest, x);
    const T k = static_cast<T>(static_cast<std::int32_t>(y * T(1.4426950408889634) - T(0.5)));  // round(y / ln 2)
    const T r = (y - k * ln2_hi) - k * ln2_lo;
    T p;
    if constexpr (is_double)
        p = 1 + r * (1 + r * (1. / 2 + r * (1. / 6 + r * (1. / 24 + r * (1. / 120 + r * (1. / 720 + r * (1. / 5040 +
            r * (1. / 40320 + r * (1. / 362880 + r * (1. / 3628800 + r * (1. / 39916800 + r * (1. / 479001600))))))))))));
    else
        p = 1 + r * (1 + r * (0.5f + r * (1.f / 6 + r * (1.f / 24 + r * (1.f / 120 + r * (1.f / 720 + r * (1.f / 5040)))))));
    // 2^k from its bit pattern: the mantissa of k + 2^mantissa + bias holds the integer k + bias
    const T scale = from_bits<T>(to_bits(k + exponent_magic) << mantissa_bits);
    return blend(x < T(1e-3), small, T(1) - p * scale);
}

}  // namespace vita::geometry::detail
