#pragma once
/// @file
/// Bit-level helpers for branch-free, vectorisable loops over float and double: the bit pattern of
/// a value, finiteness from the exponent bits, and a blend that never becomes a branch. Under
/// GCC's default -ftrapping-math a compiler will not evaluate both sides of a floating-point
/// `c ? a : b`, and floating-point comparisons can keep a loop scalar; integer operations on the
/// bits vectorise. Forced inline so that they compile for the instruction set of the loop that
/// uses them (<vita/core/isa.hpp>). Internal.

#include <cstdint>
#include <cstring>
#include <type_traits>

#include <vita/config.hpp>

namespace vita::detail {

/// The unsigned integer of T's size.
template <class T>
using uint_of_t = std::conditional_t<sizeof(T) == 8, std::uint64_t, std::uint32_t>;

template <class T>
VITA_INLINE uint_of_t<T> to_bits(T x)
{
    uint_of_t<T> b;
    std::memcpy(&b, &x, sizeof b);
    return b;
}

template <class T>
VITA_INLINE T from_bits(uint_of_t<T> b)
{
    T x;
    std::memcpy(&x, &b, sizeof x);
    return x;
}

/// Whether x is finite (not NaN or ±Inf), from its exponent bits.
template <class T>
VITA_INLINE bool is_finite(T x)
{
    constexpr uint_of_t<T> exponent = sizeof(T) == 8 ? uint_of_t<T>(0x7ff0000000000000ull) : uint_of_t<T>(0x7f800000u);
    return (to_bits(x) & exponent) != exponent;
}

/// `c ? a : b` as a bit-mask blend of two evaluated values (never compiled to a branch).
template <class T>
VITA_INLINE T blend(bool c, T a, T b)
{
    const uint_of_t<T> m = uint_of_t<T>(0) - uint_of_t<T>(c);
    return from_bits<T>((to_bits(a) & m) | (to_bits(b) & ~m));
}

/// The index of the lowest set bit of x != 0 (C++20's `std::countr_zero`), for walking a bit mask
/// of the few elements that need a scalar path.
VITA_INLINE int lowest_set_bit(std::uint64_t x)
{
#if defined(__GNUC__)
    return __builtin_ctzll(x);
#else
    int i = 0;
    for (; (x & 1u) == 0; x >>= 1)
        ++i;
    return i;
#endif
}

}  // namespace vita::detail
