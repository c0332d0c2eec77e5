#pragma once
/// @file
/// Overridable configuration macros (define them before including any vita header).
///
/// - `VITA_ASSERT(cond)`: internal invariants; compiled out unless `VITA_ENABLE_ASSERT` is set.
///   Bad *user* input never relies on it: that is checked by the functions of <vita/core/check.hpp>.
/// - `VITA_INLINE` / `VITA_INLINE_LAMBDA`: force inlining of a function / a lambda's body (GCC and
///   Clang; plain `inline` elsewhere). vita's per-pixel helpers and element-wise policies use them,
///   so that the vectorised loops of <vita/core/isa.hpp> are compiled as one piece.
/// - `VITA_NOINLINE`: keep a function out of its callers (GCC and Clang; nothing elsewhere), so
///   that a rare path called from an `isa::run` kernel is compiled once, with the translation
///   unit's own flags, and gives the same floating-point results at every instruction-set level.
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

#ifndef VITA_INLINE
#  if defined(__GNUC__)
#    define VITA_INLINE [[gnu::always_inline]] inline
#  else
#    define VITA_INLINE inline
#  endif
#endif
#ifndef VITA_INLINE_LAMBDA
#  if defined(__GNUC__)
#    define VITA_INLINE_LAMBDA __attribute__((always_inline))
#  else
#    define VITA_INLINE_LAMBDA
#  endif
#endif
#ifndef VITA_NOINLINE
#  if defined(__GNUC__)
#    define VITA_NOINLINE [[gnu::noinline]]
#  else
#    define VITA_NOINLINE
#  endif
#endif
