#pragma once
/// @file
/// The backend contract, checked at compile time. `check_elementwise_backend<B, X>()` and
/// `check_backend<B, X>()` each hold one sentence-style `static_assert` per primitive, naming what
/// is missing and the section of docs/backends.md that specifies it. The tests instantiate both
/// for every backend; a compile-fail test matches the message for an incomplete backend.

#include <type_traits>
#include <utility>
#include <vector>

#include <vita/config.hpp>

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
VITA_CONTRACT_TRAIT(sum, B::sum(std::declval<const X&>()), B::sum(std::declval<const X&>(), 0))
VITA_CONTRACT_TRAIT(mean, B::mean(std::declval<const X&>()), B::mean(std::declval<const X&>(), 0))
VITA_CONTRACT_TRAIT(max, B::max(std::declval<const X&>()), B::max(std::declval<const X&>(), 0))
VITA_CONTRACT_TRAIT(min, B::min(std::declval<const X&>()), B::min(std::declval<const X&>(), 0))
VITA_CONTRACT_TRAIT(stack, B::stack(std::declval<const std::vector<X>&>(), 0))
VITA_CONTRACT_TRAIT(one_hot_argmin, B::one_hot_argmin(std::declval<const X&>(), 0))
VITA_CONTRACT_TRAIT(expand_trailing, B::expand_trailing(std::declval<const X&>(), std::declval<const X&>()))
VITA_CONTRACT_TRAIT(select, B::select(std::declval<const X&>(), 0, 0))
VITA_CONTRACT_TRAIT(to_host, B::template to_host<double>(std::declval<const X&>()))
VITA_CONTRACT_TRAIT(eval, B::eval(std::declval<const X&>()))
#undef VITA_CONTRACT_TRAIT

}  // namespace contract

#ifndef VITA_DISABLE_TYPE_CHECKS
#define VITA_REQUIRE_PRIMITIVE(name)                                                                     \
    static_assert(contract::has_##name<B, X>::value, "vita: the backend has no primitive '" #name      \
                                                     "' for this value type (see docs/backends.md#" #name ")")
#else
#define VITA_REQUIRE_PRIMITIVE(name) static_assert(true)
#endif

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
    VITA_REQUIRE_PRIMITIVE(stack);
    VITA_REQUIRE_PRIMITIVE(one_hot_argmin);
    VITA_REQUIRE_PRIMITIVE(expand_trailing);
    VITA_REQUIRE_PRIMITIVE(select);
    VITA_REQUIRE_PRIMITIVE(to_host);
    VITA_REQUIRE_PRIMITIVE(eval);
    return true;
}
#undef VITA_REQUIRE_PRIMITIVE

}  // namespace vita::backend
