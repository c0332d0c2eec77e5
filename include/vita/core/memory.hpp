#pragma once
/// @file
/// Process-wide allocator tuning for programs that build vita's arrays at image size, and scratch
/// buffers that skip the zero-filling of `std::vector`.
///
/// glibc serves every block above its mmap threshold (128 KiB, raised dynamically up to 32 MiB)
/// with mmap and gives it back with munmap on free, so each fresh array of a 512×512 image pays its
/// page faults again. The backends evaluate every primitive into a new array, and a model's
/// activations are new tensors: measured here, the page faults make the PDT loss's value and
/// gradient on Eigen 4× slower, the SAM2 base+ encoder more than 2× slower, and cost a third of the
/// pseudo-labeller's time. A header-only library must not change a process's allocator behind its
/// back, so applications call this once at start-up (vita's own program and benchmarks do).
///
/// @code
/// int main() { vita::keep_large_allocations_in_heap(); ... }
/// @endcode

#include <cstddef>
#include <memory>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace vita {

/// Raises glibc's mmap and trim thresholds so that freed image-sized blocks are reused from the
/// heap. Defaults: blocks up to 256 MiB stay in the heap; the heap is trimmed above 512 MiB free.
/// Returns false (and does nothing) where the C library is not glibc.
inline bool keep_large_allocations_in_heap(std::size_t mmap_threshold = std::size_t(256) << 20,
                                           std::size_t trim_threshold = std::size_t(512) << 20)
{
#if defined(__GLIBC__)
    return mallopt(M_MMAP_THRESHOLD, static_cast<int>(mmap_threshold)) == 1 &&
           mallopt(M_TRIM_THRESHOLD, static_cast<int>(trim_threshold)) == 1;
#else
    (void)mmap_threshold;
    (void)trim_threshold;
    return false;
#endif
}

/// An array of `n` default-initialised T (for arithmetic T: indeterminate values, no zero fill;
/// C++20's `std::make_unique_for_overwrite`), for scratch that is written before it is read.
/// A zero fill of the five scratch maps of a 512×512 pseudo-label pass costs as much as its median.
template <class T>
std::unique_ptr<T[]> make_buffer_for_overwrite(std::size_t n)
{
    return std::unique_ptr<T[]>(new T[n]);
}

}  // namespace vita
