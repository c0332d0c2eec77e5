#pragma once
/// @file
/// The backend contract, checked at compile time. `check_elementwise_backend<B, X>()` and
/// `check_backend<B, X>()` each hold one sentence-style `static_assert` per primitive that the
/// algorithms call, naming what is missing and the section of docs/backends.md that specifies it.
/// `check_deduced_backend<B, X>()` is what deduction runs (<vita/backend/backend.hpp>): the
/// element-wise part for a backend that declares `static constexpr bool elementwise_only = true`
/// (the scalar backend, the fused pass's lanes), the whole contract otherwise. Primitives along an
/// axis are checked for values of a rank that has an axis (not for Eigen's rank-0 tensors).
///
/// The check instantiates every primitive for every value type deduced, which costs compile time
/// (measured: 2.6× the front-end time of a typed test file over vita's own backends). A backend
/// whose own tests run `check_backend` for the value types it serves declares
/// `static constexpr bool verified_contract = true` and deduction skips it: vita's Eigen, xtensor,
/// LibTorch, scalar and lanes backends do (tests/backend/test_contract.cpp). A backend of your own
/// is checked at every deduction until it declares the same.
/// The tests instantiate the checks for every backend; compile-fail tests match the message for
/// an incomplete backend, called directly and through an algorithm.

#include <type_traits>
#include <utility>
#include <vector>

#include <vita/backend/static_rank.hpp>
#include <vita/config.hpp>
#include <vita/core/shape.hpp>

