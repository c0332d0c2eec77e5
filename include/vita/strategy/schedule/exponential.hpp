#pragma once
/// @file
/// Exponential decay with a floor.

#include <algorithm>
#include <cmath>

#include <vita/core/check.hpp>

namespace vita::strategy::schedule {

/// \f$T(t) = \max(T_{floor},\; T_0\,r^{t})\f$ for step (or epoch) t ≥ 0.
///
/// Parameters: `t0` = 1 (> 0), `rate` = 0.95 in (0, 1], `floor` = 1e-3 (≥ 0).
/// @code
/// vita::strategy::schedule::exponential s{1.0, 0.9, 1e-3};
/// double t = s(epoch);
/// @endcode
struct exponential
{
    double t0 = 1.0;
    double rate = 0.95;
    double floor = 1e-3;

    double operator()(double step) const
    {
        check_greater(t0, 0.0, "t0");
        check_arg(rate > 0.0 && rate <= 1.0, "rate", "must be in (0, 1]");
        check_at_least(floor, 0.0, "floor");
        check_at_least(step, 0.0, "step");
        return std::max(floor, t0 * std::pow(rate, step));
    }
};

}  // namespace vita::strategy::schedule
