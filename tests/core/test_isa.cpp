// Run-time instruction-set dispatch: the level reported, the thread cap, and a vectorisable kernel
// giving the same values in each copy, one test case per copy; a copy this CPU cannot run is a
// skipped test case (a WARN, and CTest's "Skipped" when run alone), not a second run of a lower one.
#include <catch2/catch.hpp>

#include <cstring>
#include <string>
#include <vector>

#include <vita/core/isa.hpp>

#include "support/isa.hpp"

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

namespace {

// Runs a vectorisable kernel in the copy for `l` and compares it with a scalar reference; on a CPU
// without `l` the test case is skipped, visibly (support/isa.hpp), instead of running a lower copy.
void check_kernel_copy(level l)
{
    if (l > vita::isa::supported()) {
        vita::test::isa_record().skipped["a kernel"].insert(l);
        vita::test::skip_test_case(std::string("the ") + vita::isa::to_string(l) + " copy: this CPU runs up to " +
                                   vita::isa::to_string(vita::isa::supported()));
        return;
    }
    const std::size_t n = 1003;  // not a multiple of any vector width
    std::vector<float> x(n), reference(n);
    for (std::size_t i = 0; i < n; ++i)
        x[i] = 0.01f * static_cast<float>(i) - 3.f;
    for (std::size_t i = 0; i < n; ++i)
        reference[i] = x[i] * x[i] * 0.5f - x[i] / 3.f;
    const vita::isa::scoped_limit limit{l};
    REQUIRE(vita::isa::active() == l);  // the copy that runs is the one asked for
    vita::test::ran("a kernel");
    std::vector<float> y(n, -1.f);
    int calls = 0;
    vita::isa::run([&]() VITA_INLINE_LAMBDA {
        ++calls;
        const float* __restrict in = x.data();
        float* __restrict out = y.data();
        for (std::size_t i = 0; i < n; ++i)
            out[i] = in[i] * in[i] * 0.5f - in[i] / 3.f;
    });
    CHECK(calls == 1);
    for (std::size_t i = 0; i < n; ++i)
        REQUIRE(y[i] == Approx(reference[i]).margin(1e-6));
}

}  // namespace

TEST_CASE("the baseline copy of a kernel runs it and computes the reference values", "[core][isa][baseline]")
{
    check_kernel_copy(level::baseline);
}

TEST_CASE("the avx2 copy of a kernel runs it and computes the reference values", "[core][isa][avx2]")
{
    check_kernel_copy(level::avx2);
}

TEST_CASE("the avx512 copy of a kernel runs it and computes the reference values", "[core][isa][avx512]")
{
    check_kernel_copy(level::avx512);
}
