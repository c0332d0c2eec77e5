// vita.synth: one scene of the synthetic off-road world (vita::synth) as numpy arrays.
#include "bindings.hpp"

#include <vita/synth/dataset.hpp>

#include <vector>

namespace vita_python {

namespace {

/// `values` (H·W·channels of them) as an (H, W) or (H, W, channels) array that owns them (no copy).
template <class T>
py::array image_array(std::vector<T>&& values, int height, int width, int channels = 1)
{
    auto* owner = new std::vector<T>(std::move(values));
    py::capsule free(owner, [](void* p) { delete static_cast<std::vector<T>*>(p); });
    std::vector<py::ssize_t> shape{height, width};
    if (channels > 1)
        shape.push_back(channels);
    return py::array_t<T>(shape, owner->data(), free);
}

}  // namespace

void bind_synth(py::module_& m)
{
    namespace s = vita::synth;
    py::enum_<s::biome> biome(m, "biome", "The biomes of the synthetic world.");
    for (const s::biome b : s::all_biomes)
        biome.value(std::string(s::name_of(b)).c_str(), b);

    const s::dataset_options defaults{};
    m.def(
        "scene",
        [](std::uint64_t seed, s::biome b, int size) {
            s::dataset_options o;
            o.size = size;
            o.scenes = 1;
            s::check(o);
            s::sample x;
            {
                py::gil_scoped_release release;
                x = s::make_sample(o, s::scene_ticket{0, "scene", b, seed});
            }
            const int h = x.truth.height, w = x.truth.width;
            py::dict out;
            out["rgb"] = image_array(std::move(x.truth.rgb), h, w, 3);
            out["depth"] = image_array(std::move(x.truth.depth), h, w);
            out["inverse_depth"] = image_array(std::move(x.truth.inverse_depth), h, w);
            out["normal"] = image_array(std::move(x.truth.normal), h, w, 3);
            out["semantic"] = image_array(std::move(x.truth.semantic), h, w);
            out["instance"] = image_array(std::move(x.truth.instance), h, w);
            out["slope"] = image_array(std::move(x.truth.slope), h, w);
            out["elevation"] = image_array(std::move(x.truth.elevation), h, w);
            out["shadow"] = image_array(std::move(x.truth.shadow), h, w);
            out["teacher_inverse_depth"] = image_array(std::move(x.teacher.inverse_depth), h, w);
            out["traversable"] = image_array(std::move(x.traversable), h, w);
            out["evaluation"] = image_array(std::move(x.evaluation), h, w);
            py::dict annotators;
            for (std::size_t a = 0; a < x.annotators.size(); ++a)
                annotators[py::str(o.annotators[a].name)] = image_array(std::move(x.annotators[a]), h, w);
            out["annotators"] = annotators;
            return out;
        },
        py::arg("seed"), py::arg("biome") = s::biome::forest, py::arg("size") = defaults.size,
        "One scene of the synthetic off-road world (docs/synth.md), rendered and labelled: a dict of numpy arrays "
        "(H = W = size): rgb (H, W, 3) uint8; depth (metric z, m; 0 = sky), inverse_depth, slope (degrees), "
        "elevation (m) float32; normal (H, W, 3); semantic (class ids), instance (uint16), shadow, traversable, "
        "evaluation (0/1 uint8); teacher_inverse_depth (the simulated depth teacher, NaN = missing); annotators "
        "(name -> 0/1 label). Deterministic: the same seed and size give the same scene.");
}

}  // namespace vita_python
