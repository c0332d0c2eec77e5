#pragma once
/// @file
/// bfloat16 autocast on CUDA for the forward pass of a training step, over the autocast API of
/// LibTorch 1.13 to 2.x (renamed in 2.4).

#include <ATen/autocast_mode.h>
#include <torch/version.h>

namespace vita::nn::training {

/// While alive and `enabled`, CUDA operations that autocast covers (matmuls, convolutions) run in
/// bfloat16; the previous state is restored and the cast cache cleared at destruction.
class CudaBf16Autocast
{
public:
    explicit CudaBf16Autocast(bool enabled) : enabled_(enabled)
    {
        if (!enabled_)
            return;
#if TORCH_VERSION_MAJOR > 2 || (TORCH_VERSION_MAJOR == 2 && TORCH_VERSION_MINOR >= 4)
        previous_ = at::autocast::is_autocast_enabled(at::kCUDA);
        previous_dtype_ = at::autocast::get_autocast_dtype(at::kCUDA);
        at::autocast::set_autocast_dtype(at::kCUDA, at::kBFloat16);
        at::autocast::set_autocast_enabled(at::kCUDA, true);
#else
        previous_ = at::autocast::is_enabled();
        previous_dtype_ = at::autocast::get_autocast_gpu_dtype();
        at::autocast::set_autocast_gpu_dtype(at::kBFloat16);
        at::autocast::set_enabled(true);
#endif
    }
    ~CudaBf16Autocast()
    {
        if (!enabled_)
            return;
#if TORCH_VERSION_MAJOR > 2 || (TORCH_VERSION_MAJOR == 2 && TORCH_VERSION_MINOR >= 4)
        at::autocast::set_autocast_enabled(at::kCUDA, previous_);
        at::autocast::set_autocast_dtype(at::kCUDA, previous_dtype_);
#else
        at::autocast::set_enabled(previous_);
        at::autocast::set_autocast_gpu_dtype(previous_dtype_);
#endif
        at::autocast::clear_cache();
    }
    CudaBf16Autocast(const CudaBf16Autocast&) = delete;
    CudaBf16Autocast& operator=(const CudaBf16Autocast&) = delete;

private:
    bool enabled_;
    bool previous_ = false;
    at::ScalarType previous_dtype_ = at::kHalf;
};

}  // namespace vita::nn::training
