#pragma once
/// @file
/// Run-time dispatch of vita's hot loops to the widest vector instruction set the CPU has.
///
/// vita is header-only, so its loops are compiled with the user's flags, which for a portable
/// x86-64 build means SSE2: 4 floats per instruction, while LibTorch (in the same process)
/// picks AVX2 or AVX-512 kernels at run time. `vita::isa::run(kernel)` closes that gap without
/// asking for `-march`: `kernel` is a callable whose body is inlined into three copies, compiled
/// for the baseline, for AVX2 + FMA and for AVX-512 (F, VL, DQ, BW); the copy for the best
/// instruction set of this CPU runs. A kernel's body and everything it calls must be inline, and
/// calls that must be vectorised should be forced inline (`VITA_INLINE`, `VITA_INLINE_LAMBDA`
/// from <vita/config.hpp>, as vita's loop helpers and element-wise policies are), so that they are
/// compiled for the caller's instruction set whatever the inliner's budget in a large translation
/// unit.
///
/// Results: all copies evaluate the same C++ expressions. GCC contracts a·b + c into one FMA
/// wherever the instruction set has it, also in ISO C++ mode (`-std=c++17`), and vita's build
/// does not pass `-ffp-contract=off`: so the AVX2 and AVX-512 copies may differ from the
/// baseline copy in the last bits.
///
/// Controls:
/// - `vita::isa::scoped_limit limit{vita::isa::level::baseline};` caps the level on this thread
///   for the lifetime of the guard (tests run every copy this way);
/// - the environment variable `VITA_ISA=baseline|avx2|avx512`, read once, caps it per process;
/// - define `VITA_NO_ISA_DISPATCH` to compile only the baseline copy. Compilers other than GCC and
///   Clang on x86-64 get only the baseline copy; so does a build whose flags already enable
///   AVX-512 (the baseline is then AVX-512).
///
/// @code
/// vita::isa::run([&]() VITA_INLINE_LAMBDA {
///     for (std::size_t i = 0; i < n; ++i) y[i] = a * x[i] + y[i];
/// });
/// @endcode

#include <cstdlib>
#include <cstring>

#include <vita/config.hpp>

#if !defined(VITA_NO_ISA_DISPATCH) && defined(__GNUC__) && defined(__x86_64__) && !defined(__AVX512F__)
#  define VITA_ISA_DISPATCH 1
#else
#  define VITA_ISA_DISPATCH 0
#endif

namespace vita::isa {

/// The instruction-set levels a kernel is compiled for, in increasing order.
enum class level
{
    baseline,  ///< whatever the translation unit's flags give (SSE2 for plain x86-64)
    avx2,      ///< AVX2 + FMA (x86-64-v3)
    avx512,    ///< AVX-512 F, VL, DQ, BW (x86-64-v4)
};

/// "baseline", "avx2" or "avx512".
inline const char* to_string(level l)
{
    return l == level::avx512 ? "avx512" : l == level::avx2 ? "avx2" : "baseline";
}

/// The best level this CPU (and its operating system) supports, capped by `VITA_ISA`.
inline level supported()
{
    static const level best = [] {
        level l = level::baseline;
#if VITA_ISA_DISPATCH
        __builtin_cpu_init();
        if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"))
            l = level::avx2;
        if (l == level::avx2 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
            __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512bw"))
            l = level::avx512;
#endif
        if (const char* cap = std::getenv("VITA_ISA")) {
            const level wanted = std::strcmp(cap, "baseline") == 0 ? level::baseline
                                 : std::strcmp(cap, "avx2") == 0   ? level::avx2
                                                                   : level::avx512;
            l = wanted < l ? wanted : l;
        }
        return l;
    }();
    return best;
}

namespace detail {
inline level& thread_limit()
{
    thread_local level limit = level::avx512;
    return limit;
}
}  // namespace detail

/// The level `run` uses on this thread now: `supported()`, capped by any `scoped_limit`.
inline level active()
{
    const level s = supported(), cap = detail::thread_limit();
    return cap < s ? cap : s;
}

/// Caps the level of `run` on this thread while it lives (nests; restores the previous cap).
class scoped_limit
{
public:
    explicit scoped_limit(level cap) : previous_(detail::thread_limit()) { detail::thread_limit() = cap; }
    ~scoped_limit() { detail::thread_limit() = previous_; }
    scoped_limit(const scoped_limit&) = delete;
    scoped_limit& operator=(const scoped_limit&) = delete;

private:
    level previous_;
};

namespace detail {
#if VITA_ISA_DISPATCH
template <class Kernel>
__attribute__((target("avx2,fma"))) void run_avx2(Kernel& kernel)
{
    kernel();
}
template <class Kernel>
__attribute__((target("avx2,fma,avx512f,avx512vl,avx512dq,avx512bw"))) void run_avx512(Kernel& kernel)
{
    kernel();
}
#endif
template <class Kernel>
void run_baseline(Kernel& kernel)
{
    kernel();
}
}  // namespace detail

/// Calls `kernel()` (no arguments, result discarded) compiled for `active()`.
template <class Kernel>
void run(Kernel&& kernel)
{
#if VITA_ISA_DISPATCH
    switch (active()) {
    case level::avx512: detail::run_avx512(kernel); return;
    case level::avx2: detail::run_avx2(kernel); return;
    case level::baseline: break;
    }
#endif
    detail::run_baseline(kernel);
}

}  // namespace vita::isa
