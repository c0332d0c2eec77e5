#pragma once
/// @file
/// Linear interpolation from a start to an end value over a number of steps.

#include <algorithm>

#include <vita/core/check.hpp>

namespace vita::strategy::schedule {

/// \f$T(t) = \max\big(T_{floor},\; T_0 + (T_1 - T_0)\,\min(t/N, 1)\big)\f$: from `start` to `end`
/// over `steps`, then constant, never below `floor`.
///
/// Parameters: `start` = 1, `end` = 0.01, `steps` = 10 (> 0), `floor` = 0 (≥ 0). A schedule that
/// reaches T = 0 is fine for `amcl`, which then trains as hard WTA.
/// @code
/// vita::strategy::schedule::linear s{1.0, 0.0, 10, /*floor=*/1e-3};
/// @endcode
struct linear
{
    double start = 1.0;
    double end = 0.01;
    double steps = 10.0;
    double floor = 0.0;

    double operator()(double step) const
    {
        check_greater(steps, 0.0, "steps");
        check_at_least(floor, 0.0, "floor");
        check_at_least(step, 0.0, "step");
        return std::max(floor, start + (end - start) * std::min(step / steps, 1.0));
    }
};

}  // namespace vita::strategy::schedule
