#pragma once
/// @file
/// Backend deduction: `backend_for_t<T>` names the backend struct whose static member functions
/// (the primitives, see docs/backends.md and <vita/backend/contract.hpp>) operate on values of
/// type `T`. Each backend header specialises `vita::backend_for`; users may specialise it for a
/// backend of their own, exactly as Eigen's `NumTraits` or fmt's `formatter` are specialised.
///
/// Deduction also checks the contract: the first `backend_for_t<T>` of a type runs
/// `backend::check_deduced_backend<B, T>()`, so a backend that lacks a primitive fails with a
/// sentence naming it at the user's call, not deep inside an algorithm.

#include <type_traits>

#include <vita/backend/contract.hpp>
#include <vita/backend/static_rank.hpp>
#include <vita/config.hpp>

namespace vita {

/// Maps an argument type to its backend: specialise with a member `using type = MyBackend;`.
template <class T, class Enable = void>
struct backend_for
{
};

namespace detail {

template <class T, class = void>
struct has_backend : std::false_type
{
};
template <class T>
struct has_backend<T, std::void_t<typename backend_for<T>::type>> : std::true_type
{
};

struct no_backend
{
    using type = void;
};

/// True unless `T` has a backend that breaks the contract (whose check fails in a sentence).
template <class T, bool = has_backend<T>::value>
struct satisfies_contract : std::true_type
{
};
template <class T>
struct satisfies_contract<T, true>
    : std::bool_constant<backend::check_deduced_backend<typename backend_for<T>::type, T>()>
{
};

template <class T>
struct require_backend
{
#ifndef VITA_DISABLE_TYPE_CHECKS
    static_assert(has_backend<T>::value,
                  "vita: no backend handles this argument type; include <vita/backend/eigen.hpp>, "
                  "<vita/backend/xtensor.hpp> or <vita/backend/torch.hpp>, or specialise vita::backend_for "
                  "(see docs/backends.md)");
#endif
    using type = typename std::conditional_t<has_backend<T>::value, backend_for<T>, no_backend>::type;
#ifndef VITA_DISABLE_TYPE_CHECKS
    static_assert(satisfies_contract<T>::value);
#endif
};

}  // namespace detail

/// The backend of `T` (cv-ref qualifiers ignored); a readable `static_assert` if there is none.
template <class T>
using backend_for_t = typename detail::require_backend<std::remove_cv_t<std::remove_reference_t<T>>>::type;

/// True when some backend handles `T`.
template <class T>
inline constexpr bool has_backend_v = detail::has_backend<std::remove_cv_t<std::remove_reference_t<T>>>::value;

}  // namespace vita

namespace vita {

/// The element type (float or double) of a backend value `T`, as its backend reports it.
template <class T>
using scalar_t = typename backend_for_t<T>::template scalar_type<std::remove_cv_t<std::remove_reference_t<T>>>;

}  // namespace vita

