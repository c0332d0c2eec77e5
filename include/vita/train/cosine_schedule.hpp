#pragma once
/// @file
/// The learning-rate schedule of ViTA's training (paper Sec. IV-B: "AdamW and a cosine annealing
/// scheduler"), stepped per optimiser step, with an optional linear warm-up.

#include <cmath>
#include <cstdint>
#include <string>

#include <vita/core/check.hpp>
#include <vita/core/error.hpp>

namespace vita::train {

/// The factor that multiplies every group's base learning rate at optimiser step t = 0, 1, …:
/// \f[ f(t) = \begin{cases} \dfrac{t + 1}{W} & t < W \\[4pt]
///     r + (1 - r)\,\dfrac{1 + \cos\!\big(\pi\,\min(1, \frac{t - W}{N - W})\big)}{2} & t \ge W \end{cases} \f]
/// with W = `warmup_steps`, N = `total_steps`, r = `final_ratio`: a linear ramp to the base rate
/// over W steps, then half a cosine from the base rate down to r · base at step N, constant after.
///
/// Defaults: no warm-up, r = 0 (PyTorch's `CosineAnnealingLR` with `eta_min = 0`, which the
/// paper's "cosine annealing" names; SAM2's own training configurations anneal to r = 0.1).
/// The warm-up starts at 1/W rather than 0 so that the first step already trains.
///
/// @code
/// vita::train::cosine_schedule s{/*total_steps=*/1000, /*warmup_steps=*/50, /*final_ratio=*/0.1};
/// double lr = base_lr * s(step);
/// @endcode
struct cosine_schedule
{
    std::int64_t total_steps = 1;   ///< N > W: the step at which the factor reaches r
    std::int64_t warmup_steps = 0;  ///< W ≥ 0
    double final_ratio = 0.0;       ///< r ∈ [0, 1]

    void check() const
    {
        check_arg(warmup_steps >= 0, "warmup_steps", "is " + std::to_string(warmup_steps) + " but must be >= 0");
        check_arg(total_steps > warmup_steps, "total_steps",
                  "is " + std::to_string(total_steps) + " but must exceed warmup_steps (" +
                      std::to_string(warmup_steps) + ")");
        check_arg(final_ratio >= 0 && final_ratio <= 1, "final_ratio",
                  "is " + std::to_string(final_ratio) + " but must be in [0, 1]");
    }

    double operator()(std::int64_t step) const
    {
        check();
        check_arg(step >= 0, "step", "is " + std::to_string(step) + " but must be >= 0");
        if (step < warmup_steps)
            return static_cast<double>(step + 1) / static_cast<double>(warmup_steps);
        const double progress =
            std::min(1.0, static_cast<double>(step - warmup_steps) / static_cast<double>(total_steps - warmup_steps));
        constexpr double pi = 3.14159265358979323846;
        return final_ratio + (1.0 - final_ratio) * 0.5 * (1.0 + std::cos(pi * progress));
    }
};

}  // namespace vita::train
