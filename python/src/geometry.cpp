// vita.geometry: the geometric pseudo-labels of vita::geometry on numpy arrays, on the arrays' own
// memory (C order; an F-ordered array is copied once into C order, since the host core reads rows),
// with the GIL released for the whole computation.
#include "bindings.hpp"

#include <vita/geometry/pseudo_labels.hpp>

#include <array>
#include <cstdint>
#include <memory>

#include <vita_python/docstrings.hpp>

namespace vita_python {

namespace {

/// An (H, W) numpy array as a row-major view: the array's memory when C-contiguous, else a C-order
/// copy for an F-contiguous one; a ValueError naming `name` for another rank, dtype or layout.
template <class T>
struct host_image
{
    py::array array;  ///< the array whose memory is read (the argument, or its C-order copy)
    vita::geometry::image_view<const T> view;
    bool copied = false;
};

template <class T>
host_image<T> host_view(const py::array& a, const char* name)
{
    if (a.ndim() != 2)
        throw py::value_error("argument '" + std::string(name) + "' has " + std::to_string(a.ndim()) +
                              " dimensions but expected 2, (H, W)");
    host_image<T> out{a, {}, false};
    if (!(a.flags() & py::array::c_style)) {
        if (!(a.flags() & py::array::f_style))
            throw py::value_error("argument '" + std::string(name) +
                                  "' is neither C- nor F-contiguous; expected a contiguous (H, W) array "
                                  "(numpy.ascontiguousarray)");
        out.array = py::array_t<T, py::array::c_style>(a);  // one copy into C order
        out.copied = true;
    }
    out.view = {static_cast<const T*>(out.array.data()), a.shape(0), a.shape(1)};
    return out;
}

template <class T>
py::array to_numpy(vita::geometry::image<T>&& im)
{
    auto* owner = new std::vector<T>(std::move(im.values));
    py::capsule free(owner, [](void* p) { delete static_cast<std::vector<T>*>(p); });
    return py::array_t<T>({im.rows, im.cols}, owner->data(), free);
}

std::string dtype_name(const py::array& a) { return a.attr("dtype").attr("name").cast<std::string>(); }

struct labeler_settings
{
    vita::geometry::depth_kind input;
    std::optional<std::array<double, 4>> intrinsics;
    vita::geometry::scale_rule scale;
    double beta;
    std::optional<double> depth_quantum;
    bool fallback;
};

template <class Labeler>
Labeler configured(Labeler labeler, const labeler_settings& s)
{
    labeler.input = s.input;
    labeler.scale = s.scale;
    labeler.beta = s.beta;
    labeler.depth_quantum = s.depth_quantum;
    if (s.fallback)
        labeler.fallback = vita::geometry::prior_region{};
    return labeler;
}

/// The labeler of the settings' projection with the plane fit `fit`, on the host views (no GIL).
template <class T, class Fit>
vita::geometry::pseudo_labels_result<vita::geometry::image<T>> run(const host_image<T>& depth,
                                                                   const host_image<std::uint8_t>& mask,
                                                                   const labeler_settings& s, const Fit& fit)
{
    namespace g = vita::geometry;
    py::gil_scoped_release release;
    if (s.intrinsics) {
        const auto [fx, fy, cx, cy] = *s.intrinsics;
        auto labeler = configured(g::pseudo_labeler<g::pinhole, Fit>{}, s);
        labeler.projection = g::pinhole{fx, fy, cx, cy};
        labeler.plane_fit = fit;
        return labeler(depth.view, mask.view);
    }
    auto labeler = configured(g::pseudo_labeler<g::pseudo_3d, Fit>{}, s);
    labeler.plane_fit = fit;
    return labeler(depth.view, mask.view);
}

template <class T>
py::dict label(const py::array& depth_array, const py::array& mask_array, const labeler_settings& s,
               py::handle plane_fit)
{
    namespace g = vita::geometry;
    const auto depth = host_view<T>(depth_array, "depth");
    const auto mask = host_view<std::uint8_t>(mask_array, "traversable");
    g::pseudo_labels_result<g::image<T>> r;
    if (py::isinstance<g::least_squares>(plane_fit))
        r = run(depth, mask, s, plane_fit.cast<g::least_squares>());
    else if (py::isinstance<g::irls>(plane_fit))
        r = run(depth, mask, s, plane_fit.cast<g::irls>());
    else
        throw py::type_error("argument 'plane_fit' is a " + py::cast<std::string>(py::repr(py::type::of(plane_fit))) +
                             "; expected vita.geometry.least_squares() or vita.geometry.irls()");
    py::dict out;
    out["slope"] = to_numpy(std::move(r.slope));
    out["elevation"] = to_numpy(std::move(r.elevation));
    out["valid"] = to_numpy(std::move(r.valid));
    out["plane_normal"] = py::make_tuple(r.plane.normal.x, r.plane.normal.y, r.plane.normal.z);
    out["plane_offset"] = r.plane.offset;
    out["median_inverse_depth"] = r.median_inverse_depth;
    out["valid_pixels"] = r.valid_pixels;
    out["used_fallback"] = r.used_fallback;
    out["depth_quantum"] = r.depth_quantum;
    out["copied"] = depth.copied || mask.copied;
    return out;
}

}  // namespace

void bind_geometry(py::module_& m)
{
    namespace g = vita::geometry;
    py::enum_<g::depth_kind>(m, "depth_kind", doc::geometry::depth_kind)
        .value("depth", g::depth_kind::depth, "z (metric or relative, up to scale): converted with d = 1/z")
        .value("inverse_depth", g::depth_kind::inverse_depth,
               "d = 1/z or an affine-invariant disparity (Depth Anything relative models): used as is");
    py::enum_<g::scale_rule>(m, "scale_rule", doc::geometry::scale_rule)
        .value("median", g::scale_rule::median, "d' = d / median(d) over valid pixels")
        .value("none", g::scale_rule::none, "d as given (metric depth with intrinsics: h in metres)");

    policy_class<g::least_squares>(m, "least_squares", doc::geometry::least_squares);
    policy_class<g::irls>(m, "irls", doc::geometry::irls, param<g::irls>("iterations", &g::irls::iterations),
                          param<g::irls>("tukey_c", &g::irls::tukey_c));

    const g::paper_pseudo_labeler defaults{};
    m.def(
        "pseudo_labels",
        [](const py::array& depth, const py::array& traversable, g::depth_kind depth_kind,
           std::optional<std::array<double, 4>> intrinsics, py::handle plane_fit, g::scale_rule scale, double beta,
           std::optional<double> depth_quantum, bool fallback) {
            const labeler_settings s{depth_kind, intrinsics, scale, beta, depth_quantum, fallback};
            const auto dtype = depth.dtype();
            if (!traversable.dtype().is(py::dtype::of<std::uint8_t>()) && !traversable.dtype().is(py::dtype::of<bool>()))
                throw py::value_error("argument 'traversable' has dtype " + dtype_name(traversable) +
                                      "; expected uint8 or bool (non-zero = traversable)");
            if (dtype.is(py::dtype::of<float>()))
                return label<float>(depth, traversable, s, plane_fit);
            if (dtype.is(py::dtype::of<double>()))
                return label<double>(depth, traversable, s, plane_fit);
            throw py::value_error("argument 'depth' has dtype " + dtype_name(depth) +
                                  "; expected float32 or float64");
        },
        py::arg("depth"), py::arg("traversable"), py::arg("depth_kind") = defaults.input, py::arg("intrinsics") = py::none(),
        py::arg("plane_fit") = defaults.plane_fit, py::arg("scale") = defaults.scale, py::arg("beta") = defaults.beta, py::arg("depth_quantum") = py::none(),
        py::arg("fallback") = false, doc::geometry::pseudo_labeler);
}

}  // namespace vita_python
