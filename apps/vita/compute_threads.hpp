#pragma once
// The threads a LibTorch command computes with, for its log: LibTorch's intra-op threads
// (`--threads`) and OpenBLAS's pool, which its matrix products use and which vita sets to one
// thread unless OPENBLAS_NUM_THREADS says otherwise (main.cpp). Timings depend on both, so the
// commands that train print them.
#include <dlfcn.h>

#include <string>

#include <ATen/Parallel.h>

namespace vita::app {

/// "LibTorch 2 (intra-op), OpenBLAS 1", or "..., no OpenBLAS" where LibTorch uses another BLAS.
inline std::string compute_threads()
{
    using count_fn = int (*)();
    // Looked up, not linked: LibTorch may use another BLAS (MKL in the wheels).
    const auto openblas = reinterpret_cast<count_fn>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
    return "LibTorch " + std::to_string(at::get_num_threads()) + " (intra-op), " +
           (openblas ? "OpenBLAS " + std::to_string(openblas()) : std::string("no OpenBLAS"));
}

}  // namespace vita::app
