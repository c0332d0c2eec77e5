// libFuzzer target: the reader of official SAM2 YAML configs (apps/vita/sam2_config.hpp,
// `vita sam2 --config`), without and with a --size to check against.
#include "fuzz_support.hpp"

#include "sam2_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const auto path = vita::fuzz::write_input(data, size, "sam2.yaml");
    vita::fuzz::expect_vita_errors_only([&] { (void)vita::app::sam2_options_from_yaml(path, std::nullopt); });
    vita::fuzz::expect_vita_errors_only([&] {
        try {
            (void)vita::app::sam2_options_from_yaml(path, 1024);
        } catch (const CLI::ValidationError&) {  // a --size that contradicts the config: the documented usage error
        }
    });
    return 0;
}
