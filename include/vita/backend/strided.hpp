#pragma once
/// @file
/// Helpers shared by the host-memory backends (Eigen, xtensor): the (outer, n, inner) split of a
/// row-major array around one axis, and axis-wise loops over contiguous buffers. Not part of the
/// public API.

#include <cstdint>
#include <limits>
#include <vector>

#include <vita/backend/primitive_checks.hpp>
#include <vita/core/error.hpp>
#include <vita/core/shape.hpp>

namespace vita::backend::detail {

/// A row-major array seen as (outer, n, inner) around `axis`.
struct axis_split
{
    std::int64_t outer = 1, n = 1, inner = 1;

    axis_split(const shape_t& shape, int axis)
    {
        if (axis < 0 || axis >= static_cast<int>(shape.size()))
            throw shape_error("axis " + std::to_string(axis) + " is out of range for an array of shape " +
                              to_string(shape));
        for (int i = 0; i < axis; ++i)
            outer *= shape[i];
        n = shape[axis];
        for (std::size_t i = axis + 1; i < shape.size(); ++i)
            inner *= shape[i];
    }
};

/// out[o, i] = 1 at the first k minimising in[o, k, i], else 0 (NaN never wins).
template <class T>
void one_hot_argmin(const T* in, T* out, const axis_split& s)
{
    for (std::int64_t o = 0; o < s.outer; ++o)
        for (std::int64_t i = 0; i < s.inner; ++i) {
            const T* p = in + o * s.n * s.inner + i;
            std::int64_t best = 0;
            for (std::int64_t k = 1; k < s.n; ++k)
                if (p[k * s.inner] < p[best * s.inner])
                    best = k;
            T* q = out + o * s.n * s.inner + i;
            for (std::int64_t k = 0; k < s.n; ++k)
                q[k * s.inner] = k == best ? T(1) : T(0);
        }
}

/// Writes `parts[k]` (each of `part_numel` elements, all the same shape) into `out` as slice k of
/// a new axis with split `s` (s.n == parts.size()).
template <class T>
void stack_into(const std::vector<const T*>& parts, T* out, const axis_split& s)
{
    for (std::int64_t k = 0; k < s.n; ++k)
        for (std::int64_t o = 0; o < s.outer; ++o) {
            const T* src = parts[k] + o * s.inner;
            T* dst = out + (o * s.n + k) * s.inner;
            for (std::int64_t i = 0; i < s.inner; ++i)
                dst[i] = src[i];
        }
}

}  // namespace vita::backend::detail
