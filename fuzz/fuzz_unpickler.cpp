// libFuzzer target: the unpickler alone (vita/nn/checkpoint/unpickler.hpp) on the bytes of a
// data.pkl, without the zip archive around it, so that mutations reach the opcodes directly. The
// storage loader stands in for load.hpp's: a storage of 0 to 4096 elements of its dtype, zeros;
// a larger or negative one is refused as load.hpp refuses a record of the wrong size.
#include "fuzz_support.hpp"

#include <functional>

#include <vita/nn/checkpoint/unpickler.hpp>

namespace {

void touch(const vita::nn::checkpoint::value& v, int depth)
{
    using kind = vita::nn::checkpoint::value::kind;
    if (depth > 64)
        return;
    if (v.is(kind::tensor)) {
        (void)v.as_tensor().contiguous();
    } else if (v.is(kind::list)) {
        for (const auto& e : v.as_list())
            touch(e, depth + 1);
    } else if (v.is(kind::tuple)) {
        for (const auto& e : v.as_tuple())
            touch(e, depth + 1);
    } else if (v.is(kind::dict)) {
        for (const auto& [key, e] : v.as_dict()) {
            touch(key, depth + 1);
            touch(e, depth + 1);
        }
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const vita::nn::checkpoint::storage_loader load = [](const std::string& key, torch::Dtype dtype,
                                                         std::int64_t numel) {
        if (numel < 0 || numel > 4096)
            throw vita::io_error("storage '" + key + "' of " + std::to_string(numel) + " elements refused");
        return torch::zeros({numel}, torch::TensorOptions().dtype(dtype));
    };
    vita::fuzz::expect_vita_errors_only([&] {
        const auto v = vita::nn::checkpoint::unpickle(data, size, load, "fuzz input (data.pkl)");
        touch(v, 0);
    });
    return 0;
}
