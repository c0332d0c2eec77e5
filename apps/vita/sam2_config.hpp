#pragma once
// The model options of `vita sam2`: from a named size, from an official SAM2 YAML config, or
// recognised from the checkpoint's tensor shapes.
//
// A YAML config is read, never executed: the `_target_` class paths of SAM2Base, the image
// encoder, its Hiera trunk, the FPN neck and its sine position encoding must be the official ones,
// their keyword arguments become options, and the video-only parts (memory attention, memory
// encoder and the settings that only they read) are ignored.
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#ifdef VITA_APP_WITH_YAML
#include <yaml-cpp/yaml.h>
#endif

#include <vita/core/error.hpp>
#include <vita/nn/checkpoint/sam2_video_parts.hpp>
#include <vita/nn/checkpoint/value.hpp>
#include <vita/nn/sam2/config.hpp>

namespace vita::app {

namespace sam2 = vita::nn::sam2;

/// "tiny", "small", "base+", "large" (or t, s, b+, l), optionally prefixed by "sam2-"/"sam2_" or
/// "sam2.1-"/"sam2.1_" (SAM2.1 by default); std::nullopt when `name` is none of these.
inline std::optional<sam2::Sam2ImageModelOptions> sam2_named_options(std::string name, std::int64_t image_size)
{
    auto version = sam2::model_version::sam2_1;
    for (const auto& [prefix, v] : {std::pair<const char*, sam2::model_version>{"sam2.1-", sam2::model_version::sam2_1},
                                    {"sam2.1_", sam2::model_version::sam2_1},
                                    {"sam2-", sam2::model_version::sam2},
                                    {"sam2_", sam2::model_version::sam2}})
        if (name.rfind(prefix, 0) == 0) {
            name = name.substr(std::string(prefix).size());
            version = v;
            break;
        }
    const auto size = sam2::parse_model_size(name);
    if (!size)
        return std::nullopt;
    return sam2::sam2_options(*size, version, image_size);
}

/// The official size of a SAM2 checkpoint, from the width of `image_encoder.trunk.pos_embed` and
/// the number of `image_encoder.trunk.blocks.N`; SAM2.1 when it holds `no_obj_embed_spatial`.
inline sam2::Sam2ImageModelOptions sam2_options_from_checkpoint(const nn::checkpoint::state_dict& tensors,
                                                                const std::string& path, std::int64_t image_size)
{
    const torch::Tensor* pos_embed = tensors.find("image_encoder.trunk.pos_embed");
    if (!pos_embed || pos_embed->dim() != 4)
        throw io_error("checkpoint '" + path +
                       "' is not a SAM2 checkpoint: it has no 4-d 'image_encoder.trunk.pos_embed'");
    const std::string blocks = "image_encoder.trunk.blocks.";
    std::set<std::int64_t> indices;
    for (const auto& key : tensors.keys())
        if (key.rfind(blocks, 0) == 0)
            indices.insert(std::strtoll(key.c_str() + blocks.size(), nullptr, 10));
    const auto embed_dim = pos_embed->size(1);
    const auto depth = static_cast<std::int64_t>(indices.size());
    const auto size = sam2::model_size_from_trunk(embed_dim, depth);
    if (!size)
        throw io_error("checkpoint '" + path + "' is none of the official SAM2 sizes (trunk width " +
                       std::to_string(embed_dim) + ", " + std::to_string(depth) +
                       " blocks); name its YAML config with --config");
    const auto version =
        tensors.contains("no_obj_embed_spatial") ? sam2::model_version::sam2_1 : sam2::model_version::sam2;
    return sam2::sam2_options(*size, version, image_size);
}


/// An official SAM2 YAML config (the layout of `sam2/configs/sam2.1/sam2.1_hiera_*.yaml`) for
/// `options`, with the video parts `video` (<vita/nn/checkpoint/sam2_video_parts.hpp>) sized to
/// match: hydra's `build_sam2(config, checkpoint)` builds from it the SAM2Base whose state dict a
/// `vita sam2 pretrain` checkpoint holds, and `sam2_options_from_yaml` reads it back. The image
/// path's settings are written out in full; the memory settings are the official ones, at the
/// model's width (`memory_attention.d_model`, `memory_encoder.in_dim` and the fuser's `dim` are
/// the neck's d_model; `feat_sizes` the stride-16 grid).
inline std::string sam2_yaml_text(const sam2::Sam2ImageModelOptions& o, const nn::checkpoint::sam2_video_parts& video)
{
    const auto list = [](const std::vector<std::int64_t>& v) {
        std::string s = "[";
        for (std::size_t i = 0; i < v.size(); ++i)
            s += (i ? ", " : "") + std::to_string(v[i]);
        return s + "]";
    };
    const auto& t = o.trunk();
    const auto& n = o.neck();
    const auto& pe = n.position_encoding();
    const auto d = std::to_string(n.d_model());
    const auto grid = std::to_string(o.image_size() / o.backbone_stride());
    const auto number = [](double v) {
        std::ostringstream out;
        out << v;
        const auto s = out.str();
        return s.find_first_of(".e") == std::string::npos ? s + ".0" : s;
    };
    const auto flag = [](bool b) { return b ? std::string("true") : std::string("false"); };
    std::ostringstream y;
    y << "# @package _global_\n"
         "# Written by vita (vita sam2 pretrain): the official SAM2 config layout for this model, so that\n"
         "# sam2.build_sam.build_sam2(<this file>, <its sam2.pt>) builds it and loads the checkpoint strictly.\n\n"
         "model:\n"
         "  _target_: sam2.modeling.sam2_base.SAM2Base\n"
         "  image_encoder:\n"
         "    _target_: sam2.modeling.backbones.image_encoder.ImageEncoder\n"
         "    scalp: " << o.scalp() << "\n"
         "    trunk:\n"
         "      _target_: sam2.modeling.backbones.hieradet.Hiera\n"
         "      embed_dim: " << t.embed_dim() << "\n"
         "      num_heads: " << t.num_heads() << "\n"
         "      q_pool: " << t.q_pool() << "\n"
         "      q_stride: [" << (*t.q_stride())[0] << ", " << (*t.q_stride())[1] << "]\n"
         "      stages: " << list(t.stages()) << "\n"
         "      dim_mul: " << number(t.dim_mul()) << "\n"
         "      head_mul: " << number(t.head_mul()) << "\n"
         "      global_att_blocks: " << list(t.global_att_blocks()) << "\n"
         "      window_pos_embed_bkg_spatial_size: [" << (*t.window_pos_embed_bkg_spatial_size())[0] << ", "
      << (*t.window_pos_embed_bkg_spatial_size())[1] << "]\n"
         "      window_spec: " << list(t.window_spec()) << "\n"
         "    neck:\n"
         "      _target_: sam2.modeling.backbones.image_encoder.FpnNeck\n"
         "      position_encoding:\n"
         "        _target_: sam2.modeling.position_encoding.PositionEmbeddingSine\n"
         "        num_pos_feats: " << pe.num_pos_feats() << "\n"
         "        normalize: " << flag(pe.normalize()) << "\n"
         "        scale: " << (pe.scale() ? number(*pe.scale()) : std::string("null")) << "\n"
         "        temperature: " << number(pe.temperature()) << "\n"
         "      d_model: " << d << "\n"
         "      backbone_channel_list: " << list(n.backbone_channel_list()) << "\n"
         "      fpn_top_down_levels: " << (n.fpn_top_down_levels() ? list(*n.fpn_top_down_levels()) : std::string("null")) << "\n"
         "      fpn_interp_model: " << (n.fpn_interp_model() == sam2::fpn_interpolation::nearest ? "nearest" : "bilinear") << "\n"
         "      fuse_type: " << (n.fuse_type() == sam2::fpn_fuse::sum ? "sum" : "avg") << "\n\n"
         "  memory_attention:\n"
         "    _target_: sam2.modeling.memory_attention.MemoryAttention\n"
         "    d_model: " << d << "\n"
         "    pos_enc_at_input: true\n"
         "    layer:\n"
         "      _target_: sam2.modeling.memory_attention.MemoryAttentionLayer\n"
         "      activation: relu\n"
         "      dim_feedforward: " << video.dim_feedforward() << "\n"
         "      dropout: 0.1\n"
         "      pos_enc_at_attn: false\n"
         "      self_attention:\n"
         "        _target_: sam2.modeling.sam.transformer.RoPEAttention\n"
         "        rope_theta: 10000.0\n"
         "        feat_sizes: [" << grid << ", " << grid << "]\n"
         "        embedding_dim: " << d << "\n"
         "        num_heads: 1\n"
         "        downsample_rate: 1\n"
         "        dropout: 0.1\n"
         "      d_model: " << d << "\n"
         "      pos_enc_at_cross_attn_keys: true\n"
         "      pos_enc_at_cross_attn_queries: false\n"
         "      cross_attention:\n"
         "        _target_: sam2.modeling.sam.transformer.RoPEAttention\n"
         "        rope_theta: 10000.0\n"
         "        feat_sizes: [" << grid << ", " << grid << "]\n"
         "        rope_k_repeat: True\n"
         "        embedding_dim: " << d << "\n"
         "        num_heads: 1\n"
         "        downsample_rate: 1\n"
         "        dropout: 0.1\n"
         "        kv_in_dim: " << video.mem_dim() << "\n"
         "    num_layers: " << video.attention_layers() << "\n\n"
         "  memory_encoder:\n"
         "    _target_: sam2.modeling.memory_encoder.MemoryEncoder\n"
         "    in_dim: " << d << "\n"
         "    out_dim: " << video.mem_dim() << "\n"
         "    position_encoding:\n"
         "      _target_: sam2.modeling.position_encoding.PositionEmbeddingSine\n"
         "      num_pos_feats: " << video.mem_dim() << "\n"
         "      normalize: true\n"
         "      scale: null\n"
         "      temperature: 10000\n"
         "    mask_downsampler:\n"
         "      _target_: sam2.modeling.memory_encoder.MaskDownSampler\n"
         "      embed_dim: " << d << "\n"
         "      kernel_size: " << video.mask_kernel_size() << "\n"
         "      stride: " << video.mask_stride() << "\n"
         "      padding: " << video.mask_kernel_size() / 2 << "\n"
         "      total_stride: " << video.mask_total_stride() << "\n"
         "    fuser:\n"
         "      _target_: sam2.modeling.memory_encoder.Fuser\n"
         "      layer:\n"
         "        _target_: sam2.modeling.memory_encoder.CXBlock\n"
         "        dim: " << d << "\n"
         "        kernel_size: " << video.fuser_kernel_size() << "\n"
         "        padding: " << video.fuser_kernel_size() / 2 << "\n"
         "        layer_scale_init_value: 1e-6\n"
         "        use_dwconv: True\n"
         "      num_layers: " << video.fuser_layers() << "\n\n"
         "  num_maskmem: " << video.num_maskmem() << "\n"
         "  image_size: " << o.image_size() << "\n"
         "  backbone_stride: " << o.backbone_stride() << "\n"
         "  sigmoid_scale_for_mem_enc: 20.0\n"
         "  sigmoid_bias_for_mem_enc: -10.0\n"
         "  use_mask_input_as_output_without_sam: true\n"
         "  directly_add_no_mem_embed: true\n"
         "  no_obj_embed_spatial: " << flag(video.sam2_1()) << "\n"
         "  use_high_res_features_in_sam: true\n"
         "  multimask_output_in_sam: true\n"
         "  iou_prediction_use_sigmoid: " << flag(o.mask_decoder().iou_prediction_use_sigmoid()) << "\n"
         "  use_obj_ptrs_in_encoder: true\n"
         "  add_tpos_enc_to_obj_ptrs: true\n"
         "  proj_tpos_enc_in_obj_ptrs: " << flag(video.sam2_1()) << "\n"
         "  use_signed_tpos_enc_to_obj_ptrs: " << flag(video.sam2_1()) << "\n"
         "  only_obj_ptrs_in_the_past_for_eval: true\n"
         "  pred_obj_scores: " << flag(o.mask_decoder().pred_obj_scores()) << "\n"
         "  pred_obj_scores_mlp: " << flag(o.mask_decoder().pred_obj_scores_mlp()) << "\n"
         "  fixed_no_obj_ptr: true\n"
         "  multimask_output_for_tracking: true\n"
         "  use_multimask_token_for_obj_ptr: " << flag(o.mask_decoder().use_multimask_token_for_obj_ptr()) << "\n"
         "  multimask_min_pt_num: 0\n"
         "  multimask_max_pt_num: 1\n"
         "  use_mlp_for_obj_ptr_proj: true\n"
         "  compile_image_encoder: False\n";
    return y.str();
}

/// The video parts that `sam2_yaml_text` writes for `options` (official sizes at its width).
inline nn::checkpoint::sam2_video_parts sam2_video_parts_for(const sam2::Sam2ImageModelOptions& o)
{
    return nn::checkpoint::sam2_video_parts{}.hidden_dim(o.neck().d_model()).sam2_1(o.version() == sam2::model_version::sam2_1);
}

#ifdef VITA_APP_WITH_YAML
namespace detail {

/// One mapping of the config: its `_target_` must be `target` (unless null), and its keys must be known.
class yaml_part
{
public:
    yaml_part(YAML::Node node, std::string where, const std::string& path, const char* target,
              std::set<std::string> known)
        : node_(std::move(node)), where_(std::move(where)), path_(path)
    {
        if (!node_ || !node_.IsMap())
            fail("is missing or not a mapping");
        if (target) {
            const auto t = node_["_target_"];
            const auto name = t && t.IsScalar() ? t.as<std::string>() : std::string();
            if (name != target)
                fail("has _target_ '" + name + "', expected '" + target + "'");
            known.insert("_target_");
        }
        for (const auto& kv : node_) {
            if (!kv.first.IsScalar())
                fail("has a key that is not a name (a YAML list or map)");
            const auto key = kv.first.as<std::string>();
            if (!known.count(key))
                fail("has the unknown key '" + key + "'");
        }
    }

