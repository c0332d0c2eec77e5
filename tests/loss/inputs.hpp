#pragma once
// The inputs the loss tests share: one (B, K, H, W) layout and binary labels with ignored pixels.
#include <vector>

#include "loss/reference.hpp"
#include "support/random.hpp"

namespace vita::test {

/// The layout of the loss tests' logits: 2 images, 3 hypotheses, 5×6 pixels.
inline const ref::dims loss_dims{2, 3, 5, 6};

/// Bernoulli(0.4) labels (B, H, W) of `loss_dims` with one ignored (255) pixel in each image.
template <class T>
std::vector<T> labels_with_ignored(unsigned salt)
{
    const auto& d = loss_dims;
    auto y = bernoulli<T>(d.b * d.pixels(), 0.4, salt);
    y[3] = T(255);
    y[d.pixels() + 7] = T(255);
    return y;
}

/// `v` converted to double, for the reference loops.
template <class T>
std::vector<double> as_double(const std::vector<T>& v)
{
    return std::vector<double>(v.begin(), v.end());
}

}  // namespace vita::test
