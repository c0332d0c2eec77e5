// vita infer: a ViTA model file on a folder of images.
//   vita infer --model M.pt --images DIR --out DIR [--batch N] [--device cpu|cuda] [--threads N] [--format npy|png16] [--no-panel]
// Per image <stem>: <stem>_{P,C,T}.npy (and _R_slope, _R_elev with geometric tokens), float32 at
// the image's size, or 16-bit PNGs of value x 65535; and <stem>_panel.png (image, P, C, R_slope,
// R_elev, T in turbo with a colour bar, as Fig. 5). Any image size: the image is resized with its
// aspect kept so that its longer side is the model's input S and padded at the bottom/right with
// the normalised mean (0); the logits of the padded part are cropped before they are resized back
// to the image's size, so the per-image normalisation of C sees the image only.
// With --bev (and --bev-depth, --intrinsics, --mount-height/--mount-pitch): each image's map in a
// robot-centred grid, <stem>_bev.pgm/.yaml (Nav2), <stem>_bev.png and <stem>_bev/ (.npy layers).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <torch/torch.h>

#include <vita/core/error.hpp>
#include <vita/nn/vita_model/checkpoint.hpp>
#include <vita/nn/vita_model/inference.hpp>
#include <vita/nn/vita_model/vita_model.hpp>
#include <vita/cv/colormap.hpp>
#include <vita/cv/image_io.hpp>
#include <vita/cv/panel.hpp>
#include <vita/io/npy.hpp>
#include <vita/nn/sam2/transforms.hpp>

#include "bev_frame.hpp"
#include "commands.hpp"
#include "numeric_option.hpp"
#include "progress.hpp"
#include "registry.hpp"