    YAML::Node operator[](const std::string& key) const { return node_[key]; }

    template <class T>
    std::optional<T> get(const std::string& key) const
    {
        const auto v = node_[key];
        if (!v || v.IsNull())
            return std::nullopt;
        try {
            return v.as<T>();
        } catch (const YAML::Exception&) {
            fail("has a '" + key + "' of the wrong type");
        }
    }

    [[noreturn]] void fail(const std::string& what) const
    {
        throw argument_error("SAM2 config '" + path_ + "': " + where_ + " " + what);
    }

private:
    YAML::Node node_;
    std::string where_;
    const std::string& path_;
};

}  // namespace detail

/// The options of an official SAM2 YAML config (e.g. `sam2.1_hiera_b+.yaml`). `image_size` (the
/// command's --size) may restate the config's `model.image_size` but not contradict it: the config
/// defines the model, its input size included, so a different size would silently run another
/// model than the one named; that is a usage error (CLI::ValidationError naming --size). It sets
/// the size of a config without one (SAM2Base's default is then 512). SAM2.1 when the config sets
/// `no_obj_embed_spatial`.
inline sam2::Sam2ImageModelOptions sam2_options_from_yaml(const std::string& path,
                                                          std::optional<std::int64_t> image_size)
{
    YAML::Node root;
    try {
        root = YAML::LoadFile(path);
    } catch (const YAML::Exception& e) {
        throw io_error("cannot read SAM2 config '" + path + "': " + e.what());
    }
    if (!root.IsMap())  // root["model"] of a scalar or list throws YAML::BadSubscript
        throw argument_error("SAM2 config '" + path + "' is not a YAML map (it needs a 'model' mapping)");
    const detail::yaml_part model(root["model"], "model", path, "sam2.modeling.sam2_base.SAM2Base",
                                  {"image_encoder", "memory_attention", "memory_encoder", "num_maskmem",
                                   "image_size", "backbone_stride", "sigmoid_scale_for_mem_enc",
                                   "sigmoid_bias_for_mem_enc", "binarize_mask_from_pts_for_mem_enc",
                                   "use_mask_input_as_output_without_sam", "max_cond_frames_in_attn",
                                   "directly_add_no_mem_embed", "use_high_res_features_in_sam",
                                   "multimask_output_in_sam", "multimask_min_pt_num", "multimask_max_pt_num",
                                   "multimask_output_for_tracking", "use_multimask_token_for_obj_ptr",
                                   "iou_prediction_use_sigmoid", "memory_temporal_stride_for_eval",
                                   "add_all_frames_to_correct_as_cond", "non_overlap_masks_for_mem_enc",
                                   "use_obj_ptrs_in_encoder", "max_obj_ptrs_in_encoder", "add_tpos_enc_to_obj_ptrs",
                                   "proj_tpos_enc_in_obj_ptrs", "use_signed_tpos_enc_to_obj_ptrs",
                                   "only_obj_ptrs_in_the_past_for_eval", "pred_obj_scores", "pred_obj_scores_mlp",
                                   "fixed_no_obj_ptr", "soft_no_obj_ptr", "use_mlp_for_obj_ptr_proj",
                                   "no_obj_embed_spatial", "sam_mask_decoder_extra_args", "compile_image_encoder"});
    const detail::yaml_part encoder(model["image_encoder"], "model.image_encoder", path,
                                    "sam2.modeling.backbones.image_encoder.ImageEncoder", {"scalp", "trunk", "neck"});
    const detail::yaml_part trunk(encoder["trunk"], "model.image_encoder.trunk", path,
                                  "sam2.modeling.backbones.hieradet.Hiera",
                                  {"embed_dim", "num_heads", "drop_path_rate", "q_pool", "q_stride", "stages",
                                   "dim_mul", "head_mul", "window_pos_embed_bkg_spatial_size", "window_spec",
                                   "global_att_blocks", "weights_path", "return_interm_layers"});
    const detail::yaml_part neck(encoder["neck"], "model.image_encoder.neck", path,
                                 "sam2.modeling.backbones.image_encoder.FpnNeck",
                                 {"position_encoding", "d_model", "backbone_channel_list", "kernel_size", "stride",
                                  "padding", "fpn_interp_model", "fuse_type", "fpn_top_down_levels"});
    const detail::yaml_part pe(neck["position_encoding"], "model.image_encoder.neck.position_encoding", path,
                               "sam2.modeling.position_encoding.PositionEmbeddingSine",
                               {"num_pos_feats", "normalize", "scale", "temperature", "warmup_cache",
                                "image_size", "strides"});

    using ints = std::vector<std::int64_t>;
    sam2::HieraOptions h;  // the class defaults, then the config's values
    if (auto v = trunk.get<std::int64_t>("embed_dim")) h.embed_dim(*v);
    if (auto v = trunk.get<std::int64_t>("num_heads")) h.num_heads(*v);
    if (auto v = trunk.get<std::int64_t>("q_pool")) h.q_pool(*v);
    if (auto v = trunk.get<ints>("q_stride")) {
        if (v->size() != 2)
            trunk.fail("has a q_stride of " + std::to_string(v->size()) + " values, expected 2");
        h.q_stride({(*v)[0], (*v)[1]});
    }
    if (auto v = trunk.get<ints>("stages")) h.stages(*v);
    if (auto v = trunk.get<double>("dim_mul")) h.dim_mul(*v);
    if (auto v = trunk.get<double>("head_mul")) h.head_mul(*v);
    if (auto v = trunk.get<ints>("window_pos_embed_bkg_spatial_size")) {
        if (v->size() != 2)
            trunk.fail("has a window_pos_embed_bkg_spatial_size of " + std::to_string(v->size()) +
                       " values, expected 2");
        h.window_pos_embed_bkg_spatial_size({(*v)[0], (*v)[1]});
    }
    if (auto v = trunk.get<ints>("window_spec")) h.window_spec(*v);
    if (auto v = trunk.get<ints>("global_att_blocks")) h.global_att_blocks(*v);
    if (trunk.get<std::string>("weights_path"))
        trunk.fail("sets weights_path: load the trunk's weights with the checkpoint instead");
    if (auto v = trunk.get<bool>("return_interm_layers"); v && !*v)
        trunk.fail("sets return_interm_layers false, but SAM2 needs every stage");

    const auto d_model = neck.get<std::int64_t>("d_model");
    const auto channels = neck.get<ints>("backbone_channel_list");
    if (!d_model || !channels)
        neck.fail("needs d_model and backbone_channel_list");
    sam2::FpnNeckOptions n(*d_model, *channels);
    if (auto v = neck.get<std::int64_t>("kernel_size")) n.kernel_size(*v);
    if (auto v = neck.get<std::int64_t>("stride")) n.stride(*v);
    if (auto v = neck.get<std::int64_t>("padding")) n.padding(*v);
    if (auto v = neck.get<std::string>("fpn_interp_model")) {
        if (*v != "nearest" && *v != "bilinear")
            neck.fail("has fpn_interp_model '" + *v + "', expected nearest or bilinear");
        n.fpn_interp_model(*v == "nearest" ? sam2::fpn_interpolation::nearest : sam2::fpn_interpolation::bilinear);
    }
    if (auto v = neck.get<std::string>("fuse_type")) {
        if (*v != "sum" && *v != "avg")
            neck.fail("has fuse_type '" + *v + "', expected sum or avg");
        n.fuse_type(*v == "sum" ? sam2::fpn_fuse::sum : sam2::fpn_fuse::avg);
    }
    if (neck["fpn_top_down_levels"] && !neck["fpn_top_down_levels"].IsNull())
        n.fpn_top_down_levels(*neck.get<ints>("fpn_top_down_levels"));
    else
        n.fpn_top_down_levels(c10::nullopt);  // the class default: every level

    const auto num_pos_feats = pe.get<std::int64_t>("num_pos_feats");
    if (!num_pos_feats)
        pe.fail("needs num_pos_feats");
    sam2::PositionEmbeddingSineOptions p(*num_pos_feats);
    if (auto v = pe.get<double>("temperature")) p.temperature(*v);
    if (auto v = pe.get<bool>("normalize")) p.normalize(*v);
    if (auto v = pe.get<double>("scale")) p.scale(*v);
    n.position_encoding(p);

    for (const char* required : {"use_high_res_features_in_sam", "directly_add_no_mem_embed"})
        if (auto v = model.get<bool>(required); !v || !*v)
            model.fail(std::string("must set ") + required + ": true, as the image path of every official config");
    sam2::MaskDecoderOptions decoder(*d_model);
    if (auto v = model.get<bool>("pred_obj_scores")) decoder.pred_obj_scores(*v);
    if (auto v = model.get<bool>("pred_obj_scores_mlp")) decoder.pred_obj_scores_mlp(*v);
    if (auto v = model.get<bool>("iou_prediction_use_sigmoid")) decoder.iou_prediction_use_sigmoid(*v);
    if (auto v = model.get<bool>("use_multimask_token_for_obj_ptr")) decoder.use_multimask_token_for_obj_ptr(*v);
    if (const auto extra = model["sam_mask_decoder_extra_args"]; extra && !extra.IsNull()) {
        const detail::yaml_part args(extra, "model.sam_mask_decoder_extra_args", path, nullptr,
                                     {"dynamic_multimask_via_stability", "dynamic_multimask_stability_delta",
                                      "dynamic_multimask_stability_thresh"});
        if (auto v = args.get<bool>("dynamic_multimask_via_stability"))
            decoder.dynamic_multimask_via_stability(*v);
        if (auto v = args.get<double>("dynamic_multimask_stability_delta"))
            decoder.dynamic_multimask_stability_delta(*v);
        if (auto v = args.get<double>("dynamic_multimask_stability_thresh"))
            decoder.dynamic_multimask_stability_thresh(*v);
    }

    const auto encoder_scalp = encoder.get<std::int64_t>("scalp").value_or(0);
    const auto version = model.get<bool>("no_obj_embed_spatial").value_or(false) ? sam2::model_version::sam2_1
                                                                                 : sam2::model_version::sam2;
    const auto config_size = model.get<std::int64_t>("image_size");
    if (image_size && config_size && *image_size != *config_size)
        throw CLI::ValidationError("--size", std::to_string(*image_size) + " contradicts image_size " +
                                                 std::to_string(*config_size) + " of SAM2 config '" + path +
                                                 "'; leave --size out or give " + std::to_string(*config_size));
    return sam2::Sam2ImageModelOptions(h, n)
        .scalp(encoder_scalp)
        .mask_decoder(decoder)
        .transformer(sam2::TwoWayTransformerOptions{}.embedding_dim(*d_model))
        .image_size(image_size.value_or(config_size.value_or(512)))
        .backbone_stride(model.get<std::int64_t>("backbone_stride").value_or(16))
        .version(version);
}
#endif

}  // namespace vita::app
