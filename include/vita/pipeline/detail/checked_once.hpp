#pragma once
/// @file
/// How the fused post-processing calls a policy inside its pixel loops: parameter checks are
/// control flow that stops a loop from being vectorised, so a policy may split its call into
/// `check()` (validation, throws) and `formula(...)` (the arithmetic). The fused pass calls
/// `check_policy` once per call and `policy_formula` per pixel; a policy without the split is
/// called as `policy(args...)` per pixel, which is correct but may stay scalar. Internal.

#include <type_traits>
#include <utility>

#include <vita/config.hpp>

namespace vita::pipeline::detail {

template <class Policy, class = void>
struct has_check : std::false_type
{
};
template <class Policy>
struct has_check<Policy, std::void_t<decltype(std::declval<const Policy&>().check())>> : std::true_type
{
};

template <class Void, class Policy, class... Args>
struct has_formula : std::false_type
{
};
template <class Policy, class... Args>
struct has_formula<std::void_t<decltype(std::declval<const Policy&>().formula(std::declval<const Args&>()...))>, Policy,
                   Args...> : std::true_type
{
};

/// `policy.check()` when the policy has one.
template <class Policy>
void check_policy(const Policy& policy)
{
    if constexpr (has_check<Policy>::value)
        policy.check();
}

/// `policy.formula(args...)` when the policy has it, else `policy(args...)`.
template <class Policy, class... Args>
VITA_INLINE auto policy_formula(const Policy& policy, const Args&... args)
{
    if constexpr (has_formula<void, Policy, Args...>::value)
        return policy.formula(args...);
    else
        return policy(args...);
}

}  // namespace vita::pipeline::detail
