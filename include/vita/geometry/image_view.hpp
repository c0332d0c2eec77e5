#pragma once
/// @file
/// Non-owning and owning single-channel images over contiguous row-major host memory: the
/// storage the per-pixel geometry kernels run on (fused loops, no backend in the inner loop).
///
/// @code
/// std::vector<float> depth(H * W);
/// vita::geometry::image_view<const float> view{depth.data(), H, W};   // view(r, c) == depth[r * W + c]
/// @endcode

#include <cstdint>
#include <vector>

namespace vita::geometry {

/// A (rows, cols) row-major view of `data`; `T` may be const. The view never owns the memory.
template <class T>
struct image_view
{
    T* data = nullptr;
    std::int64_t rows = 0;
    std::int64_t cols = 0;

    T& operator()(std::int64_t r, std::int64_t c) const { return data[r * cols + c]; }
    std::int64_t size() const { return rows * cols; }
};

/// An owning (rows, cols) row-major image.
template <class T>
struct image
{
    std::int64_t rows = 0;
    std::int64_t cols = 0;
    std::vector<T> values;

    image() = default;
    image(std::int64_t r, std::int64_t c, T fill = T{})
        : rows(r), cols(c), values(static_cast<std::size_t>(r * c), fill)
    {
    }

    image_view<const T> view() const { return {values.data(), rows, cols}; }
    image_view<T> view() { return {values.data(), rows, cols}; }
    T& operator()(std::int64_t r, std::int64_t c) { return values[static_cast<std::size_t>(r * cols + c)]; }
    const T& operator()(std::int64_t r, std::int64_t c) const
    {
        return values[static_cast<std::size_t>(r * cols + c)];
    }
};

}  // namespace vita::geometry
