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
/// Time on one 512×512 map: docs/performance.md ("Geometric pseudo-labels").

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <vector>

#include <vita/config.hpp>
#include <vita/core/isa.hpp>

namespace vita::geometry {

namespace detail {
/// Bucket of a positive value: the 12 bits after the sign bit of its float pattern (exponent and
/// 3 mantissa bits), monotone in the value, so buckets partition the sorted order.
template <class T>
inline std::uint32_t median_bucket(T value)
{
    const float f = static_cast<float>(value);
    std::uint32_t bits;
    std::memcpy(&bits, &f, sizeof bits);
    return (bits >> 19) & 0xfffu;
}
}  // namespace detail

/// Lower median of `values[i]` over the i with `values[i] > 0` (n entries); 0 if there is none.
/// Values must be finite; non-positive entries are ignored (they mark invalid pixels).
///
/// The histogram pass works in blocks: a vectorised loop computes the blocks' bucket indices
/// (invalid values go to a spare bucket), then a scalar loop counts them, spread over `ways`
/// histograms: neighbouring pixels of a smooth map fall into one bucket, and with a single
/// histogram each increment would wait for the previous one to reach memory.
template <class T>
double lower_median_of_positive(const T* values, std::size_t n)
{
    constexpr std::size_t buckets = 4096, ways = 4, stride = buckets + 1;  // + the spare bucket
    std::vector<std::uint32_t> histograms(ways * stride);
    std::uint32_t* const h = histograms.data();
    constexpr std::size_t run = 256;
    std::array<std::uint16_t, run> index;
    for (std::size_t b0 = 0; b0 < n; b0 += run) {
        const std::size_t len = std::min(run, n - b0);
        isa::run([&]() VITA_INLINE_LAMBDA {
            const T* __restrict in = values + b0;
            std::uint16_t* __restrict out = index.data();
            for (std::size_t j = 0; j < len; ++j)
                out[j] = static_cast<std::uint16_t>(in[j] > 0 ? detail::median_bucket(in[j]) : buckets);
        });
        std::size_t j = 0;
        for (; j + ways <= len; j += ways)
            for (std::size_t w = 0; w < ways; ++w)
                ++h[w * stride + index[j + w]];
        for (; j < len; ++j)
            ++h[index[j]];
    }
    std::array<std::uint32_t, buckets> histogram{};
    std::size_t count = 0;
    for (std::size_t b = 0; b < buckets; ++b) {
        for (std::size_t j = 0; j < ways; ++j)
            histogram[b] += h[j * stride + b];
        count += histogram[b];
    }
    if (count == 0)
        return 0.0;
    std::size_t k = (count - 1) / 2;  // rank of the lower median among the positive values
    std::uint32_t bucket = 0;
    while (k >= histogram[bucket]) {
        k -= histogram[bucket];
        ++bucket;
    }
    // The bucket's members, compacted without a branch (every value is written, the index advances
    // on a match), in blocks; a vectorised test skips the blocks without a member, which in a depth
    // map (the median's bucket holds a band of rows) are most of them.
    std::vector<T> members(histogram[bucket] + std::size_t(1));
    const auto member = [bucket](T v) { return std::uint32_t((v > 0) & (detail::median_bucket(v) == bucket)); };
    constexpr std::size_t block = 64;
    std::size_t m = 0;
    isa::run([&]() VITA_INLINE_LAMBDA {
        for (std::size_t b0 = 0; b0 < n; b0 += block) {
            const std::size_t len = std::min(block, n - b0);
            const T* __restrict in = values + b0;
            std::uint32_t any = 0;
            for (std::size_t j = 0; j < len; ++j)
                any |= member(in[j]);
            if (any == 0)
                continue;
            for (std::size_t j = 0; j < len; ++j) {
                members[m] = in[j];
                m += member(in[j]);
            }
        }
    });
    VITA_ASSERT(m == histogram[bucket] && k < m);
    std::nth_element(members.begin(), members.begin() + static_cast<std::ptrdiff_t>(k), members.begin() + static_cast<std::ptrdiff_t>(m));
    return static_cast<double>(members[k]);
}

}  // namespace vita::geometry
