#pragma once
/// @file
/// Small maths for the synthetic world: a three-component double vector (world frame: x east,
/// y north, z up; camera frame: x right, y down, z forward, as in OpenCV) and a shaping function.

#include <cmath>

namespace vita::synth {

/// A point or direction in metres (or a linear RGB colour in the renderer).
struct vec3
{
    double x = 0.0;
    double y = 0.0;
    double z = 0.0;
};

constexpr vec3 operator+(vec3 a, vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
constexpr vec3 operator-(vec3 a, vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
constexpr vec3 operator-(vec3 a) { return {-a.x, -a.y, -a.z}; }
constexpr vec3 operator*(vec3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
constexpr vec3 operator*(double s, vec3 a) { return a * s; }
/// Component-wise product (colour times colour).
constexpr vec3 operator*(vec3 a, vec3 b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
constexpr double dot(vec3 a, vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr vec3 cross(vec3 a, vec3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline double length(vec3 a) { return std::sqrt(dot(a, a)); }
/// `a / |a|`; `a` must not be zero.
inline vec3 normalize(vec3 a) { return a * (1.0 / length(a)); }
/// Linear interpolation `a + t (b - a)`.
constexpr vec3 mix(vec3 a, vec3 b, double t) { return a + (b - a) * t; }

/// Cubic smoothstep of x over [0, 1] (clamped): 0 below, 1 above, 3t² − 2t³ between.
constexpr double smoothstep(double x)
{
    const double t = x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x);
    return t * t * (3.0 - 2.0 * t);
}

}  // namespace vita::synth
