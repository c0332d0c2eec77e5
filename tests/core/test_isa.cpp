// Run-time instruction-set dispatch: the level reported, the thread cap, and a vectorisable kernel
// giving the same values in every copy this CPU can run.
#include <catch2/catch.hpp>

#include <cstring>
#include <vector>

#include <vita/core/isa.hpp>

using vita::isa::level;

TEST_CASE("the active instruction set is the supported one, capped per thread", "[core][isa]")
{
    const level best = vita::isa::supported();
    INFO("this CPU: " << vita::isa::to_string(best));
    CHECK(vita::isa::active() == best);
    {
        const vita::isa::scoped_limit outer{level::avx2};
        CHECK(vita::isa::active() == (best < level::avx2 ? best : level::avx2));
        {
            const vita::isa::scoped_limit inner{level::baseline};
            CHECK(vita::isa::active() == level::baseline);
        }
        CHECK(vita::isa::active() == (best < level::avx2 ? best : level::avx2));
    }
    CHECK(vita::isa::active() == best);
    CHECK(std::strcmp(vita::isa::to_string(level::baseline), "baseline") == 0);
    CHECK(std::strcmp(vita::isa::to_string(level::avx2), "avx2") == 0);
    CHECK(std::strcmp(vita::isa::to_string(level::avx512), "avx512") == 0);
}

TEST_CASE("every copy of a kernel runs it and computes the same values", "[core][isa]")
{
    const std::size_t n = 1003;  // not a multiple of any vector width
    std::vector<float> x(n), reference(n);
    for (std::size_t i = 0; i < n; ++i)
        x[i] = 0.01f * static_cast<float>(i) - 3.f;
    for (std::size_t i = 0; i < n; ++i)
        reference[i] = x[i] * x[i] * 0.5f - x[i] / 3.f;
    for (const level l : {level::baseline, level::avx2, level::avx512}) {
        const vita::isa::scoped_limit limit{l};
        std::vector<float> y(n, -1.f);
        int calls = 0;
        vita::isa::run([&]() VITA_INLINE_LAMBDA {
            ++calls;
            const float* __restrict in = x.data();
            float* __restrict out = y.data();
            for (std::size_t i = 0; i < n; ++i)
                out[i] = in[i] * in[i] * 0.5f - in[i] / 3.f;
        });
        INFO("instruction set " << vita::isa::to_string(vita::isa::active()));
        CHECK(calls == 1);
        for (std::size_t i = 0; i < n; ++i)
            REQUIRE(y[i] == Approx(reference[i]).margin(1e-6));
    }
}
