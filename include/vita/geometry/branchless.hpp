#pragma once
/// @file
/// Branch-free arithmetic for the per-pixel pass, so that compilers vectorise it with default
/// flags. Under the default `-ftrapping-math` a compiler will not evaluate the floating-point work
/// of both sides of a branch, so `c ? f(x) : g(x)` stays a branch and the loop stays scalar;
/// `std::sqrt` and `std::expm1` keep library-call paths (errno, special cases) that stop
/// vectorisation as well. The helpers here are plain arithmetic and bit operations, forced inline
/// (`VITA_INLINE`, <vita/config.hpp>) because a call in the
/// loop body stops vectorisation too. Internal.

#include <cstdint>
#include <cstring>
#include <type_traits>

#include <vita/core/bits.hpp>
#include <vita/core/exp.hpp>
#include <vita/geometry/vec3.hpp>

namespace vita::geometry::detail {

using vita::detail::blend;
using vita::detail::from_bits;
using vita::detail::is_finite;
using vita::detail::to_bits;
using vita::detail::uint_of_t;

template <class T>
VITA_INLINE basic_vec3<T> blend(bool c, const basic_vec3<T>& a, const basic_vec3<T>& b)
{
    return {blend(c, a.x, b.x), blend(c, a.y, b.y), blend(c, a.z, b.z)};
}

/// x clamped to [lo, hi] (NaN stays NaN).
template <class T>
VITA_INLINE T clamp(T x, T lo, T hi)
{
    x = blend(x < lo, lo, x);
    return blend(x > hi, hi, x);
}

/// 1/√x for finite x > 0: Newton's iteration from the bit-pattern estimate (relative error
/// 3.5% → 10⁻³ → 10⁻⁶ → 10⁻¹¹, float stops here → 10⁻²¹), i.e. to a few ulp.
template <class T>
VITA_INLINE T reciprocal_sqrt(T x)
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

/// 1 − e^{−x} for x ≥ 0: the Taylor series x − x²/2 + x³/6 below 10⁻³ (error < x⁴/24 < 5·10⁻¹⁴,
/// keeping the relative accuracy of tiny risks), else 1 − e^{−x} with the branch-free exponential
/// of <vita/core/exp.hpp> (about 1 ulp of e^{−x}; e^{−x} saturates to 0 far below 1's last digit).
template <class T>
VITA_INLINE T one_minus_exp_neg(T x)
{
    const T small = x * (T(1) - x * (T(0.5) - x * T(1.0 / 6)));
    return blend(x < T(1e-3), small, T(1) - vita::detail::exp_no_libm(-x));
}

}  // namespace vita::geometry::detail
