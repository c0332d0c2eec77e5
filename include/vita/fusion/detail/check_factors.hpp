#pragma once
/// @file
/// The shape check shared by the fusion policies (not part of the public API).

#include <type_traits>

#include <vita/backend/backend.hpp>
#include <vita/core/check.hpp>

namespace vita::fusion::detail {

/// True for value types whose shape the type fixes (scalars; the fused pass's lanes specialise
/// it): four such arguments of one type need no check.
template <class X>
struct fixed_shape : std::is_arithmetic<X>
{
};

/// Throws `vita::shape_error` naming the argument unless the four maps have one shape. Free for
/// scalars and lanes: the fused pass pays nothing.
template <class C, class P, class S, class E>
void check_factors(const C& confidence, const P& p, const S& r_slope, const E& r_elev)
{
    constexpr bool fixed = fixed_shape<C>::value && std::is_same_v<C, P> && std::is_same_v<C, S> && std::is_same_v<C, E>;
    if constexpr (!fixed) {
        const shape_t s = backend_for_t<C>::shape(confidence);
        check_same_shape(backend_for_t<P>::shape(p), "p", s, "confidence");
        check_same_shape(backend_for_t<S>::shape(r_slope), "r_slope", s, "confidence");
        check_same_shape(backend_for_t<E>::shape(r_elev), "r_elev", s, "confidence");
    }
}

}  // namespace vita::fusion::detail