namespace vita::backend {

namespace contract {

template <class...>
using void_t = void;

#define VITA_CONTRACT_TRAIT(name, ...)                                                   \
    template <class B, class X, class = void>                                            \
    struct has_##name : std::false_type                                                  \
    {                                                                                    \
    };                                                                                   \
    template <class B, class X>                                                          \
    struct has_##name<B, X, void_t<decltype(__VA_ARGS__)>> : std::true_type               \
    {                                                                                    \
    };

// Element-wise part (every backend, the scalar one included).
VITA_CONTRACT_TRAIT(neg, B::neg(std::declval<const X&>()))
VITA_CONTRACT_TRAIT(exp, B::exp(std::declval<const X&>()))
VITA_CONTRACT_TRAIT(log, B::log(std::declval<const X&>()))
VITA_CONTRACT_TRAIT(log1p, B::log1p(std::declval<const X&>()))
VITA_CONTRACT_TRAIT(abs, B::abs(std::declval<const X&>()))
VITA_CONTRACT_TRAIT(sqrt, B::sqrt(std::declval<const X&>()))
VITA_CONTRACT_TRAIT(square, B::square(std::declval<const X&>()))
VITA_CONTRACT_TRAIT(sigmoid, B::sigmoid(std::declval<const X&>()))
VITA_CONTRACT_TRAIT(log_sigmoid, B::log_sigmoid(std::declval<const X&>()))
VITA_CONTRACT_TRAIT(sign, B::sign(std::declval<const X&>()))
VITA_CONTRACT_TRAIT(pow, B::pow(std::declval<const X&>(), 1.0))
VITA_CONTRACT_TRAIT(clamp, B::clamp(std::declval<const X&>(), 0.0, 1.0))
VITA_CONTRACT_TRAIT(add, B::add(std::declval<const X&>(), std::declval<const X&>()), B::add(std::declval<const X&>(), 1.0),
                    B::add(1.0, std::declval<const X&>()))
VITA_CONTRACT_TRAIT(sub, B::sub(std::declval<const X&>(), std::declval<const X&>()), B::sub(std::declval<const X&>(), 1.0),
                    B::sub(1.0, std::declval<const X&>()))
VITA_CONTRACT_TRAIT(mul, B::mul(std::declval<const X&>(), std::declval<const X&>()), B::mul(std::declval<const X&>(), 1.0),
                    B::mul(1.0, std::declval<const X&>()))
VITA_CONTRACT_TRAIT(div, B::div(std::declval<const X&>(), std::declval<const X&>()), B::div(std::declval<const X&>(), 1.0),
                    B::div(1.0, std::declval<const X&>()))
VITA_CONTRACT_TRAIT(maximum, B::maximum(std::declval<const X&>(), std::declval<const X&>()), B::maximum(std::declval<const X&>(), 1.0))
VITA_CONTRACT_TRAIT(minimum, B::minimum(std::declval<const X&>(), std::declval<const X&>()), B::minimum(std::declval<const X&>(), 1.0))
VITA_CONTRACT_TRAIT(greater, B::greater(std::declval<const X&>(), 0.0))
VITA_CONTRACT_TRAIT(equal, B::equal(std::declval<const X&>(), 0.0))
VITA_CONTRACT_TRAIT(where, B::where(std::declval<const X&>(), std::declval<const X&>(), std::declval<const X&>()))
VITA_CONTRACT_TRAIT(stop_gradient, B::stop_gradient(std::declval<const X&>()))
VITA_CONTRACT_TRAIT(item, B::item(std::declval<const X&>()))
VITA_CONTRACT_TRAIT(all_finite, B::all_finite(std::declval<const X&>()))
VITA_CONTRACT_TRAIT(shape, B::shape(std::declval<const X&>()))
VITA_CONTRACT_TRAIT(full_like, B::full_like(std::declval<const X&>(), 0.0))
// Tensor part (reductions over all or one axis, shape manipulation, host interop).
VITA_CONTRACT_TRAIT(sum, B::sum(std::declval<const X&>()))
VITA_CONTRACT_TRAIT(mean, B::mean(std::declval<const X&>()))
VITA_CONTRACT_TRAIT(max, B::max(std::declval<const X&>()))
VITA_CONTRACT_TRAIT(min, B::min(std::declval<const X&>()))
VITA_CONTRACT_TRAIT(sum_along, B::sum(std::declval<const X&>(), 0))
VITA_CONTRACT_TRAIT(mean_along, B::mean(std::declval<const X&>(), 0))
VITA_CONTRACT_TRAIT(max_along, B::max(std::declval<const X&>(), 0))
VITA_CONTRACT_TRAIT(min_along, B::min(std::declval<const X&>(), 0))
VITA_CONTRACT_TRAIT(from_host, B::from_host(std::declval<const std::vector<double>&>(), std::declval<const shape_t&>(),
                                            std::declval<const X&>()))
VITA_CONTRACT_TRAIT(stack, B::stack(std::declval<const std::vector<X>&>(), 0))
VITA_CONTRACT_TRAIT(one_hot_argmin, B::one_hot_argmin(std::declval<const X&>(), 0))
VITA_CONTRACT_TRAIT(expand_trailing, B::expand_trailing(std::declval<const X&>(), std::declval<const X&>()))
VITA_CONTRACT_TRAIT(select, B::select(std::declval<const X&>(), 0, 0))
VITA_CONTRACT_TRAIT(to_host, B::template to_host<double>(std::declval<const X&>()))
VITA_CONTRACT_TRAIT(eval, B::eval(std::declval<const X&>()))
// expand inserts the axis that a reduction along it removed: its x is the type of sum(x, axis).
VITA_CONTRACT_TRAIT(expand, B::expand(B::sum(std::declval<const X&>(), 0), 0, std::declval<const X&>()))
#undef VITA_CONTRACT_TRAIT

/// `B::scalar_type<X>`, the element type of values `X`, or void where the backend does not fix it
/// at compile time (LibTorch) or has no such alias.
template <class B, class X, class = void>
struct element_of
{
    using type = void;
};
template <class B, class X>
struct element_of<B, X, void_t<typename B::template scalar_type<X>>>
{
    using type = typename B::template scalar_type<X>;
};

/// A backend declares `static constexpr bool verified_contract = true` when its tests run
/// `check_backend` (or `check_elementwise_backend`) for the value types it serves.
template <class B, class = void>
struct is_verified : std::false_type
{
};
template <class B>
struct is_verified<B, void_t<decltype(B::verified_contract)>> : std::bool_constant<B::verified_contract>
{
};

/// A backend declares `static constexpr bool elementwise_only = true` when it offers only the
/// element-wise part (values of a fixed shape: scalars, lanes).
template <class B, class = void>
struct is_elementwise_only : std::false_type
{
};
template <class B>
struct is_elementwise_only<B, void_t<decltype(B::elementwise_only)>> : std::bool_constant<B::elementwise_only>
{
};

}  // namespace contract

#ifndef VITA_DISABLE_TYPE_CHECKS
#define VITA_REQUIRE_PRIMITIVE_AS(trait, name)                                                            \
    static_assert(contract::has_##trait<B, X>::value, "vita: the backend has no primitive '" #name      \
                                                      "' for this value type (see docs/backends.md#" #name ")")
#else
#define VITA_REQUIRE_PRIMITIVE_AS(trait, name) static_assert(true)
#endif
#define VITA_REQUIRE_PRIMITIVE(name) VITA_REQUIRE_PRIMITIVE_AS(name, name)

/// Checks at compile time that backend `B` offers every element-wise primitive for values `X`.
template <class B, class X>
constexpr bool check_elementwise_backend()
{
    VITA_REQUIRE_PRIMITIVE(neg);
    VITA_REQUIRE_PRIMITIVE(exp);
    VITA_REQUIRE_PRIMITIVE(log);
    VITA_REQUIRE_PRIMITIVE(log1p);
    VITA_REQUIRE_PRIMITIVE(abs);
    VITA_REQUIRE_PRIMITIVE(sqrt);
    VITA_REQUIRE_PRIMITIVE(square);
    VITA_REQUIRE_PRIMITIVE(sigmoid);
    VITA_REQUIRE_PRIMITIVE(log_sigmoid);
    VITA_REQUIRE_PRIMITIVE(sign);
    VITA_REQUIRE_PRIMITIVE(pow);
    VITA_REQUIRE_PRIMITIVE(clamp);
    VITA_REQUIRE_PRIMITIVE(add);
    VITA_REQUIRE_PRIMITIVE(sub);
    VITA_REQUIRE_PRIMITIVE(mul);
    VITA_REQUIRE_PRIMITIVE(div);
    VITA_REQUIRE_PRIMITIVE(maximum);
    VITA_REQUIRE_PRIMITIVE(minimum);
    VITA_REQUIRE_PRIMITIVE(greater);
    VITA_REQUIRE_PRIMITIVE(equal);
    VITA_REQUIRE_PRIMITIVE(where);
    VITA_REQUIRE_PRIMITIVE(stop_gradient);
    VITA_REQUIRE_PRIMITIVE(item);
    VITA_REQUIRE_PRIMITIVE(all_finite);
    VITA_REQUIRE_PRIMITIVE(shape);
    VITA_REQUIRE_PRIMITIVE(full_like);
    return true;
}

/// Checks at compile time that backend `B` offers the whole contract for values `X`.
template <class B, class X>
constexpr bool check_backend()
{
    check_elementwise_backend<B, X>();
    VITA_REQUIRE_PRIMITIVE(sum);
    VITA_REQUIRE_PRIMITIVE(mean);
    VITA_REQUIRE_PRIMITIVE(max);
    VITA_REQUIRE_PRIMITIVE(min);
    VITA_REQUIRE_PRIMITIVE(expand_trailing);
    VITA_REQUIRE_PRIMITIVE(to_host);
    VITA_REQUIRE_PRIMITIVE(from_host);
    VITA_REQUIRE_PRIMITIVE(eval);
    if constexpr (static_rank_v<X> != 0) {  // primitives along an axis
        VITA_REQUIRE_PRIMITIVE_AS(sum_along, sum);
        VITA_REQUIRE_PRIMITIVE_AS(mean_along, mean);
        VITA_REQUIRE_PRIMITIVE_AS(max_along, max);
        VITA_REQUIRE_PRIMITIVE_AS(min_along, min);
        VITA_REQUIRE_PRIMITIVE(stack);
        VITA_REQUIRE_PRIMITIVE(one_hot_argmin);
        VITA_REQUIRE_PRIMITIVE(select);
        VITA_REQUIRE_PRIMITIVE(expand);
    }
    return true;
}

/// The check that deduction runs: the element-wise part for an `elementwise_only` backend; for
/// values of an integer element type (label maps, which the algorithms only read on the host)
/// `shape` and `to_host`; the whole contract otherwise.
template <class B, class X>
constexpr bool check_deduced_backend()
{
    if constexpr (contract::is_verified<B>::value) {
        return true;
    } else if constexpr (contract::is_elementwise_only<B>::value) {
        return check_elementwise_backend<B, X>();
    } else if constexpr (std::is_integral_v<typename contract::element_of<B, X>::type>) {
        VITA_REQUIRE_PRIMITIVE(shape);
        VITA_REQUIRE_PRIMITIVE(to_host);
        return true;
    } else {
        return check_backend<B, X>();
    }
}
#undef VITA_REQUIRE_PRIMITIVE
#undef VITA_REQUIRE_PRIMITIVE_AS

}  // namespace vita::backend
