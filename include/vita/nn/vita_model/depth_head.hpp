#pragma once
/// @file
/// The auxiliary relative-depth head of ViTA (paper Sec. III-E, "Geometric distillation"): a
/// lightweight convolutional decoder on the shared encoder's FPN features, used in training only.

#include <cstdint>
#include <string>
#include <vector>

#include <torch/torch.h>

#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/nn/sam2/utils.hpp>

namespace vita::nn::vita_model {

/// Options of `AuxDepthHead`: `AuxDepthHeadOptions(256).channels(64)`.
struct AuxDepthHeadOptions
{
    /* implicit */ AuxDepthHeadOptions(std::int64_t in_channels) : in_channels_(in_channels) {}
    TORCH_ARG(std::int64_t, in_channels);    ///< channels of every FPN level (the neck's d_model)
    TORCH_ARG(std::int64_t, channels) = 64;  ///< decoder width
};

/// A small top-down decoder over the three FPN levels that SAM2's image path keeps (strides 4, 8,
/// 16; `Sam2ImageFeatures::backbone_fpn`, before conv_s0/conv_s1):
/// \f[ x_{16} = L_{16} f_{16},\quad x_s = \mathrm{GELU}\big(F_s(\mathrm{up}(x_{2s}) + L_s f_s)\big)\ (s = 8, 4),
///     \quad \hat d = H\,x_4, \f]
/// with L the 1×1 lateral convolutions (in_channels → channels), F the 3×3 fusion convolutions,
/// `up` bilinear upsampling (align_corners = false) and H a 1×1 convolution to one channel,
/// without bias. The paper only says "lightweight convolutional decoder"; this is the smallest
/// FPN-style decoder that uses every level (123,264 parameters at the defaults). Its output is
/// relative depth up to scale and shift, which the SSI loss (<vita/loss/ssi_depth.hpp>) aligns per
/// image; that loss is invariant to a shift of the prediction, so a bias in H would have a zero
/// gradient in exact arithmetic and, under AdamW, only random-walk by about the learning rate per
/// step on the rounding noise (two processes and one drifted apart by 6 × lr in 6 steps on
/// `depth_head.head.bias` alone).
///
/// Shapes: fpn = {(B, C, S/4, S/4), (B, C, S/8, S/8), (B, C, S/16, S/16)} → (B, S/4, S/4).
///
/// @code
/// vita::nn::vita_model::AuxDepthHead head(vita::nn::vita_model::AuxDepthHeadOptions(256));
/// auto depth = head(features.backbone_fpn);
/// @endcode
class AuxDepthHeadImpl : public torch::nn::Module
{
public:
    explicit AuxDepthHeadImpl(const AuxDepthHeadOptions& o)
        : options(o),
          lateral(register_module("lateral", make_convs(o.in_channels(), o.channels(), 1, 3))),
          fuse(register_module("fuse", make_convs(o.channels(), o.channels(), 3, 2))),
          head(register_module("head", torch::nn::Conv2d(torch::nn::Conv2dOptions(o.channels(), 1, 1).bias(false))))
    {
        check_arg(o.in_channels() > 0 && o.channels() > 0, "channels", "must be positive");
    }

    torch::Tensor forward(const std::vector<torch::Tensor>& fpn)
    {
        if (fpn.size() != 3)
            throw shape_error("argument 'fpn' holds " + std::to_string(fpn.size()) +
                              " levels but expected 3 (strides 4, 8, 16)");
        for (std::size_t i = 0; i < 3; ++i) {
            const auto name = "fpn[" + std::to_string(i) + "]";
            sam2::check_tensor(fpn[i], name.c_str(), {"B", "C", "H", "W"});
            sam2::check_extent(fpn[i], name.c_str(), 1, "channel", options.in_channels());
        }
        auto x = conv(lateral, 2)(fpn[2]);
        for (int level = 1; level >= 0; --level) {
            const auto& f = fpn[static_cast<std::size_t>(level)];
            const auto up = torch::nn::functional::interpolate(
                x, torch::nn::functional::InterpolateFuncOptions()
                       .size(std::vector<std::int64_t>{f.size(2), f.size(3)})
                       .mode(torch::kBilinear)
                       .align_corners(false));
            x = torch::gelu(conv(fuse, level)(up + conv(lateral, level)(f)));
        }
        return head(x).squeeze(1);
    }

    AuxDepthHeadOptions options;
    torch::nn::ModuleList lateral;  ///< 1×1, index = level (0: stride 4)
    torch::nn::ModuleList fuse;     ///< 3×3, index = level 0 or 1
    torch::nn::Conv2d head;

private:
    static torch::nn::Conv2d conv(const torch::nn::ModuleList& list, int i)
    {
        return torch::nn::Conv2d(list->ptr<torch::nn::Conv2dImpl>(static_cast<std::size_t>(i)));
    }

    static torch::nn::ModuleList make_convs(std::int64_t in, std::int64_t out, std::int64_t k, int n)
    {
        torch::nn::ModuleList list;
        for (int i = 0; i < n; ++i)
            list->push_back(torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, k).padding(k / 2)));
        return list;
    }
};
TORCH_MODULE(AuxDepthHead);

}  // namespace vita::nn::vita_model
