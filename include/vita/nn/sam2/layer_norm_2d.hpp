#pragma once
/// @file
/// LayerNorm over the channel dimension of an NCHW map (official `sam2_utils.py: LayerNorm2d`).

#include <cstdint>

#include <torch/torch.h>

namespace vita::nn::sam2 {

/// Options of `LayerNorm2d`: `LayerNorm2dOptions(64).eps(1e-6)`.
struct LayerNorm2dOptions
{
    /* implicit */ LayerNorm2dOptions(std::int64_t num_channels) : num_channels_(num_channels) {}
    TORCH_ARG(std::int64_t, num_channels);  ///< C; fixed at construction
    TORCH_ARG(double, eps) = 1e-6;          ///< the official default (not torch's 1e-5)
};

/// Per-pixel LayerNorm over channels:
/// \f[ y_{bchw} = \gamma_c\,\frac{x_{bchw}-\mu_{bhw}}{\sqrt{\sigma^2_{bhw}+\epsilon}} + \beta_c, \f]
/// with the mean and the biased variance taken over C. Not GroupNorm(1), which normalises over C·H·W.
///
/// Shapes: x (B, C, H, W) → (B, C, H, W). Parameters `weight` (C) = 1 and `bias` (C) = 0.
///
/// @code
/// vita::nn::sam2::LayerNorm2d norm(64);
/// auto y = norm(torch::randn({1, 64, 8, 8}));
/// @endcode
class LayerNorm2dImpl : public torch::nn::Cloneable<LayerNorm2dImpl>
{
public:
    explicit LayerNorm2dImpl(const LayerNorm2dOptions& options) : options(options) { reset(); }

    void reset() override
    {
        weight = register_parameter("weight", torch::ones({options.num_channels()}));
        bias = register_parameter("bias", torch::zeros({options.num_channels()}));
    }

    torch::Tensor forward(const torch::Tensor& x)
    {
        const auto u = x.mean(1, /*keepdim=*/true);
        const auto d = x - u;
        const auto s = d.pow(2).mean(1, /*keepdim=*/true);
        const auto y = d / torch::sqrt(s + options.eps());
        return weight.view({-1, 1, 1}) * y + bias.view({-1, 1, 1});
    }

    LayerNorm2dOptions options;
    torch::Tensor weight;
    torch::Tensor bias;
};
TORCH_MODULE(LayerNorm2d);

}  // namespace vita::nn::sam2
