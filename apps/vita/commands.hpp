#pragma once
// The table of the `vita` subcommands. None of them is compiled into the program: they live in
// modules (see CMakeLists.txt), one per set of heavy dependencies, which `vita` loads (dlopen)
// only when a command line names one of their commands, so that `vita --version`, `vita --help`
// and a mistyped command line start without loading OpenCV (whose Debian build brings ~140
// libraries, GDAL among them) or LibTorch (~150 more):
//   module::opencv  vita-opencv-commands.so  cmd_<name>.cpp        image I/O: vita::opencv
//   module::torch   vita-torch-commands.so   cmd_torch_<name>.cpp  vita::torch and vita::opencv
// This table is what `vita --help` lists without loading a module; each cmd_*.cpp takes its
// one-line description from here (command_description), and main() checks on loading a module that
// it registered every command listed for it, and none that is not listed.
#include <string>

namespace vita::app {

/// The module that holds a command (main.cpp maps it to the file's path).
enum class module { opencv, torch };

struct listed_command
{
    const char* name;
    module in;
    const char* description;
};

inline constexpr listed_command commands[] = {
    {"corrupt", module::opencv,
     "The ImageNet-C corruption suite (Hendrycks & Dietterich, ICLR 2019; the paper's GOOSE-val-C, Sec. IV-A):\n"
     "15 corruptions at severities 1-5 with the published parameters, written as OUT/<corruption>/<severity>/<relative path>\n"
     "(JPEG and WebP inputs are written as PNG). Seeded per (image, corruption, severity): the same seed gives the same bytes\n"
     "for any --threads. Resumable: outputs that exist are skipped. Formulas and differences: docs/corruptions.md."},
    {"data", module::opencv, "Dataset tools (vita/data, docs/data.md)"},
    {"diversity", module::torch,
     "Fig. 4: token maps and inter-token variance of models trained with different strategies (PDT, WTA, aMCL), and "
     "the variance near label boundaries vs elsewhere"},
    {"eval", module::torch,
     "evaluate a ViTA model file: IoU/precision/recall at 0.5, PR curves and AP per domain, for T and for P alone"},
    {"infer", module::torch,
     "run a ViTA model file on a folder of images: P, C, R_slope, R_elev, T per image and a colour panel"},
    {"map", module::opencv,
     "a bird's-eye traversability map over a sequence of frames with depth and poses: Nav2 map files, .npy layers,\n"
     "a picture with the robot's path and, against a true grid, IoU/precision/recall per distance (docs/bev.md)"},
    {"model", module::torch, "the ViTA model: parameter counts of a configuration, model files"},
    {"pseudo-labels", module::opencv,
     "Geometric pseudo-labels (ViTA Sec. III-E): slope and elevation risk from depth maps and traversable masks.\n"
     "Writes <stem>_slope, <stem>_elevation (.npy float32 or 16-bit PNG of risk*65535), <stem>_valid.png and,\n"
     "with --preview, <stem>_preview.png. Resumable (existing outputs are skipped), sharded with --shard i/n.\n"
     "Conventions and their reasons: docs/geometry.md."},
    {"sam2", module::torch, "single-image SAM2 on the official checkpoints: features and masks"},
    {"synth", module::opencv,
     "Write a dataset of the procedural off-road world (images, labels, annotators, evaluation labels, teacher depth, "
     "geometry truth)"},
    {"train", module::torch,
     "train a ViTA variant (AdamW, component-wise learning rates, cosine schedule, SAM2's augmentation)"},
};

/// The entry of `name` in the table above (nullptr if it is not listed).
inline const listed_command* find_command(const std::string& name)
{
    for (const auto& c : commands)
        if (name == c.name)
            return &c;
    return nullptr;
}

/// The description of the command `name` in the table above ("" if it is not listed).
inline std::string command_description(const std::string& name)
{
    const listed_command* c = find_command(name);
    return c ? c->description : "";
}

}  // namespace vita::app
