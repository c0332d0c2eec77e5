#pragma once
// The subcommands that need LibTorch (cmd_torch_*.cpp). They are built into a module of their
// own (vita-torch-commands.so, see CMakeLists.txt) that `vita` loads only when one of them is run,
// so that every other command starts without loading LibTorch and the ~150 libraries it brings.
// This table is what `vita --help` lists without loading the module; each cmd_torch_*.cpp takes
// its one-line description from here, and main() checks on loading that the module registered
// every name listed.
#include <cstddef>
#include <string>

namespace vita::app {

struct torch_command
{
    const char* name;
    const char* description;
};

inline constexpr torch_command torch_commands[] = {
    {"diversity", "Fig. 4: token maps and inter-token variance of models trained with different strategies (PDT, "
                  "WTA, aMCL), and the variance near label boundaries vs elsewhere"},
    {"eval", "evaluate a ViTA model file: IoU/precision/recall at 0.5, PR curves and AP per domain, for T and for P "
             "alone"},
    {"infer", "run a ViTA model file on a folder of images: P, C, R_slope, R_elev, T per image and a colour panel"},
    {"model", "the ViTA model: parameter counts of a configuration, model files"},
    {"sam2", "single-image SAM2 on the official checkpoints: features and masks"},
    {"train", "train a ViTA variant (AdamW, component-wise learning rates, cosine schedule, SAM2's augmentation)"},
};

/// The description of the torch command `name` in the table above ("" if it is not listed).
inline std::string torch_command_description(const std::string& name)
{
    for (const auto& c : torch_commands)
        if (name == c.name)
            return c.description;
    return "";
}

}  // namespace vita::app
