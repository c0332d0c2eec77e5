#pragma once
/// @file
/// The inference post-processing of ViTA: K semantic logit maps and 2 geometric logit maps to the
/// mean probability P, the uncertainty, the confidence C and the traversability score T — once
/// generically on any backend, once as a fused two-pass loop over contiguous host memory. Both call
/// the same policy objects, so every formula exists once.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include <vita/backend/backend.hpp>
#include <vita/backend/scalar.hpp>
#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/core/shape.hpp>
#include <vita/fusion/conservative_product.hpp>
#include <vita/pipeline/detail/lanes.hpp>
#include <vita/uncertainty/confidence.hpp>
#include <vita/uncertainty/moments.hpp>
#include <vita/uncertainty/normalization.hpp>
#include <vita/uncertainty/variance.hpp>

namespace vita::pipeline {

/// The four maps of the post-processing, each (H, W) or (B, H, W).
template <class X>
struct postprocess_result
{
    X probability;     ///< P = mean_k σ(M_k)
    X uncertainty;     ///< u = measure(P, p_var) before normalisation (p_var for the paper)
    X confidence;      ///< C = 1 − α·u/(max u + ε)
    X traversability;  ///< T = fusion(C, P, R_slope, R_elev)
};

namespace detail {

/// Throws unless the geometric logits have the semantic shape with K replaced by 2.
inline void check_geometric(const shape_t& geometric, const shape_t& semantic, int hypothesis_axis)
{
    shape_t expected = semantic;
    expected[hypothesis_axis] = 2;
    if (geometric != expected)
        throw shape_error("argument 'geometric_logits' has shape " + to_string(geometric) + " but expected " +
                          to_string(expected) + (hypothesis_axis == 0 ? " = (2, H, W)" : " = (B, 2, H, W)") +
                          " for 'semantic_logits' of shape " + to_string(semantic));
}

}  // namespace detail

/// ViTA's inference post-processing, assembled from an uncertainty measure and a fusion policy.
///
/// \f[ \mathbf{P} = \tfrac1K\textstyle\sum_k\sigma(\mathbf{M}_k),\quad
///     \mathbf{p}_{\text{var}} = \tfrac1K\textstyle\sum_k(\sigma(\mathbf{M}_k)-\mathbf{P})^2,\quad
///     u = \text{measure}(\mathbf{P}, \mathbf{p}_{\text{var}}),\quad
///     \mathbf{C} = 1 - \alpha\frac{u}{\max_{\text{image}} u + \epsilon},\quad
///     \mathbf{T} = \text{fuse}\bigl(\mathbf{C}, \mathbf{P}, \sigma(\mathbf{G}_{\text{slope}}), \sigma(\mathbf{G}_{\text{elev}})\bigr) \f]
/// Paper: Sections III-D (uncertainty estimation) and III-F (traversability score fusion); the
/// defaults (`uncertainty::variance`, α = 0.7, ε = 1e-6, `fusion::conservative_product`) are the paper's.
///
/// Shapes: `semantic_logits` M is (K, H, W) or (B, K, H, W) with K >= 2 (K = 3 in the paper);
/// `geometric_logits` G is (2, H, W) or (B, 2, H, W), channel 0 the slope risk and channel 1 the
/// elevation risk (R = σ(G)). Every map of the result is (H, W) or (B, H, W); the normalisation
/// maximum is taken per image. Throws `vita::shape_error` for other shapes or K < 2 and
/// `vita::argument_error` for NaN/Inf logits, each naming the argument.
///
/// Parameters: the four public members are the policies, all read at every call; change e.g.
/// `confidence.alpha` freely between calls.
///
/// - `operator()` runs on any backend (Eigen, xtensor, LibTorch with autograd, ...).
/// - `fused` runs on contiguous row-major host memory (an Eigen `Tensor`/`TensorMap`'s `data()`, an
///   `xt::xarray`'s `data()`, a raw buffer) in two passes over the pixels: the first computes P and
///   u and the per-image maximum, the second C and T. It calls the same policy objects on lanes
///   of 64 bytes of pixels and, for the remainder, on single pixels through the scalar backend,
///   so it agrees with `operator()` to rounding.
///
/// @code
/// vita::pipeline::postprocess<> post;                       // the paper's configuration
/// auto out = post(semantic_logits, geometric_logits);      // out.traversability: (H, W)
/// auto fast = post.fused(sem.data(), geo.data(), {3, H, W});
/// @endcode
template <class Measure = uncertainty::variance, class Fusion = fusion::conservative_product>
struct postprocess
{
    Measure measure{};                          ///< u = measure(P, p_var)
    uncertainty::per_image_max normalize{};     ///< ũ = u / (max u + ε), ε = 1e-6
    uncertainty::confidence confidence{};       ///< C = 1 − α ũ, α = 0.7
    Fusion fuse{};                              ///< T = fuse(C, P, R_slope, R_elev)

