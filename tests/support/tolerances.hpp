#pragma once
// The one tolerance table of the test suite: the error allowed when comparing a backend's result
// with a reference computed in double. A tolerance `tol` is mixed: |a − b| ≤ tol · max(1, |b|),
// an absolute error of tol where the reference |b| ≤ 1 and a relative error of tol above (numpy's
// allclose with rtol = atol = tol, up to taking the larger instead of the sum). Values near 0 are
// therefore compared absolutely: where a test needs a relative bound on a small value, it says so
// with Approx(b).epsilon(...).
#include <cmath>
#include <string>
#include <type_traits>
#include <vector>

#include <catch2/catch.hpp>

namespace vita::test {

/// The mixed tolerance for element type T: 1e-5 for float, 1e-12 for double.
template <class T>
constexpr double tolerance()
{
    return std::is_same_v<T, float> ? 1e-5 : 1e-12;
}

/// |a − b| ≤ tol · max(1, |b|) element by element (absolute below 1, relative above), with a
/// message naming the first mismatch.
inline void require_all_close(const std::vector<double>& a, const std::vector<double>& b, double tol,
                              const std::string& what = "")
{
    REQUIRE(a.size() == b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
        const double scale = std::max(1.0, std::abs(b[i]));
        if (!(std::abs(a[i] - b[i]) <= tol * scale)) {
            INFO(what << ": element " << i << " is " << a[i] << " but expected " << b[i] << " (allowed: " << tol
                      << " · max(1, |expected|) = " << tol * scale << ")");
            REQUIRE(std::abs(a[i] - b[i]) <= tol * scale);
        }
    }
}

}  // namespace vita::test
