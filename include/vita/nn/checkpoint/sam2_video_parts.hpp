#pragma once
/// @file
/// The video-only tensors of a SAM2 checkpoint (`sam2_video_only` lists them), made as SAM2
/// initialises them, so that a checkpoint of an image model trained here holds every key that
/// the official `build_sam2` loads strictly (it raises on any missing or unexpected key).
///
/// The image predictor never reads these tensors; they are what a fresh `SAM2Base` holds before
/// video training: PyTorch's default initialisation for every Linear and Conv2d (uniform
/// ±1/√fan_in for weights and biases, which `torch::nn::Linear`/`Conv2d` reproduce), LayerNorm
/// and LayerNorm2d at (1, 0), CXBlock's layer scale at 1e-6, and SAM2Base's `trunc_normal_(std=0.02)`
/// for `maskmem_tpos_enc`, `no_mem_pos_enc`, `no_obj_ptr` and `no_obj_embed_spatial` (drawn as
/// N(0, 0.02²): the truncation at ±2 lies 100 σ out). Draws come from torch's global generator
/// (seed it with `torch::manual_seed` for reproducible files).
///
/// @code
/// torch::manual_seed(0);
/// auto video = vita::nn::checkpoint::sam2_video_tensors(vita::nn::checkpoint::sam2_video_parts{}.hidden_dim(128));
/// @endcode

#include <cstdint>
#include <string>

#include <torch/torch.h>

#include <vita/core/check.hpp>
#include <vita/nn/checkpoint/state_dict.hpp>

namespace vita::nn::checkpoint {

/// The sizes of SAM2Base's video parts, with the official configs' values as defaults (every
/// size of SAM2 and SAM2.1 shares them; `hidden_dim` is the neck's d_model).
struct sam2_video_parts
{
    /// Number of stride-`mask_stride` layers of the mask down-sampler; throws for a total stride
    /// that is not a power of the stride.
    std::int64_t mask_layers() const
    {
        check_arg(mask_stride_ >= 2 && mask_total_stride_ >= mask_stride_, "mask_stride",
                  "must be >= 2 and at most mask_total_stride");
        std::int64_t n = 0, s = 1;
        while (s < mask_total_stride_) {
            s *= mask_stride_;
            ++n;
        }
        check_arg(s == mask_total_stride_, "mask_total_stride", "must be a power of mask_stride");
        return n;
    }

