#pragma once
/// @file
/// The skip rule for the video-only tensors of the official SAM2 checkpoints.
///
/// `sam2_hiera_*.pt` and `sam2.1_hiera_*.pt` hold the whole `SAM2Base` (see
/// facebookresearch/sam2, `sam2/modeling/sam2_base.py`). An image model loads the image encoder,
/// `no_mem_embed` (added to the stride-16 features of a single image), the prompt encoder and the
/// mask decoder (with `conv_s0`/`conv_s1`), and leaves out what only the video predictor uses:
/// - `memory_attention.*` and `memory_encoder.*` (the memory bank);
/// - `maskmem_tpos_enc`, `no_mem_pos_enc` (memory position encodings);
/// - `no_obj_ptr`, `obj_ptr_proj.*`, `obj_ptr_tpos_proj.*` (object pointers), `mask_downsample.*`
///   (mask prompts turned into pointers), `no_obj_embed_spatial` (SAM2.1 only).
/// These are the 160 `VID` tensors of the b+ key list; SAM2 v1 files lack the last and
/// `obj_ptr_tpos_proj.*`. `no_mem_embed` is not among them: the image path needs it.
///
/// @code
/// vita::nn::checkpoint::load_options options{/*strict=*/true, vita::nn::checkpoint::sam2_video_only{}};
/// @endcode

#include <array>
#include <string>

namespace vita::nn::checkpoint {

/// True for a key of SAM2's video-only parts (listed in the file comment).
struct sam2_video_only
{
    bool operator()(const std::string& key) const
    {
        // The first component of the key: a top-level module or tensor of SAM2Base.
        static constexpr std::array<const char*, 9> video_only{
            "memory_attention", "memory_encoder",  "maskmem_tpos_enc",  "no_mem_pos_enc",      "no_obj_ptr",
            "obj_ptr_proj",     "obj_ptr_tpos_proj", "mask_downsample", "no_obj_embed_spatial"};
        const std::string head = key.substr(0, key.find('.'));
        for (const char* name : video_only)
            if (head == name)
                return true;
        return false;
    }
};

}  // namespace vita::nn::checkpoint
