#pragma once
// The one tolerance table of the test suite: relative error allowed when comparing a backend's
// result with a reference computed in double.
#include <cmath>
#include <string>
#include <type_traits>
#include <vector>

#include <catch2/catch.hpp>

namespace vita::test {

template <class T>
constexpr double tolerance()
{
    return std::is_same_v<T, float> ? 1e-5 : 1e-12;
}

/// |a − b| ≤ tol · max(1, |b|) element by element, with a message naming the first mismatch.
inline void require_all_close(const std::vector<double>& a, const std::vector<double>& b, double tol,
                              const std::string& what = "")
{
    REQUIRE(a.size() == b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
        const double scale = std::max(1.0, std::abs(b[i]));
        if (!(std::abs(a[i] - b[i]) <= tol * scale)) {
            INFO(what << ": element " << i << " is " << a[i] << " but expected " << b[i] << " (tolerance " << tol
                      << ")");
            REQUIRE(std::abs(a[i] - b[i]) <= tol * scale);
        }
    }
}

}  // namespace vita::test
