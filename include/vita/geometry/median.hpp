#pragma once
/// @file
/// Exact lower median of the positive values of a buffer in linear time (radix pre-selection on
/// the float bit pattern, then `std::nth_element` inside a single bucket).
///
/// The lower median is the ⌊(n − 1)/2⌋-th smallest value: always a value of the data, so
/// multiplying every value by s > 0 multiplies it by s (up to rounding), which is what makes the
/// median scale normalisation of relative depth exactly scale-invariant. `std::nth_element` over
/// all 262,144 pixels of a 512×512 map costs about as much as the whole per-pixel pass; one
/// histogram pass plus a selection inside one of 4,096 buckets costs a fraction of it.

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <vector>

#include <vita/config.hpp>

namespace vita::geometry {

namespace detail {
/// Bucket of a positive value: the 12 bits after the sign bit of its float pattern (exponent and
/// 3 mantissa bits), monotone in the value, so buckets partition the sorted order.
inline std::uint32_t median_bucket(double value)
{
    const float f = static_cast<float>(value);
    std::uint32_t bits;
    std::memcpy(&bits, &f, sizeof bits);
    return (bits >> 19) & 0xfffu;
}
}  // namespace detail

/// Lower median of `values[i]` over the i with `values[i] > 0` (n entries); 0 if there is none.
/// Values must be finite; non-positive entries are ignored (they mark invalid pixels).
template <class T>
double lower_median_of_positive(const T* values, std::size_t n)
{
    std::array<std::uint32_t, 4096> histogram{};
    std::size_t count = 0;
    for (std::size_t i = 0; i < n; ++i)
        if (values[i] > 0) {
            ++histogram[detail::median_bucket(values[i])];
            ++count;
        }
    if (count == 0)
        return 0.0;
    std::size_t k = (count - 1) / 2;  // rank of the lower median among the positive values
    std::uint32_t bucket = 0;
    while (k >= histogram[bucket]) {
        k -= histogram[bucket];
        ++bucket;
    }
    std::vector<T> members;
    members.reserve(histogram[bucket]);
    for (std::size_t i = 0; i < n; ++i)
        if (values[i] > 0 && detail::median_bucket(values[i]) == bucket)
            members.push_back(values[i]);
    VITA_ASSERT(k < members.size());
    std::nth_element(members.begin(), members.begin() + static_cast<std::ptrdiff_t>(k), members.end());
    return static_cast<double>(members[k]);
}

}  // namespace vita::geometry
