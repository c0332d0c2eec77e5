#pragma once
/// @file
/// The shape check shared by the fusion policies (not part of the public API).

#include <type_traits>

#include <vita/backend/backend.hpp>
#include <vita/core/check.hpp>

namespace vita::fusion::detail {

/// Throws `vita::shape_error` naming the argument unless the four maps have one shape. Free for
/// scalars: the fused per-pixel pass pays nothing.
template <class C, class P, class S, class E>
void check_factors(const C& confidence, const P& p, const S& r_slope, const E& r_elev)
{
    if constexpr (!std::is_arithmetic_v<C>) {
        const shape_t s = backend_for_t<C>::shape(confidence);
        check_same_shape(backend_for_t<P>::shape(p), "p", s, "confidence");
        check_same_shape(backend_for_t<S>::shape(r_slope), "r_slope", s, "confidence");
        check_same_shape(backend_for_t<E>::shape(r_elev), "r_elev", s, "confidence");
    }
}

}  // namespace vita::fusion::detail
