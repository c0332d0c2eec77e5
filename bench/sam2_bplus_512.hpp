#pragma once
// The SAM2.1 Hiera-B+ image model at 512x512 (random weights, seed 0, eval mode) that the torch
// benchmarks measure, built once per program.
#include <cstdint>

#include <torch/torch.h>

#include <vita/nn/sam2/config.hpp>
#include <vita/nn/sam2/sam2_image_model.hpp>

namespace vita::bench {

inline constexpr std::int64_t sam2_side = 512;

inline vita::nn::sam2::Sam2ImageModel& sam2_bplus_512()
{
    namespace sam2 = vita::nn::sam2;
    static sam2::Sam2ImageModel model = [] {
        torch::manual_seed(0);
        sam2::Sam2ImageModel m(sam2::base_plus(sam2::model_version::sam2_1, sam2_side));
        m->eval();
        return m;
    }();
    return model;
}

}  // namespace vita::bench