    /// The post-processing on any backend; returns evaluated maps of the semantic logits' backend.
    template <class Semantic, class Geometric>
    auto operator()(const Semantic& semantic_logits, const Geometric& geometric_logits) const
    {
        using B = backend_for_t<Semantic>;
        const int axis = uncertainty::detail::check_hypotheses<B>(semantic_logits, "semantic_logits");
        detail::check_geometric(backend_for_t<Geometric>::shape(geometric_logits), B::shape(semantic_logits), axis);
        check_arg(backend_for_t<Geometric>::all_finite(geometric_logits), "geometric_logits",
                  "has NaN or Inf values; expected finite values");

        auto m = uncertainty::detail::moments_along<B>(B::sigmoid(semantic_logits), axis);
        auto u = measure(m.mean, m.variance);
        auto c = confidence(normalize(u));
        const auto risk = B::sigmoid(geometric_logits);
        auto t = fuse(c, m.mean, B::select(risk, axis, 0), B::select(risk, axis, 1));
        return postprocess_result<decltype(m.mean)>{std::move(m.mean), std::move(u), std::move(c), std::move(t)};
    }

    /// The fused two-pass post-processing over contiguous row-major host memory.
    ///
    /// `semantic_logits` holds numel(`semantic_shape`) values, (K, H, W) or (B, K, H, W);
    /// `geometric_logits` holds the matching (2, H, W) or (B, 2, H, W) values. Returns the four
    /// maps as row-major vectors of B·H·W values. T is float or double. The pixels go through the
    /// policies 64 bytes at a time (16 floats or 8 doubles, see <vita/pipeline/detail/lanes.hpp>),
    /// the remainder one by one through the scalar backend.
    ///
    /// `reuse` recycles the vectors of an earlier result (value in, value out): in a loop over
    /// frames, `out = post.fused(sem, geo, shape, std::move(out));` allocates nothing after the
    /// first frame, which at 512×512 saves more time than the arithmetic takes.
    template <class T>
    postprocess_result<std::vector<T>> fused(const T* semantic_logits, const T* geometric_logits,
                                             const shape_t& semantic_shape,
                                             postprocess_result<std::vector<T>> reuse = {}) const
    {
        static_assert(std::is_floating_point_v<T>, "vita: fused post-processing needs float or double logits");
        using V = detail::lanes<T, 64 / sizeof(T)>;
        const int axis = uncertainty::detail::hypothesis_axis(semantic_shape, "semantic_logits");
        check_arg(semantic_logits != nullptr, "semantic_logits", "is a null pointer");
        check_arg(geometric_logits != nullptr, "geometric_logits", "is a null pointer");
        const std::int64_t images = axis == 0 ? 1 : semantic_shape[0];
        const std::int64_t k_count = semantic_shape[axis];
        const std::int64_t pixels = semantic_shape[axis + 1] * semantic_shape[axis + 2];
        const auto n = static_cast<std::size_t>(images * pixels);
        postprocess_result<std::vector<T>> out = std::move(reuse);
        for (auto* map : {&out.probability, &out.uncertainty, &out.confidence, &out.traversability})
            map->resize(n);  // every value is written below
        std::vector<V> p_lanes(static_cast<std::size_t>(k_count));
        std::vector<T> p_scalar(static_cast<std::size_t>(k_count));

        for (std::int64_t b = 0; b < images; ++b) {
            const fused_image<T> im{semantic_logits + b * k_count * pixels,  geometric_logits + b * 2 * pixels,
                                    b, k_count, pixels,
                                    out.probability.data() + b * pixels,  out.uncertainty.data() + b * pixels,
                                    out.confidence.data() + b * pixels,   out.traversability.data() + b * pixels};
            const std::int64_t body = pixels - pixels % detail::width_v<V>;
            T u_max = std::numeric_limits<T>::lowest();
            for (std::int64_t i = 0; i < body; i += detail::width_v<V>)
                u_max = std::max(u_max, first_pass(im, i, p_lanes));
            for (std::int64_t i = body; i < pixels; ++i)
                u_max = std::max(u_max, first_pass(im, i, p_scalar));
            for (std::int64_t i = 0; i < body; i += detail::width_v<V>)
                second_pass<V>(im, i, u_max);
            for (std::int64_t i = body; i < pixels; ++i)
                second_pass<T>(im, i, u_max);
        }
        return out;
    }

private:
    /// One image of the fused pass: its inputs and outputs.
    template <class T>
    struct fused_image
    {
        const T* semantic;
        const T* geometric;
        std::int64_t index, k_count, pixels;
        T *probability, *uncertainty, *confidence, *traversability;
    };

