#pragma once
/// @file
/// The fused post-processing's values of N pixels (`lanes<T, N>`, <vita/backend/lanes.hpp>) and
/// its bit-level helpers (finiteness, an integer key for maxima). Not part of the public API.

#include <cstdint>
#include <limits>
#include <type_traits>

#include <vita/backend/lanes.hpp>
#include <vita/core/bits.hpp>
#include <vita/fusion/detail/check_factors.hpp>

namespace vita::pipeline::detail {

using backend::lanes;
using backend::lanes_backend;

using vita::detail::from_bits;
using vita::detail::is_finite;
using vita::detail::to_bits;
template <class T>
using bits_t = vita::detail::uint_of_t<T>;

/// 1 if x is NaN or ±Inf, else 0: OR it over a loop (an integer reduction), test once after.
template <class T>
VITA_INLINE bits_t<T> non_finite_bits(T x)
{
    return bits_t<T>(!is_finite(x));
}

/// The signed integer of T's size.
template <class T>
using ordered_key_t = std::make_signed_t<bits_t<T>>;

/// A signed integer that orders like x for every non-NaN x (−0 just below +0): the bits, with the
/// magnitude bits flipped for negative x. A maximum over keys is an integer reduction, which
/// compilers vectorise without -ffast-math (a floating-point max reduction they do not).
template <class T>
VITA_INLINE ordered_key_t<T> ordered_key(T x)
{
    const auto s = static_cast<ordered_key_t<T>>(to_bits(x));
    constexpr auto magnitude = std::numeric_limits<ordered_key_t<T>>::max();
    return s ^ ((s >> (8 * sizeof(T) - 1)) & magnitude);
}

/// The inverse of `ordered_key`.
template <class T>
VITA_INLINE T from_ordered_key(ordered_key_t<T> key)
{
    constexpr auto magnitude = std::numeric_limits<ordered_key_t<T>>::max();
    return from_bits<T>(static_cast<bits_t<T>>(key ^ ((key >> (8 * sizeof(T) - 1)) & magnitude)));
}

}  // namespace vita::pipeline::detail

template <class T, int N>
struct vita::fusion::detail::fixed_shape<vita::backend::lanes<T, N>> : std::true_type
{
};
