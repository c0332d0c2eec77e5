#pragma once
/// @file
/// A temperature (or any scalar) that does not change over training.

#include <vita/core/check.hpp>

namespace vita::strategy::schedule {

/// \f$T(t) = T_0\f$. @code vita::strategy::amcl{vita::strategy::schedule::constant{0.5}(epoch)}; @endcode
struct constant
{
    double value = 1.0;  ///< T_0

    double operator()(double /*step*/) const { return value; }
};

}  // namespace vita::strategy::schedule
