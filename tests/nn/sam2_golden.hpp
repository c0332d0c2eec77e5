#pragma once
// Test-local reader of the SAM2 golden tensors (tests/data/sam2/golden.bin + golden_index.txt,
// see tests/data/sam2/README.md) and the small configuration they were produced with.
#include <cstdint>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <torch/torch.h>

#include <vita/nn/sam2/config.hpp>
#include <vita/nn/sam2/sam2_image_model.hpp>

namespace vita::test {

/// Every golden tensor by name: float32 blobs, little-endian, shapes from the index.
class sam2_golden
{
public:
    sam2_golden()
    {
        const std::string dir = std::string(VITA_TEST_DATA_DIR) + "/sam2/";
        std::ifstream bin(dir + "golden.bin", std::ios::binary);
        bin.seekg(0, std::ios::end);
        std::vector<float> data(static_cast<std::size_t>(bin.tellg()) / sizeof(float));
        bin.seekg(0);
        bin.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(data.size() * sizeof(float)));
        if (!bin)
            throw std::runtime_error("cannot read " + dir + "golden.bin");
        std::ifstream index(dir + "golden_index.txt");
        std::string name;
        std::int64_t offset = 0, rank = 0;
        while (index >> name >> offset >> rank) {
            std::vector<std::int64_t> shape(static_cast<std::size_t>(rank));
            for (auto& s : shape)
                index >> s;
            const auto n = vita::numel(shape);
            if (offset + n > static_cast<std::int64_t>(data.size()))
                throw std::runtime_error("golden tensor " + name + " runs past the end of golden.bin");
            tensors_[name] = torch::from_blob(data.data() + offset, shape, torch::kFloat32).clone();
        }
        if (tensors_.empty())
            throw std::runtime_error("cannot read " + dir + "golden_index.txt");
    }

    const torch::Tensor& operator[](const std::string& name) const
    {
        const auto it = tensors_.find(name);
        if (it == tensors_.end())
            throw std::runtime_error("no golden tensor named " + name);
        return it->second;
    }

    bool contains(const std::string& name) const { return tensors_.count(name) != 0; }

    /// Names starting with `prefix`.
    std::vector<std::string> names(const std::string& prefix) const
    {
        std::vector<std::string> out;
        for (const auto& kv : tensors_)
            if (kv.first.rfind(prefix, 0) == 0)
                out.push_back(kv.first);
        return out;
    }

private:
    std::map<std::string, torch::Tensor> tensors_;
};

/// The golden data, read once.
inline const sam2_golden& golden()
{
    static const sam2_golden g;
    return g;
}

/// The small configuration of the golden data: a Hiera with embed_dim 8, 2 heads, stages
/// (1, 2, 3, 2), global block 4, windows (8, 4, 6, 3) (padding, cropping, the lagging window and
/// all three query poolings occur at 128x128), a 32-channel neck and a 32-dim decoder.
inline vita::nn::sam2::Sam2ImageModelOptions golden_options()
{
    using namespace vita::nn::sam2;
    const auto trunk = HieraOptions()
                           .embed_dim(8)
                           .num_heads(2)
                           .stages({1, 2, 3, 2})
                           .global_att_blocks({4})
                           .window_spec({8, 4, 6, 3})
                           .window_pos_embed_bkg_spatial_size({7, 7});
    const auto neck = FpnNeckOptions(32, {64, 32, 16, 8}).position_encoding(PositionEmbeddingSineOptions(32));
    return Sam2ImageModelOptions(trunk, neck)
        .image_size(128)
        .transformer(TwoWayTransformerOptions().embedding_dim(32).num_heads(4).mlp_dim(64))
        .mask_decoder(MaskDecoderOptions(32).iou_head_hidden_dim(32));
}

/// The golden model: `golden_options()` with every parameter and buffer copied from "model.<key>"
/// (all keys must match both ways), in eval mode.
inline vita::nn::sam2::Sam2ImageModel golden_model()
{
    vita::nn::sam2::Sam2ImageModel model(golden_options());
    const auto& g = golden();
    torch::NoGradGuard no_grad;
    std::size_t copied = 0;
    const auto copy = [&](const std::string& key, torch::Tensor& t) {
        const auto& src = g["model." + key];
        if (src.sizes() != t.sizes())
            throw std::runtime_error("golden model." + key + " has another shape than the module's");
        t.copy_(src);
        ++copied;
    };
    for (auto& item : model->named_parameters())
        copy(item.key(), item.value());
    for (auto& item : model->named_buffers())
        copy(item.key(), item.value());
    if (copied != g.names("model.").size())
        throw std::runtime_error("the golden state dict has keys that the module does not have");
    model->eval();
    return model;
}

/// max |a - b|, after checking that the shapes agree.
inline double max_abs_diff(const torch::Tensor& a, const torch::Tensor& b)
{
    if (a.sizes() != b.sizes())
        throw std::runtime_error("shape mismatch: " + vita::to_string(a.sizes().vec()) + " vs " +
                                 vita::to_string(b.sizes().vec()));
    return (a.to(torch::kFloat32) - b).abs().max().item<double>();
}

/// The parity bound of the issue: float32 outputs agree to 1e-4.
inline constexpr double sam2_tolerance = 1e-4;

}  // namespace vita::test
