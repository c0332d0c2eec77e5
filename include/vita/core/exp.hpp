#pragma once
/// @file
/// A branch-free exponential that compilers vectorise with default flags (the library's `exp`
/// is a call that GCC does not vectorise without -ffast-math). Used by the fused post-processing
/// (σ) and the pseudo-labels (1 − e^{−βh}). Internal.

#include <cmath>
#include <cstdint>
#include <type_traits>

#include <vita/core/bits.hpp>

namespace vita::detail {

/// e^x without a library call, vectorisable: x = n ln 2 + r, |r| <= ln 2 / 2, then Cephes'
/// polynomial (float) or Padé form (double) of e^r, scaled by 2^n built in the exponent bits.
/// |x| is clamped to 88.37 (float) or 708.3 (double) by a comparison: large results
/// saturate (about 2.5e38 or 1e308) instead of overflowing, float results below about 1e-38 are 0
/// and double ones stop at about 1e-308; within that range the relative error is about 1 ulp.
/// NaN is not propagated (it is clamped like a large |x|): the fused pass checks its inputs.
template <class T>
VITA_INLINE T exp_no_libm(T x)
{
    constexpr T limit = sizeof(T) == 4 ? T(88.37) : T(708.3);
    const T a = std::abs(x), magnitude = a < limit ? a : limit;  // NaN becomes the limit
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

}  // namespace vita::detail
