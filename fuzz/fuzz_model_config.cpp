// libFuzzer target: the YAML configuration of the model — a `vita --config` file read by the
// program's reader (apps/vita/config_file.hpp: YAML → dotted keys) and turned into a VitaConfig
// (include/vita/nn/vita_model/config.hpp: config_from_key_values and VitaConfig::validate).
#include "fuzz_support.hpp"

#include "config_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const auto path = vita::fuzz::write_input(data, size, "config.yaml");
    vita::fuzz::expect_vita_errors_only([&] { (void)vita::app::read_vita_config({path}); });
    vita::fuzz::expect_vita_errors_only([&] { (void)vita::app::read_vita_config({"a5-vita-cpu", path}); });
    return 0;
}
