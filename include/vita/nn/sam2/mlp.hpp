#pragma once
/// @file
/// The plain multi-layer perceptron of SAM2 (official `sam2_utils.py: MLP`).

#include <cstdint>

#include <torch/torch.h>

#include <vita/core/check.hpp>
#include <vita/nn/sam2/utils.hpp>

namespace vita::nn::sam2 {

namespace detail {

/// `layer(x)`, computed by oneDNN for inference (`use_onednn`) on at least 256 tokens: the tokens
/// (T, k) are the channels-last memory of a (1, k, T, 1) image and the layer a 1x1 convolution
/// (`mkldnn_convolution`, dense in and out, so no layout conversions). Same maths (only the
/// summation order differs); everything else falls back to `torch::linear`. On one core (2026-12-22, Hiera-B+ shapes at 512², T ≥ 1024) this ran
/// at 170–214 GFLOP/s, against 93–110 for `torch::linear` on OpenBLAS and 159–203 for
/// `mkldnn_linear` with its conversions to and from oneDNN's layout.
inline torch::Tensor linear(const torch::nn::Linear& layer, const torch::Tensor& x)
{
    constexpr std::int64_t min_rows = 256;  // below this oneDNN's set-up does not pay
    const auto k = x.size(-1);
    if (use_onednn(x) && layer->weight.scalar_type() == torch::kFloat32 && x.numel() / k >= min_rows) {
        const auto n = layer->weight.size(0);
        const auto tokens = x.reshape({-1, k}).contiguous();
        const auto image = tokens.view({1, -1, 1, k}).permute({0, 3, 1, 2});  // (1, k, T, 1), channels-last
        const auto y = torch::mkldnn_convolution(image, layer->weight.view({n, k, 1, 1}), layer->bias, {0, 0},
                                                 {1, 1}, {1, 1}, 1);
        auto sizes = x.sizes().vec();
        sizes.back() = n;
        return y.permute({0, 2, 3, 1}).reshape(sizes);
    }
    return layer.ptr()->forward(x);
}

}  // namespace detail

/// The activation between the layers of an `Mlp`: ReLU (the official default: two-way transformer,
/// hypernetworks, IoU and object-score heads) or exact-erf GELU (the Hiera blocks).
enum class activation { relu, gelu };

/// Options of `Mlp`: `MlpOptions(256, 256, 32, 3).act(activation::relu)`.
struct MlpOptions
{
    MlpOptions(std::int64_t input_dim, std::int64_t hidden_dim, std::int64_t output_dim, std::int64_t num_layers)
        : input_dim_(input_dim), hidden_dim_(hidden_dim), output_dim_(output_dim), num_layers_(num_layers)
    {
    }
    TORCH_ARG(std::int64_t, input_dim);
    TORCH_ARG(std::int64_t, hidden_dim);
    TORCH_ARG(std::int64_t, output_dim);
    TORCH_ARG(std::int64_t, num_layers);            ///< >= 1 Linear layers
    TORCH_ARG(activation, act) = activation::relu;  ///< after every layer but the last
};

/// `num_layers` Linear layers (with bias), the activation after all but the last:
/// \f[ y = L_n(\phi(\dots\phi(L_1 x))). \f] (The official MLP's `sigmoid_output` is applied by
/// its one user, the mask decoder, which also needs the IoU head's logits.)
///
/// Shapes: x (..., input_dim) → (..., output_dim). Parameters `layers.{i}.weight/bias`.
///
/// @code
/// vita::nn::sam2::Mlp mlp(vita::nn::sam2::MlpOptions(256, 256, 4, 3));
/// auto y = mlp(torch::randn({1, 256}));
/// @endcode
class MlpImpl : public torch::nn::Module
{
public:
    explicit MlpImpl(const MlpOptions& options)
        : options(options), layers(register_module("layers", make_layers(options)))
    {
    }

    torch::Tensor forward(torch::Tensor x)
    {
        const auto n = layers->size();
        for (std::size_t i = 0; i < n; ++i) {
            x = detail::linear(torch::nn::Linear(layers->ptr<torch::nn::LinearImpl>(i)), x);
            if (i + 1 < n)
                x = options.act() == activation::relu ? torch::relu(x) : torch::gelu(x);
        }
        return x;
    }

    MlpOptions options;
    torch::nn::ModuleList layers;

private:
    static torch::nn::ModuleList make_layers(const MlpOptions& o)
    {
        check_arg(o.num_layers() >= 1, "num_layers", "must be >= 1");
        torch::nn::ModuleList list;
        for (std::int64_t i = 0; i < o.num_layers(); ++i)
            list->push_back(torch::nn::Linear(i == 0 ? o.input_dim() : o.hidden_dim(),
                                              i + 1 == o.num_layers() ? o.output_dim() : o.hidden_dim()));
        return list;
    }
};
TORCH_MODULE(Mlp);

}  // namespace vita::nn::sam2
