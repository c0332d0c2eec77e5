#pragma once
/// @file
/// A complete ViTA variant as data: architecture, loss and inference policies; the named presets
/// A1–A5 of the paper's ablation (Table III) and their `-cpu` twins; strict reading from and
/// writing to flat key/value pairs (what the program's YAML reader and the model files use).

#include <algorithm>
#include <cstdint>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <vita/core/error.hpp>
#include <vita/nn/sam2/config.hpp>
#include <vita/nn/vita_model/inference.hpp>
#include <vita/nn/vita_model/loss.hpp>
#include <vita/nn/vita_model/options.hpp>

namespace vita::nn::vita_model {

/// One ViTA variant. `model.trunk()` is always `sam2::hiera_options(encoder)`; `model_options()`
/// returns the model part.
struct VitaConfig
{
    std::string name = "a5-vita";
    sam2::model_size encoder = sam2::model_size::base_plus;
    VitaModelOptions model = vita_model_options(sam2::model_size::base_plus, 512);
    VitaLoss loss{};
    uncertainty_measure uncertainty = uncertainty_measure::variance;
    double confidence_alpha = 0.7;  ///< α of C = 1 − α ũ, in [0, 1]
    fusion_policy fusion = fusion_policy::conservative_product;

    /// Sets the encoder size and keeps `model.trunk()` in step.
    VitaConfig& set_encoder(sam2::model_size size)
    {
        encoder = size;
        model.trunk(sam2::hiera_options(size));
        return *this;
    }

