#pragma once
/// @file
/// The segments of a rendered frame that a promptable segmentation model is trained on: every
/// object instance, and every connected region of one "stuff" class (terrain, water, sky), with
/// the tiny ones dropped. No traversability label is used: these are the synthetic world's
/// analogue of SA-1B's class-agnostic masks (`vita sam2 pretrain`, docs/nn/sam2.md).
///
/// @code
/// auto f = vita::synth::render(vita::synth::generate_scene(7, {}));
/// vita::synth::segmentation s = vita::synth::segments_of(f);   // s.label: -1 or 0 … s.count() − 1 per pixel
/// @endcode

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <vita/core/check.hpp>
#include <vita/synth/classes.hpp>
#include <vita/synth/render.hpp>

namespace vita::synth {

/// Which segments of a frame count.
struct segment_options
{
    /// A segment needs at least `min_area_fraction` of the image's pixels (and at least
    /// `min_area_pixels`); smaller ones are dropped: a handful of pixels at 128² is a blade of
    /// grass or a speck of a far rock, whose only learnable answer is "the pixel I clicked".
    /// SAM's own automatic masks drop regions below 100 px at 1024² (≈ 1e-4); here the images are
    /// 64× smaller in area, so the default is higher. In [0, 1).
    double min_area_fraction = 0.002;
    std::size_t min_area_pixels = 16;  ///< > 0
    bool include_sky = true;           ///< sky regions are segments too (SA-1B masks sky as well)
};

inline void check(const segment_options& o)
{
    check_arg(o.min_area_fraction >= 0.0 && o.min_area_fraction < 1.0, "min_area_fraction",
              "is " + std::to_string(o.min_area_fraction) + " but must be in [0, 1)");
    check_arg(o.min_area_pixels > 0, "min_area_pixels", "must be > 0");
}

/// A frame's segments as a label image.
struct segmentation
{
    int width = 0, height = 0;
    std::vector<std::int32_t> label;         ///< H × W: the segment of each pixel, −1 for none (dropped or unsegmented)
    std::vector<std::size_t> area;           ///< pixels per segment
    std::vector<semantic_class> classes;     ///< the class of each segment (an object's: its first pixel's)
    std::vector<bool> is_object;             ///< true for an object instance, false for a stuff region

    std::size_t count() const { return area.size(); }
};

/// The segments of `f`:
/// - **objects**: the pixels of one instance id > 0 (a tree's trunk and crown together, as the
///   world defines an object), whether or not they are connected in the image;
/// - **stuff**: the 4-connected components of one semantic class among the pixels of instance 0
///   (terrain classes, water, and sky unless `include_sky` is false).
/// Then every segment smaller than max(`min_area_pixels`, `min_area_fraction` · H · W) is dropped
/// and the rest renumbered in order of first appearance (row-major). Throws
/// `vita::argument_error` for an empty frame or bad options.
inline segmentation segments_of(const frame& f, const segment_options& o = {})
{
    check(o);
    check_arg(f.width > 0 && f.height > 0 && f.semantic.size() == f.pixels() && f.instance.size() == f.pixels(),
              "frame", "must have width, height and per-pixel semantic and instance maps");
    const std::size_t n = f.pixels();
    const auto w = static_cast<std::size_t>(f.width);
    std::vector<std::int32_t> raw(n, -1);
    std::vector<std::size_t> area;
    std::vector<semantic_class> classes;
    std::vector<bool> object;
    std::vector<std::int32_t> of_instance;  // instance id → raw segment
    std::vector<std::size_t> stack;
    for (std::size_t i = 0; i < n; ++i) {
        if (raw[i] >= 0)
            continue;
        const auto cls = static_cast<semantic_class>(f.semantic[i]);
        if (f.instance[i] > 0) {
            const std::size_t id = f.instance[i];
            if (of_instance.size() <= id)
                of_instance.resize(id + 1, -1);
            if (of_instance[id] < 0) {
                of_instance[id] = static_cast<std::int32_t>(area.size());
                area.push_back(0);
                classes.push_back(cls);
                object.push_back(true);
            }
            raw[i] = of_instance[id];
            ++area[static_cast<std::size_t>(raw[i])];
            continue;
        }
        if (cls == semantic_class::unlabelled || (cls == semantic_class::sky && !o.include_sky))
            continue;
        // Flood fill of the 4-connected stuff region of this class.
        const auto seg = static_cast<std::int32_t>(area.size());
        area.push_back(0);
        classes.push_back(cls);
        object.push_back(false);
        raw[i] = seg;
        stack.assign(1, i);
        while (!stack.empty()) {
            const std::size_t p = stack.back();
            stack.pop_back();
            ++area[static_cast<std::size_t>(seg)];
            const std::size_t x = p % w;
            const auto visit = [&](std::size_t q) {
                if (raw[q] < 0 && f.instance[q] == 0 && f.semantic[q] == f.semantic[i]) {
                    raw[q] = seg;
                    stack.push_back(q);
                }
            };
            if (x > 0) visit(p - 1);
            if (x + 1 < w) visit(p + 1);
            if (p >= w) visit(p - w);
            if (p + w < n) visit(p + w);
        }
    }
    const auto min_area = std::max(o.min_area_pixels,
                                   static_cast<std::size_t>(std::ceil(o.min_area_fraction * static_cast<double>(n))));
    segmentation s;
    s.width = f.width;
    s.height = f.height;
    std::vector<std::int32_t> renumber(area.size(), -1);
    for (std::size_t k = 0; k < area.size(); ++k)
        if (area[k] >= min_area) {
            renumber[k] = static_cast<std::int32_t>(s.area.size());
            s.area.push_back(area[k]);
            s.classes.push_back(classes[k]);
            s.is_object.push_back(object[k]);
        }
    s.label.resize(n);
    for (std::size_t i = 0; i < n; ++i)
        s.label[i] = raw[i] < 0 ? -1 : renumber[static_cast<std::size_t>(raw[i])];
    return s;
}

}  // namespace vita::synth
