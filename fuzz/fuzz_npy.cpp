// libFuzzer target: vita::io::read_npy (include/vita/io/npy.hpp), read as float and as int64 (the
// two element types the readers of depth maps and label masks ask for).
#include "fuzz_support.hpp"

#include <vita/io/npy.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const auto path = vita::fuzz::write_input(data, size, "input.npy");
    vita::fuzz::expect_vita_errors_only([&] { (void)vita::io::read_npy<float>(path); });
    vita::fuzz::expect_vita_errors_only([&] { (void)vita::io::read_npy<std::int64_t>(path); });
    return 0;
}
