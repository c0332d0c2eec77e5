// vita model: the ViTA model's configurations and files.
//   vita model info --config C [--image-size S] [--json] [--list]
//   vita model init --config C [--image-size S] [--init sam2.pt] --out M.pt
// C is a built-in preset (a1-genie ... a5-vita, and the -cpu twins) or a YAML file of the keys
// of <vita/nn/vita_model/config.hpp> (examples/ablations/*.yaml), possibly several layered
// (config_file.hpp).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include <vita/core/error.hpp>
#include <vita/nn/vita_model/checkpoint.hpp>
#include <vita/nn/vita_model/config.hpp>
#include <vita/nn/vita_model/parameters.hpp>
#include <vita/nn/vita_model/vita_model.hpp>
#include <vita/nn/checkpoint/load.hpp>

#include "commands.hpp"
#include "config_file.hpp"
#include "numeric_option.hpp"
#include "registry.hpp"

namespace vita::app {
namespace {

namespace vn = nn::vita_model;

struct model_run
{
    std::vector<std::string> config;
    std::int64_t image_size = 0;  // 0: the configuration's
    bool json = false;
    bool list = false;
    std::string init;
    std::string out;
};

vn::VitaConfig resolve(const model_run& run)
{
    auto c = read_vita_config(run.config);
    if (run.image_size > 0) {
        c.model.image_size(run.image_size);
        c.validate("--image-size");
    }
    return c;
}

std::string millions(std::int64_t n)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2fM", std::round(static_cast<double>(n) / 1e4) / 100);
    return buf;
}

void info(const model_run& run)
{
    if (run.list) {
        for (const auto& n : vn::preset_names())
            std::printf("%s\n", n.c_str());
        return;
    }
    const auto config = resolve(run);
    vn::VitaModel model(config.model);
    const auto rows = vn::parameter_counts(*model);
    const auto total = vn::inference_parameters(*model);
    const bool paper_setting = config.encoder == nn::sam2::model_size::base_plus && config.model.image_size() == 512;
    const auto& m = config.model;
    if (run.json) {
        nlohmann::json j;
        j["name"] = config.name;
        nlohmann::json cfg = nlohmann::json::object();
        for (const auto& [k, v] : vn::to_key_values(config))
            cfg[k] = v;
        j["config"] = cfg;
        for (const auto& r : rows)
            j["parameters"][r.component] = r.count;
        j["inference_parameters"] = total;
        j["inference_parameters_rounded"] = millions(total);
        if (paper_setting)
            j["paper_table_iv"] = {{"SAM2 (Hiera-B+)", "69.14M"}, {"GeNIE", "72.92M"}, {"ViTA", "73.20M"}};
        std::printf("%s\n", j.dump(2).c_str());
        return;
    }
    std::printf("%s: SAM2.1 Hiera-%s at %lldx%lld, N_p = %lld, K_s = %lld, K_g = %lld, CMT %s, aux depth %s\n",
                config.name.c_str(), nn::sam2::to_string(config.encoder).c_str(),
                static_cast<long long>(m.image_size()), static_cast<long long>(m.image_size()),
                static_cast<long long>(m.prompt_tokens()), static_cast<long long>(m.semantic_tokens()),
                static_cast<long long>(m.geometric_tokens()), vn::to_string(m.cross_modal()).c_str(),
                m.aux_depth() ? "on (training only)" : "off");
    for (const auto& r : rows)
        std::printf("  %-14s %12lld%s\n", r.component.c_str(), static_cast<long long>(r.count),
                    r.inference ? "" : "  (training only, not counted)");
    std::printf("  %-14s %12lld  = %s\n", "inference", static_cast<long long>(total), millions(total).c_str());
    if (paper_setting) {
        std::printf("paper, Table IV: SAM2 (Hiera-B+) 69.14M, GeNIE 72.92M, ViTA 73.20M\n");
        if (m.semantic_tokens() == 1 && m.geometric_tokens() == 0)
            std::printf("A1 vs GeNIE's 72.92M: this A1 has one mask token and its MLP; 72.92M is what the same decoder "
                        "gives with SAM2's three multimask tokens and MLPs (= a2-su, %s); see docs/nn/vita.md\n",
                        millions(total + 2 * (256 + 139'808)).c_str());
    }
}

void init(const model_run& run)
{
    const auto config = resolve(run);
    torch::manual_seed(0);
    vn::VitaModel model(config.model);
    if (!run.init.empty()) {
        const auto tensors = nn::checkpoint::load_checkpoint(run.init);
        const auto report = vn::init_from_sam2(*model, tensors, "checkpoint '" + run.init + "'");
        std::printf("initialised from %s: %zu SAM2 tensors used, %zu unused, %zu model tensors random\n",
                    run.init.c_str(), report.used.size(), report.unused.size(), report.random.size());
        for (const auto& k : report.used)
            std::printf("  used    %s\n", k.c_str());
        for (const auto& k : report.unused)
            std::printf("  unused  %s\n", k.c_str());
        for (const auto& k : report.random)
            std::printf("  random  %s\n", k.c_str());
    }
    if (const auto dir = std::filesystem::path(run.out).parent_path(); !dir.empty())
        std::filesystem::create_directories(dir);
    vn::save_vita_model(run.out, config, *model);
    std::printf("wrote %s (%s, %s inference parameters)\n", run.out.c_str(), config.name.c_str(),
                millions(vn::inference_parameters(*model)).c_str());
}

void add_config_options(CLI::App& cmd, model_run& run)
{
    cmd.add_option("--config", run.config,
                   "a preset (a1-genie, a2-su, a3-gd, a4-su-gd, a5-vita, each also with -cpu) or a YAML file "
                   "(examples/ablations/); repeat it to layer files over a preset, later keys winning");
    cmd.add_option("--image-size", run.image_size, "network input side S, a multiple of 32 (default: the configuration's)")
        ->check(vita::app::greater_than(0));
}

void add_model(CLI::App& parent)
{
    auto* cmd = parent.add_subcommand("model", command_description("model"));
    cmd->require_subcommand(1);

    auto run_info = std::make_shared<model_run>();
    auto* inf = cmd->add_subcommand("info", "parameter count per component and the inference total of a configuration");
    add_config_options(*inf, *run_info);
    inf->add_flag("--json", run_info->json, "print JSON");
    inf->add_flag("--list", run_info->list, "list the presets");
    inf->callback([run_info] {
        if (!run_info->list && run_info->config.empty())
            throw argument_error("argument '--config' is required (or --list)");
        info(*run_info);
    });

    auto run_init = std::make_shared<model_run>();
    auto* ini = cmd->add_subcommand("init", "write an untrained ViTA model file, random or initialised from SAM2");
    add_config_options(*ini, *run_init);
    ini->get_option("--config")->required();
    ini->add_option("--init", run_init->init, "an official SAM2 checkpoint (sam2.1_hiera_*.pt) to initialise from")
        ->check(CLI::ExistingFile);
    ini->add_option("--out", run_init->out, "the model file to write")->required();
    ini->callback([run_init] { init(*run_init); });
}

}  // namespace

static const registrar registered_model{"model", &add_model};

}  // namespace vita::app
