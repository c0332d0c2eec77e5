#pragma once
/// @file
/// Numerically stable scalar functions shared by the host backends.

#include <cmath>

namespace vita::backend::scalar_math {

/// σ(x) = 1 / (1 + e^{−x}), evaluated without overflow: e^{min(x,0)} / (1 + e^{−|x|}).
template <class T>
T sigmoid(T x)
{
    const T e = std::exp(-std::abs(x));
    return x >= T(0) ? T(1) / (T(1) + e) : e / (T(1) + e);
}

/// log σ(x) = min(x, 0) − log1p(e^{−|x|}): exact for |x| large, no overflow.
template <class T>
T log_sigmoid(T x)
{
    return std::min(x, T(0)) - std::log1p(std::exp(-std::abs(x)));
}

/// −1, 0 or +1.
template <class T>
T sign(T x)
{
    return static_cast<T>((T(0) < x) - (x < T(0)));
}

}  // namespace vita::backend::scalar_math
