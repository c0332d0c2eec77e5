#pragma once
/// @file
/// The FPN neck of SAM2's image encoder (official `backbones/image_encoder.py: FpnNeck`): 1x1
/// lateral convs to d_model, a top-down pass restricted to chosen levels, no output convs, and
/// the sine position encoding of every output level.

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include <c10/util/Optional.h>
#include <torch/torch.h>

#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/nn/sam2/position_encoding.hpp>
#include <vita/nn/sam2/utils.hpp>

namespace vita::nn::sam2 {

/// How the top-down pass upsamples (2x): the official configs use `nearest` (the class default is bilinear).
enum class fpn_interpolation { nearest, bilinear };
/// How a lateral and the upsampled top-down map are fused (`avg` halves the sum; unused officially).
enum class fpn_fuse { sum, avg };

/// Options of `FpnNeck`: `FpnNeckOptions(256, {896, 448, 224, 112}).fpn_top_down_levels({2, 3})`.
/// Defaults are those of every official config (not the class defaults). Read at construction.
struct FpnNeckOptions
{
    FpnNeckOptions(std::int64_t d_model, std::vector<std::int64_t> backbone_channel_list)
        : d_model_(d_model), backbone_channel_list_(std::move(backbone_channel_list))
    {
    }
    TORCH_ARG(std::int64_t, d_model);                            ///< output channels of every level
    TORCH_ARG(std::vector<std::int64_t>, backbone_channel_list);  ///< trunk channels, LOW to high resolution
    TORCH_ARG(std::int64_t, kernel_size) = 1;                    ///< of the lateral convs
    TORCH_ARG(std::int64_t, stride) = 1;
    TORCH_ARG(std::int64_t, padding) = 0;
    TORCH_ARG(fpn_interpolation, fpn_interp_model) = fpn_interpolation::nearest;
    TORCH_ARG(fpn_fuse, fuse_type) = fpn_fuse::sum;
    /// Levels (0 = highest resolution) that receive the top-down map; unset = all levels.
    TORCH_ARG(c10::optional<std::vector<std::int64_t>>, fpn_top_down_levels) = std::vector<std::int64_t>{2, 3};
    TORCH_ARG(PositionEmbeddingSineOptions, position_encoding) = PositionEmbeddingSineOptions(256);
};

/// Output of `FpnNeck`: per level (high to low resolution) the features and their position encoding.
struct FpnNeckOutput
{
    std::vector<torch::Tensor> features;  ///< level i: (B, d_model, H_i, W_i)
    std::vector<torch::Tensor> pos;       ///< level i: (B, pos_feats, H_i, W_i), a broadcast view over B
};

/// The SAM2 FPN neck. For levels i = n−1 … 0 (n = number of trunk levels):
/// \f[ \mathrm{out}_i = \mathrm{lat}_i + \mathrm{up}_{2\times}(\mathrm{out}_{i+1})\ \text{if } i \in
///     \text{top-down levels and } i < n-1,\qquad \mathrm{out}_i = \mathrm{lat}_i\ \text{otherwise}, \f]
/// with \f$\mathrm{lat}_i\f$ = `convs[n-1-i]`(x_i): the lateral index is reversed with respect to
/// the trunk level (`convs.0` takes the stride-32 level). With levels {2, 3}, levels 0 and 1 are
/// plain projections.
///
/// Shapes: xs = n maps (B, C_i, H_i, W_i), C_i = backbone_channel_list[n-1-i] → `FpnNeckOutput`.
///
/// @code
/// vita::nn::sam2::FpnNeck neck(vita::nn::sam2::FpnNeckOptions(256, {896, 448, 224, 112}));
/// auto out = neck(trunk(image).levels);
/// @endcode
class FpnNeckImpl : public torch::nn::Module
{
public:
    explicit FpnNeckImpl(const FpnNeckOptions& options)
        : options(options),
          position_encoding(register_module("position_encoding", PositionEmbeddingSine(options.position_encoding()))),
          convs(register_module("convs", make_convs(options)))
    {
    }

    FpnNeckOutput forward(const std::vector<torch::Tensor>& xs)
    {
        namespace F = torch::nn::functional;
        const auto n = static_cast<std::int64_t>(convs->size());
        if (static_cast<std::int64_t>(xs.size()) != n)
            throw shape_error("argument 'xs' holds " + std::to_string(xs.size()) + " feature maps but the neck has " +
                              std::to_string(n) + " levels");
        FpnNeckOutput out{std::vector<torch::Tensor>(n), std::vector<torch::Tensor>(n)};
        torch::Tensor prev;
        for (auto i = n - 1; i >= 0; --i) {
            const auto name = "xs[" + std::to_string(i) + "]";
            check_tensor(xs[i], name.c_str(), {"B", "C", "H", "W"});
            check_extent(xs[i], name.c_str(), 1, "channel", options.backbone_channel_list()[n - 1 - i]);
            auto lateral = convs[n - 1 - i]->as<torch::nn::Sequential>()->forward(xs[i]);
            if (prev.defined() && is_top_down(i)) {
                auto opts = F::InterpolateFuncOptions().scale_factor(std::vector<double>{2.0, 2.0});
                if (options.fpn_interp_model() == fpn_interpolation::nearest)
                    opts.mode(torch::kNearest);
                else
                    opts.mode(torch::kBilinear).align_corners(false);
                prev = lateral + F::interpolate(prev.to(torch::kFloat32), opts);
                if (options.fuse_type() == fpn_fuse::avg)
                    prev = prev / 2;
            } else {
                prev = lateral;
            }
            out.features[i] = prev;
            out.pos[i] = position_encoding(prev).to(prev.dtype());
        }
        return out;
    }

    FpnNeckOptions options;
    PositionEmbeddingSine position_encoding;
    torch::nn::ModuleList convs;

private:
    bool is_top_down(std::int64_t level) const
    {
        const auto& levels = options.fpn_top_down_levels();
        return !levels || std::find(levels->begin(), levels->end(), level) != levels->end();
    }

    static torch::nn::ModuleList make_convs(const FpnNeckOptions& o)
    {
        check_arg(!o.backbone_channel_list().empty(), "backbone_channel_list", "must not be empty");
        torch::nn::ModuleList list;
        for (auto c : o.backbone_channel_list()) {
            torch::nn::Sequential lateral;
            lateral->push_back("conv", torch::nn::Conv2d(torch::nn::Conv2dOptions(c, o.d_model(), o.kernel_size())
                                                             .stride(o.stride())
                                                             .padding(o.padding())));
            list->push_back(lateral);
        }
        return list;
    }
};
TORCH_MODULE(FpnNeck);

}  // namespace vita::nn::sam2
