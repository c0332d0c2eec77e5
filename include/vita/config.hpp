#pragma once
/// @file
/// Overridable configuration macros (define them before including any vita header).
///
/// - `VITA_ASSERT(cond)`: internal invariants; compiled out unless `VITA_ENABLE_ASSERT` is set.
///   Bad *user* input never relies on it: that is checked by the functions of <vita/core/check.hpp>.
/// - `VITA_DISABLE_TYPE_CHECKS`: the single escape hatch that turns the sentence-style
///   `static_assert`s on template arguments off (for exotic types that satisfy the contract in
///   ways the detection traits cannot see).

#include <cassert>

#ifndef VITA_ASSERT
#  ifdef VITA_ENABLE_ASSERT
#    define VITA_ASSERT(cond) assert(cond)
#  else
#    define VITA_ASSERT(cond) ((void)0)
#  endif
#endif
