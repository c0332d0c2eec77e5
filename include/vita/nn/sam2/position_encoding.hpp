#pragma once
/// @file
/// The two position encodings of SAM2 (official `sam2/modeling/position_encoding.py`): the sine
/// encoding of the FPN levels (`PositionEmbeddingSine`) and the random-Fourier encoding of the
/// prompt encoder (`PositionEmbeddingRandom`).

#include <cstdint>
#include <utility>

#include <c10/util/Optional.h>
#include <torch/torch.h>

#include <vita/core/check.hpp>
#include <vita/nn/sam2/utils.hpp>

namespace vita::nn::sam2 {

namespace detail {
inline constexpr double pi = 3.14159265358979323846;
}  // namespace detail

/// Options of `PositionEmbeddingSine`: `PositionEmbeddingSineOptions(256)` as in every official config.
struct PositionEmbeddingSineOptions
{
    /* implicit */ PositionEmbeddingSineOptions(std::int64_t num_pos_feats) : num_pos_feats_(num_pos_feats) {}
    TORCH_ARG(std::int64_t, num_pos_feats);      ///< output channels, even; half per axis
    TORCH_ARG(double, temperature) = 10000.0;    ///< frequency base
    TORCH_ARG(bool, normalize) = true;           ///< positions divided by the extent (+1e-6)
    TORCH_ARG(c10::optional<double>, scale) = c10::nullopt;  ///< 2π when unset; only with `normalize`
};

/// The DETR-style sine encoding of an H x W grid. With F = num_pos_feats/2, positions
/// \f$y = 1..H\f$, \f$x = 1..W\f$ (normalised: \f$y' = y/(H+10^{-6})\cdot s\f$, s = 2π) and
/// \f$d_j = T^{2\lfloor j/2\rfloor/F}\f$, channel \f$j\f$ of each axis is \f$\sin(p/d_j)\f$ for even
/// j and \f$\cos(p/d_j)\f$ for odd j (interleaved). The y encoding fills channels [0, F) and the x
/// encoding [F, 2F).
///
/// Shapes: x (B, ·, H, W) (only its shape is read) → (B, num_pos_feats, H, W), a broadcast view over B.
/// No parameters. SAM2's image decoder does not use these encodings (they feed memory attention).
///
/// @code
/// vita::nn::sam2::PositionEmbeddingSine pe(256);
/// auto pos = pe(features);  // (1, 256, 64, 64)
/// @endcode
class PositionEmbeddingSineImpl : public torch::nn::Module
{
public:
    explicit PositionEmbeddingSineImpl(const PositionEmbeddingSineOptions& options) : options(options)
    {
        check_arg(options.num_pos_feats() > 0 && options.num_pos_feats() % 2 == 0, "num_pos_feats",
                  "must be positive and even");
        check_arg(options.normalize() || !options.scale().has_value(), "scale",
                  "requires normalize=true (as the official class)");
    }

    torch::Tensor forward(const torch::Tensor& x) const
    {
        check_tensor(x, "x", {"B", "C", "H", "W"});
        return encode(x.size(2), x.size(3), x.device()).unsqueeze(0).expand({x.size(0), -1, -1, -1});
    }

    /// The (num_pos_feats, h, w) encoding of an h x w grid.
    torch::Tensor encode(std::int64_t h, std::int64_t w, torch::Device device = torch::kCPU) const
    {
        const auto f = options.num_pos_feats() / 2;
        const auto opts = torch::TensorOptions().dtype(torch::kFloat32).device(device);
        auto dim_t = torch::arange(f, opts);
        dim_t = torch::pow(options.temperature(), 2 * torch::floor(dim_t / 2) / static_cast<double>(f));
        const auto axis = [&](std::int64_t n) {
            auto p = torch::arange(1, n + 1, opts);
            if (options.normalize())
                p = p / (p.slice(0, n - 1) + 1e-6) * options.scale().value_or(2 * detail::pi);
            const auto t = p.unsqueeze(1) / dim_t;  // (n, f)
            using torch::indexing::None;
            using torch::indexing::Slice;
            return torch::stack({t.index({Slice(), Slice(0, None, 2)}).sin(), t.index({Slice(), Slice(1, None, 2)}).cos()},
                                2)
                .flatten(1)  // (n, f), sin/cos interleaved
                .t();        // (f, n)
        };
        const auto pos_y = axis(h).unsqueeze(2).expand({f, h, w});
        const auto pos_x = axis(w).unsqueeze(1).expand({f, h, w});
        return torch::cat({pos_y, pos_x}, 0);
    }

