#pragma once
/// @file
/// The scalar backend: plain `float`/`double` values. It offers the element-wise part of the
/// contract (no reductions, no shapes), so that every element-wise policy — fusion, confidence,
/// a loss's per-pixel term — written once with `B::` primitives also runs one pixel at a time.
/// The fused single-pass kernels (e.g. <vita/pipeline/postprocess.hpp>) loop over a tensor's
/// memory and call the same policy objects on scalars: the formula exists once.
///
/// @code
/// float t = vita::fusion::conservative_product{}(0.9f, 0.8f, 0.1f, 0.0f);   // one pixel
/// @endcode

#include <algorithm>
#include <cmath>
#include <type_traits>

#include <vita/backend/backend.hpp>
#include <vita/backend/scalar_math.hpp>
#include <vita/core/shape.hpp>

namespace vita::backend {

/// Element-wise primitives over `float` and `double`.
struct scalar
{
    /// Checked by tests/backend/test_contract.cpp for every value type it serves: deduction skips
    /// the contract check (<vita/backend/contract.hpp>).
    static constexpr bool verified_contract = true;

    /// Only the element-wise part of the contract (values of a fixed shape).
    static constexpr bool elementwise_only = true;

    template <class X>
    using scalar_type = X;

    /// A double constant combined with a float value stays float.
    template <class T, class U>
    using result_t = std::conditional_t<std::is_same_v<T, double> && std::is_arithmetic_v<U>, U, T>;

    template <class T> static shape_t shape(T) { return {}; }
    template <class T> static T eval(T x) { return x; }
    template <class T> static T stop_gradient(T x) { return x; }
    template <class T> static double item(T x) { return static_cast<double>(x); }
    template <class T> static bool all_finite(T x) { return std::isfinite(x); }
    template <class T> static T full_like(T, double v) { return static_cast<T>(v); }

    template <class T> static T neg(T x) { return -x; }
    template <class T> static T exp(T x) { return std::exp(x); }
    template <class T> static T log(T x) { return std::log(x); }
    template <class T> static T log1p(T x) { return std::log1p(x); }
    template <class T> static T abs(T x) { return std::abs(x); }
    template <class T> static T sqrt(T x) { return std::sqrt(x); }
    template <class T> static T square(T x) { return x * x; }
    template <class T> static T sigmoid(T x) { return scalar_math::sigmoid(x); }
    template <class T> static T log_sigmoid(T x) { return scalar_math::log_sigmoid(x); }
    template <class T> static T sign(T x) { return scalar_math::sign(x); }
    template <class T> static T pow(T x, double p) { return std::pow(x, static_cast<T>(p)); }
    template <class T> static T clamp(T x, double lo, double hi) { return std::min(std::max(x, static_cast<T>(lo)), static_cast<T>(hi)); }

    template <class T, class U> static auto add(T a, U b) { using R = result_t<T, U>; return R(a) + R(b); }
    template <class T, class U> static auto sub(T a, U b) { using R = result_t<T, U>; return R(a) - R(b); }
    template <class T, class U> static auto mul(T a, U b) { using R = result_t<T, U>; return R(a) * R(b); }
    template <class T, class U> static auto div(T a, U b) { using R = result_t<T, U>; return R(a) / R(b); }
    template <class T, class U> static auto maximum(T a, U b) { using R = result_t<T, U>; return std::max(R(a), R(b)); }
    template <class T, class U> static auto minimum(T a, U b) { using R = result_t<T, U>; return std::min(R(a), R(b)); }

    template <class T> static T greater(T x, double s) { return x > static_cast<T>(s) ? T(1) : T(0); }
    template <class T> static T equal(T x, double s) { return x == static_cast<T>(s) ? T(1) : T(0); }
    template <class M, class T> static T where(M mask, T a, T b) { return mask != M(0) ? a : b; }
};

}  // namespace vita::backend

namespace vita {

template <class T>
struct backend_for<T, std::enable_if_t<std::is_floating_point_v<T>>>
{
    using type = backend::scalar;
};

}  // namespace vita