namespace vita::app {
namespace {

namespace vn = nn::vita_model;

struct infer_run
{
    std::string model;
    std::string images;
    std::string out;
    std::int64_t batch = 1;
    std::string device = "cpu";
    int threads = 0;
    std::string format = "npy";
    bool no_panel = false;
    bev_frame_options bev;  ///< --bev: each image's bird's-eye map (bev_frame.hpp)
};

/// One letterboxed image: the network input and where the image lies in it.
struct letterboxed
{
    std::string stem;
    ::cv::Mat bgr;                // the original image, 8-bit BGR
    torch::Tensor input;          // (3, S, S), normalised
    std::int64_t rows = 0, cols = 0;  // the resized image inside the input
};

letterboxed load(const std::filesystem::path& path, std::int64_t s)
{
    letterboxed l;
    l.stem = path.stem().string();
    l.bgr = ::cv::imread(path.string(), ::cv::IMREAD_COLOR);
    if (l.bgr.empty())
        throw io_error("image '" + path.string() + "' cannot be read (not an image OpenCV decodes)");
    const double scale = static_cast<double>(s) / std::max(l.bgr.rows, l.bgr.cols);
    l.rows = std::clamp<std::int64_t>(std::llround(l.bgr.rows * scale), 1, s);
    l.cols = std::clamp<std::int64_t>(std::llround(l.bgr.cols * scale), 1, s);
    ::cv::Mat rgb, resized;
    ::cv::cvtColor(l.bgr, rgb, ::cv::COLOR_BGR2RGB);
    ::cv::resize(rgb, resized, {static_cast<int>(l.cols), static_cast<int>(l.rows)}, 0, 0,
                 scale < 1 ? ::cv::INTER_AREA : ::cv::INTER_LINEAR);
    auto x = torch::from_blob(resized.data, {l.rows, l.cols, 3}, torch::kUInt8).permute({2, 0, 1}).to(torch::kFloat32) / 255.0;
    const auto mean = torch::tensor({nn::sam2::image_mean[0], nn::sam2::image_mean[1], nn::sam2::image_mean[2]}).view({3, 1, 1});
    const auto stdev = torch::tensor({nn::sam2::image_std[0], nn::sam2::image_std[1], nn::sam2::image_std[2]}).view({3, 1, 1});
    l.input = torch::zeros({3, s, s});
    l.input.slice(1, 0, l.rows).slice(2, 0, l.cols).copy_((x - mean) / stdev);
    return l;
}

std::vector<std::filesystem::path> list_images(const std::string& dir)
{
    if (!std::filesystem::is_directory(dir))
        throw io_error("argument '--images' is '" + dir + "', which is not a folder");
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
        auto ext = e.path().extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
        if (e.is_regular_file() && (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" ||
                                    ext == ".tif" || ext == ".tiff" || ext == ".webp"))
            files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    if (files.empty())
        throw io_error("folder '" + dir + "' holds no image (png, jpg, jpeg, bmp, tif, tiff, webp)");
    return files;
}

/// A vertical turbo colour bar, 1 at the top and 0 at the bottom.
cv::raster<std::uint8_t> colour_bar(std::int64_t rows)
{
    std::vector<float> ramp(static_cast<std::size_t>(rows * 16));
    for (std::int64_t r = 0; r < rows; ++r)
        std::fill_n(ramp.begin() + r * 16, 16, 1.0f - static_cast<float>(r) / static_cast<float>(std::max<std::int64_t>(rows - 1, 1)));
    return cv::colorize(ramp.data(), {rows, 16, 1}, 0.0, 1.0);
}

void write_map(const infer_run& run, const std::string& stem, const char* name, const torch::Tensor& map)
{
    const auto m = map.to(torch::kCPU, torch::kFloat32).contiguous();
    const auto base = (std::filesystem::path(run.out) / (stem + "_" + name)).string();
    if (run.format == "png16") {
        const auto u16 = (m.clamp(0, 1) * 65535.0).round().to(torch::kInt32).contiguous();
        std::vector<std::uint16_t> v(static_cast<std::size_t>(u16.numel()));
        std::copy_n(u16.data_ptr<std::int32_t>(), v.size(), v.begin());
        cv::write_image(base + ".png", v.data(), {m.size(0), m.size(1), 1});
    } else {
        io::write_npy(base + ".npy", m.data_ptr<float>(), {m.size(0), m.size(1)});
    }
}

void infer(const infer_run& run)
{
    if (run.threads > 0)
        torch::set_num_threads(run.threads);
    const torch::Device device(run.device == "cuda" ? torch::kCUDA : torch::kCPU);
    if (device.is_cuda() && !torch::cuda::is_available())
        throw argument_error("argument '--device' is 'cuda' but this LibTorch sees no CUDA device");
    auto [config, model] = vn::load_vita_model(run.model);
    model->eval();
    model->to(device);
    const auto files = list_images(run.images);
    std::filesystem::create_directories(run.out);
    const auto s = config.model.image_size();
    std::fprintf(stderr, "%s: %zu images, input %lldx%lld, %s\n", config.name.c_str(), files.size(),
                 static_cast<long long>(s), static_cast<long long>(s), run.device.c_str());
    progress_bar bar("infer", files.size());
    c10::InferenceMode guard;
    for (std::size_t first = 0; first < files.size(); first += static_cast<std::size_t>(run.batch)) {
        const auto last = std::min(files.size(), first + static_cast<std::size_t>(run.batch));
        std::vector<letterboxed> items;
        std::vector<torch::Tensor> inputs;
        for (auto i = first; i < last; ++i) {
            items.push_back(load(files[i], s));
            inputs.push_back(items.back().input);
        }
        const auto out = model->forward(torch::stack(inputs).to(device));
        for (std::size_t i = 0; i < items.size(); ++i) {
            const auto& it = items[i];
            const auto crop = [&](const torch::Tensor& logits) {
                if (!logits.defined())
                    return torch::Tensor{};
                const auto full = vn::upsample_logits(logits.slice(0, static_cast<std::int64_t>(i), static_cast<std::int64_t>(i) + 1), s, s);
                return full.slice(2, 0, it.rows).slice(3, 0, it.cols).contiguous();
            };
            const vn::VitaOutput one{crop(out.semantic_logits), crop(out.geometric_logits), {}};
            const auto maps = vn::infer(one, it.bgr.rows, it.bgr.cols, config.uncertainty, config.fusion,
                                        config.confidence_alpha);
            write_map(run, it.stem, "P", maps.probability[0]);
            write_map(run, it.stem, "C", maps.confidence[0]);
            write_map(run, it.stem, "T", maps.traversability[0]);
            if (maps.r_slope.defined()) {
                write_map(run, it.stem, "R_slope", maps.r_slope[0]);
                write_map(run, it.stem, "R_elev", maps.r_elev[0]);
            }
            if (run.bev.enabled) {
                const auto host = [](const torch::Tensor& m) {
                    if (!m.defined())
                        return std::vector<float>{};
                    const auto c = m.to(torch::kCPU, torch::kFloat32).contiguous();
                    return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
                };
                write_bev_frame(run.bev, run.out, it.stem, it.bgr.rows, it.bgr.cols, host(maps.traversability[0]),
                                host(maps.confidence[0]), host(maps.r_slope.defined() ? maps.r_slope[0] : torch::Tensor{}),
                                host(maps.r_elev.defined() ? maps.r_elev[0] : torch::Tensor{}));
            }
            if (!run.no_panel) {
                const ::cv::Mat& bgr = it.bgr;
                cv::raster<std::uint8_t> image{{bgr.rows, bgr.cols, 3}, {}};
                const ::cv::Mat cont = bgr.isContinuous() ? bgr : bgr.clone();
                image.values.assign(cont.data, cont.data + cont.total() * 3);
                std::vector<cv::captioned> tiles{{"image", image}};
                const auto tile = [&](const char* caption, const torch::Tensor& map) {
                    const auto m = map.to(torch::kCPU, torch::kFloat32).contiguous();
                    tiles.push_back({caption, cv::colorize(m.data_ptr<float>(), {m.size(0), m.size(1), 1}, 0.0, 1.0)});
                };
                tile("P", maps.probability[0]);
                tile("C", maps.confidence[0]);
                if (maps.r_slope.defined()) {
                    tile("R_slope", maps.r_slope[0]);
                    tile("R_elev", maps.r_elev[0]);
                }
                tile("T", maps.traversability[0]);
                tiles.push_back({"1..0", colour_bar(bgr.rows)});
                cv::write_image((std::filesystem::path(run.out) / (it.stem + "_panel.png")).string(),
                                cv::compose_panel(tiles, std::min(bgr.rows, 384)));
            }
            bar.advance();
        }
    }
}

void add_infer(CLI::App& parent)
{
    auto run = std::make_shared<infer_run>();
    auto* cmd = parent.add_subcommand("infer", command_description("infer"));
    cmd->add_option("--model", run->model, "a ViTA model file (vita model init, or a trained one)")
        ->required()
        ->check(CLI::ExistingFile);
    cmd->add_option("--images", run->images, "folder of images (png, jpg, jpeg, bmp, tif, tiff, webp)")->required();
    cmd->add_option("--out", run->out, "output folder, created if needed")->required();
    cmd->add_option("--batch", run->batch, "images per forward pass")->capture_default_str()
        ->check(vita::app::greater_than(0));
    cmd->add_option("--device", run->device, "cpu or cuda")->capture_default_str()->check(CLI::IsMember({"cpu", "cuda"}));
    cmd->add_option("--threads", run->threads, "CPU threads for LibTorch; 0 keeps LibTorch's default")
        ->capture_default_str()
        ->check(vita::app::at_least(0));
    cmd->add_option("--format", run->format, "npy (float32) or png16 (value x 65535)")
        ->capture_default_str()
        ->check(CLI::IsMember({"npy", "png16"}));
    cmd->add_flag("--no-panel", run->no_panel, "do not write the colour panels");
    add_bev_frame_options(*cmd, run->bev);
    cmd->callback([run] { infer(*run); });
}

}  // namespace

static const registrar registered_infer{"infer", &add_infer};

}  // namespace vita::app