    PositionEmbeddingSineOptions options;
};
TORCH_MODULE(PositionEmbeddingSine);

/// Options of `PositionEmbeddingRandom`: `PositionEmbeddingRandomOptions(128)` (prompt encoder, 256-dim).
struct PositionEmbeddingRandomOptions
{
    /* implicit */ PositionEmbeddingRandomOptions(std::int64_t num_pos_feats) : num_pos_feats_(num_pos_feats) {}
    TORCH_ARG(std::int64_t, num_pos_feats);  ///< frequencies; the output has 2 * num_pos_feats channels
    TORCH_ARG(double, scale) = 1.0;          ///< std of the Gaussian frequencies (<= 0 means 1, as official)
};

/// Random-Fourier position encoding (Tancik et al.). For coordinates c = (x, y) in [0, 1]²,
/// \f[ t = 2\pi\,(2c - 1)\,G,\qquad \mathrm{pe}(c) = [\sin t,\ \cos t], \f]
/// with G the (2, F) buffer `positional_encoding_gaussian_matrix` (row 0 multiplies x); the sin
/// block comes before the cos block (concatenated, not interleaved). G is drawn at construction
/// and must be loaded from the checkpoint.
///
/// @code
/// vita::nn::sam2::PositionEmbeddingRandom pe(128);
/// auto dense = pe->grid(64, 64);  // (256, 64, 64)
/// @endcode
class PositionEmbeddingRandomImpl : public torch::nn::Module
{
public:
    explicit PositionEmbeddingRandomImpl(const PositionEmbeddingRandomOptions& options) : options(options)
    {
        const double scale = options.scale() > 0 ? options.scale() : 1.0;
        positional_encoding_gaussian_matrix = register_buffer(
            "positional_encoding_gaussian_matrix", scale * torch::randn({2, options.num_pos_feats()}));
    }

    /// Encodes coordinates already normalised to [0, 1]: (..., 2) → (..., 2F).
    torch::Tensor encode(const torch::Tensor& coords) const
    {
        const auto t = (2 * detail::pi) * torch::matmul(2 * coords - 1, positional_encoding_gaussian_matrix);
        return torch::cat({t.sin(), t.cos()}, -1);
    }

    /// The encoding of the cell centres of an h x w grid: (2F, h, w) (official `forward(size)`).
    torch::Tensor grid(std::int64_t h, std::int64_t w) const
    {
        const auto opts = positional_encoding_gaussian_matrix.options();
        const auto y = (torch::arange(h, opts) + 0.5) / static_cast<double>(h);
        const auto x = (torch::arange(w, opts) + 0.5) / static_cast<double>(w);
        const auto xy = torch::stack({x.unsqueeze(0).expand({h, w}), y.unsqueeze(1).expand({h, w})}, -1);
        return encode(xy).permute({2, 0, 1});
    }

    /// Encodes pixel coordinates (B, N, 2) as (x, y) of an image of `image_hw` = (H, W): x is divided
    /// by W and y by H first (official `forward_with_coords`). Returns (B, N, 2F).
    torch::Tensor encode_pixels(const torch::Tensor& coords, size_hw image_hw) const
    {
        check_tensor(coords, "coords", {"B", "N", "2"});
        check_extent(coords, "coords", 2, "last", 2);
        const auto div = torch::tensor({static_cast<float>(image_hw.second), static_cast<float>(image_hw.first)},
                                       positional_encoding_gaussian_matrix.options());
        return encode(coords.to(torch::kFloat32) / div);
    }

    PositionEmbeddingRandomOptions options;
    torch::Tensor positional_encoding_gaussian_matrix;
};
TORCH_MODULE(PositionEmbeddingRandom);

}  // namespace vita::nn::sam2
