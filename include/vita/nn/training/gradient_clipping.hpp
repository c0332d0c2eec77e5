#pragma once
/// @file
/// Clipping of the global gradient norm, as `torch.nn.utils.clip_grad_norm_`.

#include <cmath>
#include <vector>

#include <torch/torch.h>

#include <vita/nn/training/parameter_groups.hpp>

namespace vita::nn::training {

/// The global L2 norm of the gradients of every parameter in `groups`,
/// \f$\lVert g\rVert = \sqrt{\sum_p \lVert g_p\rVert_2^2}\f$ (in double), with every gradient
/// scaled by `max_norm / (‖g‖ + 1e-6)` when `max_norm` > 0 and ‖g‖ > `max_norm` (PyTorch's
/// `clip_grad_norm_` rule). Parameters without a gradient are skipped; returns 0 when none has one.
/// A non-finite norm is returned as it is and nothing is scaled (the caller stops the step).
///
/// @code
/// const double norm = vita::nn::training::clip_grad_norm(optimizer.groups(), /*max_norm=*/0.1);
/// @endcode
inline double clip_grad_norm(const std::vector<ParameterGroup>& groups, double max_norm)
{
    std::vector<torch::Tensor> grads;
    for (const auto& g : groups)
        for (const auto& p : g.params)
            if (p.grad().defined())
                grads.push_back(p.grad());
    if (grads.empty())
        return 0.0;
    // The squared norms stay on the device and are summed there in double: one host
    // synchronisation per step, not one per parameter tensor.
    std::vector<torch::Tensor> squares;
    squares.reserve(grads.size());
    for (const auto& g : grads)
        squares.push_back(g.to(torch::kFloat64).pow(2).sum());
    const double norm = std::sqrt(torch::stack(squares).sum().item<double>());
    if (max_norm > 0 && norm > max_norm && std::isfinite(norm)) {
        torch::NoGradGuard no_grad;
        const double scale = max_norm / (norm + 1e-6);
        for (auto& g : grads)
            g.mul_(scale);
    }
    return norm;
}

}  // namespace vita::nn::training
