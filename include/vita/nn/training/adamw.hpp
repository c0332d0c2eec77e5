#pragma once
/// @file
/// AdamW over named parameter groups, with its state open for checkpoints.

#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <torch/torch.h>

#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/nn/training/parameter_groups.hpp>

namespace vita::nn::training {

/// Adam's hyper-parameters shared by every group.
struct AdamWOptions
{
    double beta1 = 0.9;
    double beta2 = 0.999;
    double eps = 1e-8;
};

/// AdamW (Loshchilov & Hutter, "Decoupled Weight Decay Regularization", ICLR 2019), exactly as
/// PyTorch's `torch.optim.AdamW` (amsgrad off): for every parameter θ with gradient g at step t,
/// \f[ \theta \leftarrow \theta\,(1 - \eta\lambda),\quad m \leftarrow \beta_1 m + (1-\beta_1) g,\quad
///     v \leftarrow \beta_2 v + (1-\beta_2) g^2,\quad
///     \theta \leftarrow \theta - \frac{\eta}{1-\beta_1^t}\,\frac{m}{\sqrt{v}/\sqrt{1-\beta_2^t} + \epsilon} \f]
/// with η = the group's base rate × `lr_factor`, λ its weight decay. A parameter without a
/// gradient is skipped (its step count does not advance). The moments are plain tensors
/// (`state()`), so a checkpoint stores and restores them exactly; the step counts are per
/// parameter, as PyTorch's.
///
/// Defaults: β = (0.9, 0.999), ε = 1e-8 (PyTorch's).
class AdamW
{
public:
    /// The moments of one parameter.
    struct ParameterState
    {
        std::int64_t step = 0;
        torch::Tensor exp_avg;     ///< m
        torch::Tensor exp_avg_sq;  ///< v
    };

    AdamW(std::vector<ParameterGroup> groups, AdamWOptions options = {})
        : groups_(std::move(groups)), options_(options)
    {
        check_arg(options_.beta1 >= 0 && options_.beta1 < 1, "beta1", "must be in [0, 1)");
        check_arg(options_.beta2 >= 0 && options_.beta2 < 1, "beta2", "must be in [0, 1)");
        check_arg(options_.eps > 0, "eps", "must be > 0");
        for (const auto& g : groups_) {
            check_arg(g.names.size() == g.params.size(), "groups", "must name every parameter");
            for (const auto& name : g.names)
                state_.emplace_back(name, ParameterState{});
        }
    }

    /// Clears every gradient (sets it undefined, as `zero_grad(set_to_none = true)`).
    void zero_grad()
    {
        for (auto& g : groups_)
            for (auto& p : g.params)
                if (p.grad().defined())
                    p.mutable_grad() = torch::Tensor();
    }

    /// One AdamW step with every group's rate multiplied by `lr_factor` (the schedule's value).
    void step(double lr_factor = 1.0)
    {
        check_arg(std::isfinite(lr_factor) && lr_factor >= 0, "lr_factor", "must be finite and >= 0");
        torch::NoGradGuard no_grad;
        std::size_t k = 0;
        for (auto& g : groups_) {
            const double lr = g.lr * lr_factor;
            for (auto& p : g.params) {
                auto& s = state_[k++].second;
                if (!p.grad().defined())
                    continue;
                const auto grad = p.grad();
                if (!s.exp_avg.defined()) {
                    s.exp_avg = torch::zeros_like(p, torch::MemoryFormat::Preserve);
                    s.exp_avg_sq = torch::zeros_like(p, torch::MemoryFormat::Preserve);
                }
                ++s.step;
                p.mul_(1.0 - lr * g.weight_decay);
                s.exp_avg.mul_(options_.beta1).add_(grad, 1.0 - options_.beta1);
                s.exp_avg_sq.mul_(options_.beta2).addcmul_(grad, grad, 1.0 - options_.beta2);
                const double t = static_cast<double>(s.step);
                const double bias1 = 1.0 - std::pow(options_.beta1, t);
                const double bias2 = 1.0 - std::pow(options_.beta2, t);
                const auto denom = (s.exp_avg_sq.sqrt() / std::sqrt(bias2)).add_(options_.eps);
                p.addcdiv_(s.exp_avg, denom, -lr / bias1);
            }
        }
    }

    /// The groups (names, base rates, weight decays, parameters).
    const std::vector<ParameterGroup>& groups() const { return groups_; }
    /// Every parameter's state, in group order, keyed by parameter name.
    std::vector<std::pair<std::string, ParameterState>>& state() { return state_; }
    const std::vector<std::pair<std::string, ParameterState>>& state() const { return state_; }
    const AdamWOptions& options() const { return options_; }

private:
    std::vector<ParameterGroup> groups_;
    AdamWOptions options_;
    std::vector<std::pair<std::string, ParameterState>> state_;
};

}  // namespace vita::nn::training
