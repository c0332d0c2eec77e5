#pragma once
/// @file
/// A 3-vector with the few operations the geometry needs (dot, cross, norm).
///
/// `vec3` (double) carries reductions and the ground plane: sums over a few hundred thousand
/// pixels keep their precision whatever the element type of the depth map. The per-pixel pass
/// runs in the map's own element type (`basic_vec3<float>` for float maps): half the memory
/// traffic, and single-precision square roots and divisions.

#include <cmath>

#include <vita/config.hpp>

namespace vita::geometry {

/// A point or direction in the pseudo-3D or camera frame.
template <class T>
struct basic_vec3
{
    T x = 0, y = 0, z = 0;
};

using vec3 = basic_vec3<double>;

template <class T>
VITA_INLINE basic_vec3<T> operator+(const basic_vec3<T>& a, const basic_vec3<T>& b)
{
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class T>
VITA_INLINE basic_vec3<T> operator-(const basic_vec3<T>& a, const basic_vec3<T>& b)
{
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class T>
VITA_INLINE basic_vec3<T> operator*(T s, const basic_vec3<T>& a)
{
    return {s * a.x, s * a.y, s * a.z};
}
template <class T>
VITA_INLINE T dot(const basic_vec3<T>& a, const basic_vec3<T>& b)
{
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class T>
VITA_INLINE basic_vec3<T> cross(const basic_vec3<T>& a, const basic_vec3<T>& b)
{
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class T>
VITA_INLINE T squared_norm(const basic_vec3<T>& a)
{
    return dot(a, a);
}
template <class T>
VITA_INLINE T norm(const basic_vec3<T>& a)
{
    return std::sqrt(dot(a, a));
}
/// `a` with its components converted to `T`.
template <class T, class U>
VITA_INLINE basic_vec3<T> vec3_cast(const basic_vec3<U>& a)
{
    return {static_cast<T>(a.x), static_cast<T>(a.y), static_cast<T>(a.z)};
}

}  // namespace vita::geometry
