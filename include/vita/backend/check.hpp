#pragma once
/// @file
/// Runtime checks of a tensor's values, for any backend: finiteness and binary masks. They
/// dispatch on the argument's backend (`backend_for_t`), which is why they live here and not in
/// `<vita/core/check.hpp>` (shapes and plain values, no backend), whose `check_arg` words their
/// messages.
///
/// @code
/// vita::check_finite(logits, "logits");  // throws vita::argument_error "argument 'logits' contains NaN or Inf; expected finite values"
/// vita::check_binary_mask(mask, "mask");  // throws vita::argument_error "argument 'mask' must hold only 0 and 1"
/// @endcode

#include <string>

#include <vita/backend/backend.hpp>
#include <vita/core/check.hpp>

namespace vita {

/// Throws `argument_error` "argument 'name' contains NaN or Inf; expected <expected>" unless every
/// value of the backend value `x` is finite.
template <class X>
void check_finite(const X& x, const char* name, const std::string& expected = "finite values")
{
    check_arg(backend_for_t<X>::all_finite(x), name, "contains NaN or Inf; expected " + expected);
}

/// Throws `argument_error` unless the backend value `mask` holds only 0 and 1.
template <class X>
void check_binary_mask(const X& mask, const char* name)
{
    using B = backend_for_t<X>;
    check_arg(B::item(B::min(B::add(B::equal(mask, 0.0), B::equal(mask, 1.0)))) > 0, name, "must hold only 0 and 1");
}

}  // namespace vita