    /// P and u of the pixels at i (one V's worth); returns their largest u.
    template <class T, class V>
    T first_pass(const fused_image<T>& im, std::int64_t i, std::vector<V>& p) const
    {
        using L = backend_for_t<V>;
        bool finite = true;
        for (std::int64_t k = 0; k < im.k_count; ++k) {
            const V logit = detail::load<V>(im.semantic + k * im.pixels + i);
            finite &= L::all_finite(logit);
            p[k] = L::sigmoid(logit);
        }
        if (!finite)
            throw_not_finite("semantic_logits", im.semantic, im.k_count, im.pixels, i, detail::width_v<V>,
                             im.index * im.k_count * im.pixels);
        V sum = p[0];
        for (std::int64_t k = 1; k < im.k_count; ++k)
            sum = L::add(sum, p[k]);
        const V mean = L::div(sum, static_cast<double>(im.k_count));
        V squares = L::square(L::sub(p[0], mean));
        for (std::int64_t k = 1; k < im.k_count; ++k)
            squares = L::add(squares, L::square(L::sub(p[k], mean)));
        const V u = measure(mean, L::div(squares, static_cast<double>(im.k_count)));
        detail::store(im.probability + i, mean);
        detail::store(im.uncertainty + i, u);
        return detail::max_lane(u);
    }

    /// C and T of the pixels at i, given the image's largest u.
    template <class V, class T>
    void second_pass(const fused_image<T>& im, std::int64_t i, T u_max) const
    {
        using L = backend_for_t<V>;
        const V g_slope = detail::load<V>(im.geometric + i), g_elev = detail::load<V>(im.geometric + im.pixels + i);
        if (!L::all_finite(g_slope) || !L::all_finite(g_elev))
            throw_not_finite("geometric_logits", im.geometric, 2, im.pixels, i, detail::width_v<V>,
                             im.index * 2 * im.pixels);
        const V u = detail::load<V>(im.uncertainty + i);
        const V c = confidence(normalize.apply(u, L::full_like(u, u_max)));
        detail::store(im.confidence + i, c);
        detail::store(im.traversability + i,
                      fuse(c, detail::load<V>(im.probability + i), L::sigmoid(g_slope), L::sigmoid(g_elev)));
    }

    /// Throws naming the first non-finite value among `channels` × `width` values at i.
    template <class T>
    [[noreturn]] static void throw_not_finite(const char* name, const T* base, std::int64_t channels,
                                              std::int64_t pixels, std::int64_t i, int width, std::int64_t offset)
    {
        std::int64_t index = -1;
        for (std::int64_t k = 0; k < channels && index < 0; ++k)
            for (int j = 0; j < width && index < 0; ++j)
                if (!std::isfinite(base[k * pixels + i + j]))
                    index = k * pixels + i + j;
        throw argument_error("argument '" + std::string(name) + "' has a NaN or Inf value at flat index " +
                             std::to_string(offset + index) + "; expected finite values");
    }
};

}  // namespace vita::pipeline
