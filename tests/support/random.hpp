#pragma once
// The seed of every random test input: VITA_TEST_SEED from the environment, else a fixed value,
// so a failure can be replayed exactly.
#include <cstdlib>
#include <random>
#include <vector>

namespace vita::test {

inline unsigned seed()
{
    static const unsigned s = [] {
        const char* env = std::getenv("VITA_TEST_SEED");
        return env ? static_cast<unsigned>(std::strtoul(env, nullptr, 10)) : 20261213u;
    }();
    return s;
}

/// A generator seeded from seed() and a per-test salt.
inline std::mt19937_64 rng(unsigned salt = 0) { return std::mt19937_64(seed() * 7919u + salt); }

/// n values uniform in [lo, hi).
template <class T>
std::vector<T> uniform(std::size_t n, double lo, double hi, unsigned salt = 0)
{
    auto g = rng(salt);
    std::uniform_real_distribution<double> d(lo, hi);
    std::vector<T> v(n);
    for (auto& x : v)
        x = static_cast<T>(d(g));
    return v;
}

/// n values in {0, 1} with P(1) = p.
template <class T>
std::vector<T> bernoulli(std::size_t n, double p, unsigned salt = 0)
{
    auto g = rng(salt);
    std::bernoulli_distribution d(p);
    std::vector<T> v(n);
    for (auto& x : v)
        x = d(g) ? T(1) : T(0);
    return v;
}

}  // namespace vita::test
