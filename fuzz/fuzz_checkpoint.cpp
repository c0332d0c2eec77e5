// libFuzzer target: torch.save files — the zip archive (vita/nn/checkpoint/archive.hpp), the
// unpickler of data.pkl and the storage records (load.hpp), through load_checkpoint. Every tensor
// that comes back is read in full, so a view that reaches outside its record is an ASan report.
#include "fuzz_support.hpp"

#include <vita/nn/checkpoint/load.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const auto path = vita::fuzz::write_input(data, size, "input.pt");
    vita::fuzz::expect_vita_errors_only([&] {
        const auto tensors = vita::nn::checkpoint::load_checkpoint(path);
        for (const auto& item : tensors)
            (void)item.value().contiguous();
    });
    return 0;
}
