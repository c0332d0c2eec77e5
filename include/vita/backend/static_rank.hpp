#pragma once
/// @file
/// `static_rank_v<X>`: the rank of a backend value when its type fixes it (Eigen tensors), else −1.

#include <type_traits>

namespace vita {

/// The rank of `X` when its type fixes it (Eigen tensors), else −1 (xtensor, torch: run-time rank).
/// Backends with compile-time ranks specialise it.
template <class X, class Enable = void>
struct static_rank : std::integral_constant<int, -1>
{
};

template <class X>
inline constexpr int static_rank_v = static_rank<std::remove_cv_t<std::remove_reference_t<X>>>::value;

}  // namespace vita
