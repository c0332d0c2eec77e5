#pragma once
/// @file
/// A 3-vector of doubles with the few operations the geometry needs (dot, cross, norm).
/// Geometry reductions run in double whatever the element type of the depth map, so that sums
/// over a few hundred thousand pixels keep their precision.

#include <cmath>

namespace vita::geometry {

/// A point or direction in the pseudo-3D or camera frame.
struct vec3
{
    double x = 0, y = 0, z = 0;
};

inline vec3 operator+(const vec3& a, const vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline vec3 operator-(const vec3& a, const vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline vec3 operator*(double s, const vec3& a) { return {s * a.x, s * a.y, s * a.z}; }
inline double dot(const vec3& a, const vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline vec3 cross(const vec3& a, const vec3& b)
{
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double squared_norm(const vec3& a) { return dot(a, a); }
inline double norm(const vec3& a) { return std::sqrt(dot(a, a)); }

}  // namespace vita::geometry