    TORCH_ARG(std::int64_t, hidden_dim) = 256;          ///< memory_attention.d_model = the neck's d_model
    TORCH_ARG(std::int64_t, mem_dim) = 64;              ///< memory_encoder.out_dim
    TORCH_ARG(std::int64_t, num_maskmem) = 7;
    TORCH_ARG(std::int64_t, attention_layers) = 4;      ///< memory_attention.num_layers
    TORCH_ARG(std::int64_t, dim_feedforward) = 2048;    ///< memory_attention.layer.dim_feedforward
    TORCH_ARG(std::int64_t, fuser_layers) = 2;          ///< memory_encoder.fuser.num_layers
    TORCH_ARG(std::int64_t, fuser_kernel_size) = 7;     ///< CXBlock's depth-wise kernel
    TORCH_ARG(std::int64_t, mask_total_stride) = 16;    ///< MaskDownSampler: total stride …
    TORCH_ARG(std::int64_t, mask_stride) = 2;           ///< … reached by layers of this stride
    TORCH_ARG(std::int64_t, mask_kernel_size) = 3;
    TORCH_ARG(bool, sam2_1) = true;                     ///< SAM2.1 adds `no_obj_embed_spatial` and `obj_ptr_tpos_proj`

};

/// The video-only tensors of a SAM2Base of these sizes, with the official key names (the 160
/// `VID` tensors of the B+ key list for the defaults).
inline state_dict sam2_video_tensors(const sam2_video_parts& o)
{
    for (const auto v : {o.hidden_dim(), o.mem_dim(), o.num_maskmem(), o.attention_layers(), o.dim_feedforward(),
                         o.fuser_layers(), o.fuser_kernel_size(), o.mask_kernel_size()})
        check_arg(v >= 1, "sam2_video_parts", "sizes must be >= 1");
    torch::NoGradGuard no_grad;
    state_dict out;
    const auto put_module = [&](const std::string& prefix, const torch::nn::Module& m) {
        for (const auto& p : m.named_parameters())
            out.insert(prefix + p.key(), p.value().detach().clone());
    };
    const auto linear = [&](const std::string& prefix, std::int64_t in, std::int64_t outf) {
        put_module(prefix, *torch::nn::Linear(in, outf));
    };
    const auto conv = [&](const std::string& prefix, std::int64_t in, std::int64_t outc, std::int64_t k,
                          std::int64_t groups = 1) {
        put_module(prefix, *torch::nn::Conv2d(torch::nn::Conv2dOptions(in, outc, k).groups(groups)));
    };
    const auto norm = [&](const std::string& prefix, std::int64_t c) {
        out.insert(prefix + "weight", torch::ones({c}));
        out.insert(prefix + "bias", torch::zeros({c}));
    };
    const auto small_normal = [](std::vector<std::int64_t> shape) { return torch::randn(shape) * 0.02; };
    const auto d = o.hidden_dim(), m = o.mem_dim();

    // SAM2Base's own tensors, in its registration order.
    out.insert("maskmem_tpos_enc", small_normal({o.num_maskmem(), 1, 1, m}));
    out.insert("no_mem_pos_enc", small_normal({1, 1, d}));
    out.insert("no_obj_ptr", small_normal({1, d}));
    if (o.sam2_1())
        out.insert("no_obj_embed_spatial", small_normal({1, m}));
    conv("mask_downsample.", 1, 1, 4);

    for (std::int64_t l = 0; l < o.attention_layers(); ++l) {
        const auto p = "memory_attention.layers." + std::to_string(l) + ".";
        for (const char* proj : {"q_proj", "k_proj", "v_proj", "out_proj"})
            linear(p + "self_attn." + proj + ".", d, d);
        linear(p + "cross_attn_image.q_proj.", d, d);
        linear(p + "cross_attn_image.k_proj.", m, d);
        linear(p + "cross_attn_image.v_proj.", m, d);
        linear(p + "cross_attn_image.out_proj.", d, d);
        linear(p + "linear1.", d, o.dim_feedforward());
        linear(p + "linear2.", o.dim_feedforward(), d);
        for (const char* n : {"norm1.", "norm2.", "norm3."})
            norm(p + n, d);
    }
    norm("memory_attention.norm.", d);

    // MaskDownSampler: [Conv2d(k, stride), LayerNorm2d, GELU] × layers, then a 1x1 Conv2d to d.
    std::int64_t channels = 1, index = 0;
    for (std::int64_t l = 0; l < o.mask_layers(); ++l) {
        const auto next = channels * o.mask_stride() * o.mask_stride();
        conv("memory_encoder.mask_downsampler.encoder." + std::to_string(index) + ".", channels, next, o.mask_kernel_size());
        norm("memory_encoder.mask_downsampler.encoder." + std::to_string(index + 1) + ".", next);
        channels = next;
        index += 3;
    }
    conv("memory_encoder.mask_downsampler.encoder." + std::to_string(index) + ".", channels, d, 1);
    conv("memory_encoder.pix_feat_proj.", d, d, 1);
    for (std::int64_t l = 0; l < o.fuser_layers(); ++l) {
        const auto p = "memory_encoder.fuser.layers." + std::to_string(l) + ".";
        out.insert(p + "gamma", torch::full({d}, 1e-6));
        conv(p + "dwconv.", d, d, o.fuser_kernel_size(), d);
        norm(p + "norm.", d);
        linear(p + "pwconv1.", d, 4 * d);
        linear(p + "pwconv2.", 4 * d, d);
    }
    if (m != d)  // else an Identity, without tensors
        conv("memory_encoder.out_proj.", d, m, 1);

    for (const char* l : {"0", "1", "2"})
        linear(std::string("obj_ptr_proj.layers.") + l + ".", d, d);
    if (o.sam2_1())
        linear("obj_ptr_tpos_proj.", d, m);
    return out;
}

}  // namespace vita::nn::checkpoint