    /// Throws `vita::argument_error` naming `source` and the key of the first impossible value.
    void validate(const std::string& source = "the configuration") const
    {
        const auto fail = [&](const std::string& key, const std::string& what) {
            throw argument_error(source + ": key '" + key + "' " + what);
        };
        try {
            model.check();
        } catch (const argument_error& e) {
            std::string what = e.what();  // "vita: argument 'x' ...": the option is the key of the same name
            for (const char* prefix : {"vita: ", "argument "})
                if (what.rfind(prefix, 0) == 0)
                    what.erase(0, std::string(prefix).size());
            throw argument_error(source + ": key " + what);
        }
        const auto k = model.semantic_tokens();
        if (static_cast<std::int64_t>(loss.perspectives.size()) != k)
            fail("perspectives", "has " + std::to_string(loss.perspectives.size()) +
                                     " perspectives but semantic_tokens is " + std::to_string(k) +
                                     " (one perspective per semantic token)");
        for (std::size_t i = 0; i < loss.perspectives.size(); ++i) {
            const auto& p = loss.perspectives[i];
            const auto key = "perspectives." + std::to_string(i) + ".";
            if (p.focal_alpha > 1)
                fail(key + "focal_alpha", "is " + std::to_string(p.focal_alpha) + " but must be <= 1");
            if (p.focal_gamma < 0 || p.alpha_fp < 0 || p.alpha_fn < 0 || p.focal_weight < 0 || p.tversky_weight < 0)
                fail(key + "*", "has a negative gamma, alpha_fp, alpha_fn or weight");
        }
        if (loss.tversky_eps <= 0)
            fail("tversky_eps", "must be > 0");
        if ((loss.strategy == semantic_strategy::relaxed_wta || loss.strategy == semantic_strategy::amcl) && k < 2)
            fail("strategy", "needs semantic_tokens >= 2");
        if (loss.relaxed_epsilon < 0 || loss.relaxed_epsilon > 1)
            fail("relaxed_epsilon", "must be in [0, 1]");
        if (loss.amcl_temperature <= 0)
            fail("amcl_temperature", "must be > 0");
        for (const auto& [key, v] : {std::pair<const char*, double>{"lambda_geo", loss.lambda_geo},
                                     {"lambda_slope", loss.lambda_slope},
                                     {"lambda_elev", loss.lambda_elev},
                                     {"smooth_l1_beta", loss.smooth_l1_beta}})
            if (v < 0)
                fail(key, "is " + std::to_string(v) + " but must be >= 0");
        if (confidence_alpha < 0 || confidence_alpha > 1)
            fail("confidence_alpha", "must be in [0, 1]");
    }
};

namespace detail {

template <class E>
struct enum_names;
template <>
struct enum_names<sam2::model_size>
{
    static constexpr std::pair<sam2::model_size, const char*> values[] = {{sam2::model_size::tiny, "tiny"},
                                                                          {sam2::model_size::small, "small"},
                                                                          {sam2::model_size::base_plus, "base_plus"},
                                                                          {sam2::model_size::large, "large"}};
};
template <>
struct enum_names<cross_modal>
{
    static constexpr std::pair<cross_modal, const char*> values[] = {
        {cross_modal::joint, "joint"}, {cross_modal::masked, "masked"}, {cross_modal::separate, "separate"}};
};
template <>
struct enum_names<dense_embedding>
{
    static constexpr std::pair<dense_embedding, const char*> values[] = {{dense_embedding::no_mask, "no_mask"},
                                                                         {dense_embedding::learned, "learned"}};
};
template <>
struct enum_names<semantic_strategy>
{
    static constexpr std::pair<semantic_strategy, const char*> values[] = {
        {semantic_strategy::independent, "independent"},
        {semantic_strategy::wta, "wta"},
        {semantic_strategy::relaxed_wta, "relaxed_wta"},
        {semantic_strategy::amcl, "amcl"}};
};
template <>
struct enum_names<uncertainty_measure>
{
    static constexpr std::pair<uncertainty_measure, const char*> values[] = {{uncertainty_measure::variance, "variance"},
                                                                             {uncertainty_measure::stddev, "stddev"},
                                                                             {uncertainty_measure::entropy, "entropy"}};
};
template <>
struct enum_names<fusion_policy>
{
    static constexpr std::pair<fusion_policy, const char*> values[] = {
        {fusion_policy::conservative_product, "conservative_product"},
        {fusion_policy::min_of_factors, "min_of_factors"},
        {fusion_policy::weighted_geometric_mean, "weighted_geometric_mean"},
        {fusion_policy::semantic_only, "semantic_only"}};
};

template <class E>
std::string enum_to_string(E e)
{
    for (const auto& [v, n] : enum_names<E>::values)
        if (v == e)
            return n;
    return "unknown";
}

/// The shortest of 15 or 17 significant digits that reads back as `v`.
inline std::string format_double(double v)
{
    for (int digits : {15, 17}) {
        std::ostringstream s;
        s.precision(digits);
        s << v;
        if (digits == 17 || std::stod(s.str()) == v)
            return s.str();
    }
    return {};
}

/// "1,2,7,2": a list of integers as the configuration writes it.
inline std::string format_list(const std::vector<std::int64_t>& v)
{
    std::string s;
    for (const auto x : v)
        s += (s.empty() ? "" : ",") + std::to_string(x);
    return s;
}

}  // namespace detail

/// The configuration's name for an enum value (e.g. "conservative_product").
template <class E>
std::string to_string(E e)
{
    return detail::enum_to_string(e);
}

/// The built-in presets: a1-genie, a2-su, a3-gd, a4-su-gd, a5-vita (SAM2.1 Hiera-B+ at 512, the
/// paper's setting) and their `-cpu` twins (Hiera-T at 256: the same variant for CPU training).
///
/// | name | N_p | K_s | K_g | CMT | aux | semantic loss | T |
/// |---|---|---|---|---|---|---|---|
/// | a1-genie | 4 | 1 | 0 | – | no | SAM2 mask loss (focal α .25 γ 2 ×20 + Dice ×1) | P (`semantic_only`, C ≡ 1) |
/// | a2-su | 4 | 3 | 0 | – | no | PDT | C·P (`semantic_only`) |
/// | a3-gd | 4 | 1 | 2 | separate | yes | SAM2 mask loss | P·(1 − (R_s+R_e)/2) (`conservative_product`, C ≡ 1) |
/// | a4-su-gd | 4 | 3 | 2 | separate | yes | PDT | C·P·(1 − (R_s+R_e)/2) |
/// | a5-vita | 4 | 3 | 2 | joint | yes | PDT | C·P·(1 − (R_s+R_e)/2) |
inline std::vector<std::string> preset_names()
{
    std::vector<std::string> n;
    for (const char* base : {"a1-genie", "a2-su", "a3-gd", "a4-su-gd", "a5-vita"})
        for (const char* suffix : {"", "-cpu"})
            n.push_back(std::string(base) + suffix);
    return n;
}

/// The preset `name`; std::nullopt when there is none.
inline std::optional<VitaConfig> find_preset(const std::string& name)
{
    std::string base = name;
    const bool cpu = base.size() > 4 && base.compare(base.size() - 4, 4, "-cpu") == 0;
    if (cpu)
        base.resize(base.size() - 4);
    VitaConfig c;
    c.name = name;
    if (cpu) {
        c.set_encoder(sam2::model_size::tiny);
        c.model.image_size(256);
    }
    const bool semantic_uncertainty = base == "a2-su" || base == "a4-su-gd" || base == "a5-vita";
    const bool geometry = base == "a3-gd" || base == "a4-su-gd" || base == "a5-vita";
    if (base != "a1-genie" && !semantic_uncertainty && !geometry)
        return std::nullopt;
    c.model.semantic_tokens(semantic_uncertainty ? 3 : 1).geometric_tokens(geometry ? 2 : 0).aux_depth(geometry);
    // Table III lists the CMT only for A5: A3 and A4 run their token groups in separate passes
    // (A1 and A2 have no geometric tokens, for which `joint` is the only reading).
    c.model.cross_modal(geometry && base != "a5-vita" ? cross_modal::separate : cross_modal::joint);
    if (!semantic_uncertainty) {
        c.loss.perspectives = {sam2_mask_perspective()};
        c.loss.tversky_eps = 0.5;
    }
    c.fusion = geometry ? fusion_policy::conservative_product : fusion_policy::semantic_only;
    return c;
}

/// The preset `name`; throws `vita::argument_error` listing the presets when there is none.
inline VitaConfig preset(const std::string& name)
{
    if (auto c = find_preset(name))
        return *c;
    std::string all;
    for (const auto& n : preset_names())
        all += (all.empty() ? "" : ", ") + n;
    throw argument_error("argument 'config' names no preset: '" + name + "' (expected one of " + all +
                         ", or a YAML file)");
}

/// The configuration as flat key/value pairs, every key that `config_from_key_values` reads
/// (perspectives as `perspectives.<i>.<field>`). Round trip: config_from_key_values(to_key_values(c)) == c.
inline std::vector<std::pair<std::string, std::string>> to_key_values(const VitaConfig& c)
{
    using detail::format_double;
    const auto& m = c.model;
    std::vector<std::pair<std::string, std::string>> kv = {
        {"name", c.name},
        {"encoder", detail::enum_to_string(c.encoder)},
        {"image_size", std::to_string(m.image_size())},
        {"trunk.embed_dim", std::to_string(m.trunk().embed_dim())},
        {"trunk.num_heads", std::to_string(m.trunk().num_heads())},
        {"trunk.stages", detail::format_list(m.trunk().stages())},
        {"trunk.global_att_blocks", detail::format_list(m.trunk().global_att_blocks())},
        {"trunk.window_spec", detail::format_list(m.trunk().window_spec())},
        {"trunk.pos_embed_size", detail::format_list({m.trunk().window_pos_embed_bkg_spatial_size()->at(0),
                                                      m.trunk().window_pos_embed_bkg_spatial_size()->at(1)})},
        {"hidden_dim", std::to_string(m.hidden_dim())},
        {"cmt.depth", std::to_string(m.transformer().depth())},
        {"cmt.num_heads", std::to_string(m.transformer().num_heads())},
        {"cmt.mlp_dim", std::to_string(m.transformer().mlp_dim())},
        {"prompt_tokens", std::to_string(m.prompt_tokens())},
        {"semantic_tokens", std::to_string(m.semantic_tokens())},
        {"geometric_tokens", std::to_string(m.geometric_tokens())},
        {"cross_modal", to_string(m.cross_modal())},
        {"dense_embedding", to_string(m.dense_embedding())},
        {"aux_depth", m.aux_depth() ? "true" : "false"},
        {"aux_depth_channels", std::to_string(m.aux_depth_channels())},
        {"freeze_encoder", m.freeze_encoder() ? "true" : "false"},
        {"strategy", to_string(c.loss.strategy)},
        {"relaxed_epsilon", format_double(c.loss.relaxed_epsilon)},
        {"amcl_temperature", format_double(c.loss.amcl_temperature)},
        {"tversky_eps", format_double(c.loss.tversky_eps)},
        {"lambda_geo", format_double(c.loss.lambda_geo)},
        {"lambda_slope", format_double(c.loss.lambda_slope)},
        {"lambda_elev", format_double(c.loss.lambda_elev)},
        {"smooth_l1_beta", format_double(c.loss.smooth_l1_beta)},
        {"uncertainty", to_string(c.uncertainty)},
        {"confidence_alpha", format_double(c.confidence_alpha)},
        {"fusion", to_string(c.fusion)},
    };
    for (std::size_t i = 0; i < c.loss.perspectives.size(); ++i) {
        const auto& p = c.loss.perspectives[i];
        const auto k = "perspectives." + std::to_string(i) + ".";
        kv.push_back({k + "focal_alpha", format_double(p.focal_alpha)});
        kv.push_back({k + "focal_gamma", format_double(p.focal_gamma)});
        kv.push_back({k + "alpha_fp", format_double(p.alpha_fp)});
        kv.push_back({k + "alpha_fn", format_double(p.alpha_fn)});
        kv.push_back({k + "focal_weight", format_double(p.focal_weight)});
        kv.push_back({k + "tversky_weight", format_double(p.tversky_weight)});
    }
    return kv;
}

/// Reads a configuration from flat key/value pairs (in order); `source` names them in errors
/// (e.g. "config 'a5.yaml'"). Strict: an unknown key, a malformed or impossible value, or a
/// repeated key throws `vita::argument_error` naming `source` and the key. `preset` (first, if
/// present) starts from a preset; otherwise from a5-vita. `encoder` (an official size) sets the
/// whole trunk before the size keys refine it: `trunk.embed_dim`, `trunk.num_heads`, `trunk.stages`,
/// `trunk.global_att_blocks`, `trunk.window_spec`, `trunk.pos_embed_size` (the background position
/// embedding's h, w) (comma-separated integers), `hidden_dim` (D: neck,
/// CMT and token width) and `cmt.depth`, `cmt.num_heads`, `cmt.mlp_dim` — for models smaller than
/// SAM2-T (no SAM2 checkpoint fits them; they train from random initialisation). `perspectives` takes a named set
/// (`pdt`, `sam2_mask`) or indexed fields `perspectives.<i>.<field>` with i = 0..n−1 (unset
/// fields: the neutral perspective focal α 0.5, γ 2, α_FP = α_FN = 1, weights 1). The result is
/// validated (`VitaConfig::validate`).
inline VitaConfig config_from_key_values(const std::vector<std::pair<std::string, std::string>>& kv,
                                         const std::string& source)
{
    const auto fail = [&](const std::string& key, const std::string& value, const std::string& what) -> void {
        throw argument_error(source + ": key '" + key + "' = '" + value + "' " + what);
    };
    VitaConfig c;
    std::map<std::string, int> seen;
    for (const auto& [key, value] : kv)
        if (++seen[key] > 1)
            fail(key, value, "is given twice");
    for (const auto& [key, value] : kv)
        if (key == "preset") {
            const auto p = find_preset(value);
            if (!p)
                fail(key, value, "names no preset (see `vita model info --list`)");
            c = *p;
        }
    // The encoder size sets the whole trunk, so it is applied before the `trunk.*` keys refine it
    // (whatever their order in the file).
    for (const auto& [key, value] : kv)
        if (key == "encoder") {
            auto size = sam2::parse_model_size(value);
            if (!size)
                fail(key, value, "is not a SAM2 size (tiny, small, base_plus, large)");
            c.set_encoder(*size);
        }
    const auto as_int = [&](const std::string& key, const std::string& v) {
        std::size_t used = 0;
        long long x = 0;
        try {
            x = std::stoll(v, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used == 0 || used != v.size())
            fail(key, v, "is not an integer");
        return static_cast<std::int64_t>(x);
    };
    const auto as_double = [&](const std::string& key, const std::string& v) {
        std::size_t used = 0;
        double x = 0;
        try {
            x = std::stod(v, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used == 0 || used != v.size())
            fail(key, v, "is not a number");
        return x;
    };
    const auto as_list = [&](const std::string& key, const std::string& v) {
        std::vector<std::int64_t> out;
        std::string item;
        std::istringstream in(v);
        while (std::getline(in, item, ','))
            out.push_back(as_int(key, item));
        return out;
    };
    const auto as_bool = [&](const std::string& key, const std::string& v) {
        if (v == "true" || v == "1" || v == "yes" || v == "on")
            return true;
        if (v == "false" || v == "0" || v == "no" || v == "off")
            return false;
        fail(key, v, "is not a boolean (true or false)");
        return false;
    };
    const auto as_enum = [&](const std::string& key, const std::string& v, auto e) {
        using E = decltype(e);
        std::string names;
        for (const auto& [value, n] : detail::enum_names<E>::values) {
            if (v == n)
                return value;
            names += (names.empty() ? "" : ", ") + std::string(n);
        }
        fail(key, v, "is not one of " + names);
        return e;
    };
    std::vector<perspective> indexed;
    bool has_indexed = false;
    for (const auto& [key, v] : kv) {
        auto& m = c.model;
        if (key == "preset") {
        } else if (key == "name") {
            c.name = v;
        } else if (key == "encoder") {
        } else if (key == "image_size") {
            m.image_size(as_int(key, v));
        } else if (key == "trunk.embed_dim") {
            m.trunk().embed_dim(as_int(key, v));
        } else if (key == "trunk.num_heads") {
            m.trunk().num_heads(as_int(key, v));
        } else if (key == "trunk.stages") {
            m.trunk().stages(as_list(key, v));
        } else if (key == "trunk.global_att_blocks") {
            m.trunk().global_att_blocks(as_list(key, v));
        } else if (key == "trunk.window_spec") {
            m.trunk().window_spec(as_list(key, v));
        } else if (key == "trunk.pos_embed_size") {
            const auto hw = as_list(key, v);
            if (hw.size() != 2)
                fail(key, v, "must be two integers (height, width)");
            m.trunk().window_pos_embed_bkg_spatial_size({hw[0], hw[1]});
        } else if (key == "hidden_dim") {
            m.hidden_dim(as_int(key, v));
            m.transformer().embedding_dim(m.hidden_dim());
        } else if (key == "cmt.depth") {
            m.transformer().depth(as_int(key, v));
        } else if (key == "cmt.num_heads") {
            m.transformer().num_heads(as_int(key, v));
        } else if (key == "cmt.mlp_dim") {
            m.transformer().mlp_dim(as_int(key, v));
        } else if (key == "prompt_tokens") {
            m.prompt_tokens(as_int(key, v));
        } else if (key == "semantic_tokens") {
            m.semantic_tokens(as_int(key, v));
        } else if (key == "geometric_tokens") {
            m.geometric_tokens(as_int(key, v));
        } else if (key == "cross_modal") {
            m.cross_modal(as_enum(key, v, cross_modal{}));
        } else if (key == "dense_embedding") {
            m.dense_embedding(as_enum(key, v, dense_embedding{}));
        } else if (key == "aux_depth") {
            m.aux_depth(as_bool(key, v));
        } else if (key == "aux_depth_channels") {
            m.aux_depth_channels(as_int(key, v));
        } else if (key == "freeze_encoder") {
            m.freeze_encoder(as_bool(key, v));
        } else if (key == "strategy") {
            c.loss.strategy = as_enum(key, v, semantic_strategy{});
        } else if (key == "relaxed_epsilon") {
            c.loss.relaxed_epsilon = as_double(key, v);
        } else if (key == "amcl_temperature") {
            c.loss.amcl_temperature = as_double(key, v);
        } else if (key == "tversky_eps") {
            c.loss.tversky_eps = as_double(key, v);
        } else if (key == "lambda_geo") {
            c.loss.lambda_geo = as_double(key, v);
        } else if (key == "lambda_slope") {
            c.loss.lambda_slope = as_double(key, v);
        } else if (key == "lambda_elev") {
            c.loss.lambda_elev = as_double(key, v);
        } else if (key == "smooth_l1_beta") {
            c.loss.smooth_l1_beta = as_double(key, v);
        } else if (key == "uncertainty") {
            c.uncertainty = as_enum(key, v, uncertainty_measure{});
        } else if (key == "confidence_alpha") {
            c.confidence_alpha = as_double(key, v);
        } else if (key == "fusion") {
            c.fusion = as_enum(key, v, fusion_policy{});
        } else if (key == "perspectives") {
            if (v == "pdt")
                c.loss.perspectives = pdt_perspectives();
            else if (v == "sam2_mask")
                c.loss.perspectives = {sam2_mask_perspective()};
            else
                fail(key, v, "is not a named perspective set (pdt, sam2_mask) or a list of perspectives");
        } else if (key.rfind("perspectives.", 0) == 0) {
            const auto rest = key.substr(13);
            const auto dot = rest.find('.');
            if (dot == std::string::npos)
                fail(key, v, "is not of the form perspectives.<index>.<field>");
            const auto index = as_int(key, rest.substr(0, dot));
            if (index < 0 || index > 63)
                fail(key, v, "has an index outside 0..63");
            if (static_cast<std::size_t>(index) >= indexed.size())
                indexed.resize(static_cast<std::size_t>(index) + 1, perspective{});
            has_indexed = true;
            auto& p = indexed[static_cast<std::size_t>(index)];
            const auto field = rest.substr(dot + 1);
            const double x = as_double(key, v);
            if (field == "focal_alpha")
                p.focal_alpha = x;
            else if (field == "focal_gamma")
                p.focal_gamma = x;
            else if (field == "alpha_fp")
                p.alpha_fp = x;
            else if (field == "alpha_fn")
                p.alpha_fn = x;
            else if (field == "focal_weight")
                p.focal_weight = x;
            else if (field == "tversky_weight")
                p.tversky_weight = x;
            else
                fail(key, v, "names no perspective field (focal_alpha, focal_gamma, alpha_fp, alpha_fn, focal_weight, "
                             "tversky_weight)");
        } else {
            fail(key, v, "is not a configuration key");
        }
    }
    if (has_indexed) {
        if (seen.count("perspectives"))
            fail("perspectives", "", "is given both as a named set and as a list");
        c.loss.perspectives = indexed;
    }
    c.validate(source);
    return c;
}

}  // namespace vita::nn::vita_model
