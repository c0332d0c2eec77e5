#pragma once
/// @file
/// The plain multi-layer perceptron of SAM2 (official `sam2_utils.py: MLP`).

#include <cstdint>

#include <torch/torch.h>

#include <vita/core/check.hpp>

namespace vita::nn::sam2 {

namespace detail {

/// `layer(x)`, computed by oneDNN (`mkldnn_linear`) for large float32 CPU inputs when autograd is
/// off (NoGradGuard / InferenceMode) and LibTorch has oneDNN: on a CPU build whose BLAS is
/// OpenBLAS this is 1.5-2x faster than `torch::linear`. Same maths (only the summation order
/// differs); everything else falls back to `torch::linear`.
inline torch::Tensor linear(const torch::nn::Linear& layer, const torch::Tensor& x)
{
    constexpr std::int64_t min_rows = 256;  // below this the layout conversions do not pay
    const auto k = x.size(-1);
    if (at::hasMKLDNN() && at::globalContext().userEnabledMkldnn() && !torch::GradMode::is_enabled() &&
        x.device().is_cpu() && x.scalar_type() == torch::kFloat32 && layer->weight.scalar_type() == torch::kFloat32 &&
        x.numel() / k >= min_rows) {
        auto sizes = x.sizes().vec();
        sizes.back() = layer->weight.size(0);
        const auto y = torch::mkldnn_linear(x.reshape({-1, k}).contiguous().to_mkldnn(), layer->weight, layer->bias);
        return y.to_dense().view(sizes);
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
    TORCH_ARG(bool, sigmoid_output) = false;        ///< a sigmoid after the last layer
};

/// `num_layers` Linear layers (with bias), the activation after all but the last:
/// \f[ y = L_n(\phi(\dots\phi(L_1 x))), \f] then optionally a sigmoid.
///
/// Shapes: x (..., input_dim) → (..., output_dim). Parameters `layers.{i}.weight/bias`.
///
/// @code
/// vita::nn::sam2::Mlp mlp(vita::nn::sam2::MlpOptions(256, 256, 4, 3).sigmoid_output(true));
/// auto iou = mlp(torch::randn({1, 256}));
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
        return options.sigmoid_output() ? torch::sigmoid(x) : x;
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
