#pragma once
/// @file
/// SAM2's image encoder (official `backbones/image_encoder.py: ImageEncoder`): a trunk and a neck,
/// injected and checked for compatibility at construction, and the `scalp` that drops the
/// lowest-resolution levels.

#include <cstdint>
#include <string>
#include <vector>

#include <torch/torch.h>

#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/nn/sam2/fpn_neck.hpp>
#include <vita/nn/sam2/hiera.hpp>

namespace vita::nn::sam2 {

/// Output of `ImageEncoder` (the official dict, with the same names).
struct ImageEncoderOutput
{
    torch::Tensor vision_features;              ///< = backbone_fpn.back() (B, d_model, H/16, W/16) for SAM2
    std::vector<torch::Tensor> vision_pos_enc;  ///< sine encodings of backbone_fpn
    std::vector<torch::Tensor> backbone_fpn;    ///< neck outputs, high to low resolution, after the scalp
};

/// Trunk + neck: `backbone_fpn` = the neck's levels without the last `scalp` ones (SAM2: scalp 1,
/// so strides 4, 8, 16 remain and the stride-32 level only reaches the output through the
/// top-down sum into the stride-16 level).
///
/// The constructor throws `vita::argument_error` unless the trunk's `channel_list()` equals the
/// neck's `backbone_channel_list`. Submodules `trunk` and `neck` (checkpoint prefixes
/// `image_encoder.trunk.*`, `image_encoder.neck.*`).
///
/// @code
/// vita::nn::sam2::ImageEncoder enc(vita::nn::sam2::Hiera(trunk_options), vita::nn::sam2::FpnNeck(neck_options), 1);
/// auto out = enc(torch::randn({1, 3, 512, 512}));
/// @endcode
class ImageEncoderImpl : public torch::nn::Module
{
public:
    ImageEncoderImpl(Hiera trunk, FpnNeck neck, std::int64_t scalp = 1)
        : trunk(register_module("trunk", std::move(trunk))), neck(register_module("neck", std::move(neck))), scalp(scalp)
    {
        const auto trunk_channels = this->trunk->channel_list();
        if (trunk_channels != this->neck->options.backbone_channel_list())
            throw argument_error("argument 'neck' has backbone_channel_list " +
                                 vita::to_string(this->neck->options.backbone_channel_list()) +
                                 " but the trunk's channel_list is " + vita::to_string(trunk_channels));
        check_arg(scalp >= 0 && scalp < static_cast<std::int64_t>(trunk_channels.size()), "scalp",
                  "must be in [0, number of levels - 1]");
    }

    ImageEncoderOutput forward(const torch::Tensor& x)
    {
        auto fpn = neck(trunk(x).levels);
        const auto keep = static_cast<std::int64_t>(fpn.features.size()) - scalp;
        fpn.features.resize(keep);
        fpn.pos.resize(keep);
        ImageEncoderOutput out;
        out.vision_features = fpn.features.back();
        out.backbone_fpn = std::move(fpn.features);
        out.vision_pos_enc = std::move(fpn.pos);
        return out;
    }

    Hiera trunk;
    FpnNeck neck;
    std::int64_t scalp;
};
TORCH_MODULE(ImageEncoder);

}  // namespace vita::nn::sam2
