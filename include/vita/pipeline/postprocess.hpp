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
#include <vita/backend/check.hpp>
#include <vita/backend/lazy.hpp>
#include <vita/backend/scalar.hpp>
#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/core/isa.hpp>
#include <vita/core/shape.hpp>
#include <vita/fusion/conservative_product.hpp>
#include <vita/pipeline/detail/checked_once.hpp>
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
        vita::detail::throw_shape("geometric_logits", geometric,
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
///   u and the per-image maximum, the second C and T. It calls the same policy objects pixel by
///   pixel in loops that are vectorised for the CPU's widest instruction set, so it agrees with
///   `operator()` to rounding.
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
        const int axis = uncertainty::hypothesis_axis(B::shape(semantic_logits), "semantic_logits");
        check_finite(semantic_logits, "semantic_logits");
        detail::check_geometric(backend_for_t<Geometric>::shape(geometric_logits), B::shape(semantic_logits), axis);
        check_finite(geometric_logits, "geometric_logits");

        // One lazy chain where the backend defers (<vita/backend/lazy.hpp>: Eigen, xtensor), a few
        // vectorised passes; elsewhere (LibTorch) the policies see the backend's own values.
        const auto& semantic = vita::lazy_where_deferred(semantic_logits);
        using L = backend_for_t<decltype(semantic)>;
        auto m = uncertainty::moments_along(L::sigmoid(semantic), axis);
        auto u = measure(m.mean, m.variance);
        auto c = L::eval(confidence(normalize(u)));  // returned and read by T: evaluated once
        const auto risk = L::sigmoid(vita::lazy_where_deferred(geometric_logits));
        auto t = evaluate(fuse(c, m.mean, L::select(risk, axis, 0), L::select(risk, axis, 1)));
        return postprocess_result<decltype(t)>{evaluate(std::move(m.mean)), evaluate(std::move(u)),
                                               evaluate(std::move(c)), std::move(t)};
    }

    /// The fused two-pass post-processing over contiguous row-major host memory.
    ///
    /// `semantic_logits` holds numel(`semantic_shape`) values, (K, H, W) or (B, K, H, W);
    /// `geometric_logits` holds the matching (2, H, W) or (B, 2, H, W) values. Returns the four
    /// maps as row-major vectors of B·H·W values. T is float or double. The policies are called
    /// pixel by pixel on one-lane values (<vita/pipeline/detail/lanes.hpp>, whose exponential
    /// vectorises) inside plain loops that the compiler vectorises across pixels, compiled for the
    /// widest instruction set of the CPU (<vita/core/isa.hpp>). Pass 1 goes through the image in
    /// chunks of `chunk_pixels`: σ of each hypothesis, then P, p_var, u and the running maximum
    /// of u; pass 2 computes C and T.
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
        const int axis = uncertainty::hypothesis_axis(semantic_shape, "semantic_logits");
        check_arg(semantic_logits != nullptr, "semantic_logits", "is a null pointer");
        check_arg(geometric_logits != nullptr, "geometric_logits", "is a null pointer");
        const std::int64_t images = axis == 0 ? 1 : semantic_shape[0];
        const std::int64_t k_count = semantic_shape[axis];
        const std::int64_t pixels = semantic_shape[axis + 1] * semantic_shape[axis + 2];
        const auto n = static_cast<std::size_t>(images * pixels);
        postprocess_result<std::vector<T>> out = std::move(reuse);
        for (auto* map : {&out.probability, &out.uncertainty, &out.confidence, &out.traversability})
            map->resize(n);  // every value is written below
        std::vector<T> scratch(static_cast<std::size_t>((k_count + 1) * chunk_pixels));
        detail::check_policy(measure);  // once here, then the unchecked formulas per pixel
        normalize.check();
        detail::check_policy(confidence);
        detail::check_policy(fuse);

        for (std::int64_t b = 0; b < images; ++b) {
            const fused_image<T> im{semantic_logits + b * k_count * pixels,  geometric_logits + b * 2 * pixels,
                                    k_count, pixels,
                                    out.probability.data() + b * pixels,  out.uncertainty.data() + b * pixels,
                                    out.confidence.data() + b * pixels,   out.traversability.data() + b * pixels};
            bool finite = true;
            T u_max = T(0);
            isa::run([&]() VITA_INLINE_LAMBDA { finite = first_pass(im, scratch.data(), u_max); });
            if (!finite)
                throw_not_finite("semantic_logits", im.semantic, k_count * pixels, b * k_count * pixels);
            isa::run([&]() VITA_INLINE_LAMBDA { finite = second_pass(im, u_max); });
            if (!finite)
                throw_not_finite("geometric_logits", im.geometric, 2 * pixels, b * 2 * pixels);
        }
        return out;
    }

    /// Pixels per chunk of the fused pass 1 (its K + 1 scratch rows stay in the L1 cache).
    static constexpr std::int64_t chunk_pixels = 512;

private:
    /// One image of the fused pass: its inputs and outputs.
    template <class T>
    struct fused_image
    {
        const T* semantic;
        const T* geometric;
        std::int64_t k_count, pixels;
        T *probability, *uncertainty, *confidence, *traversability;
    };

    /// Pass 1 over one image: P and u of every pixel, and the largest u; false when a semantic
    /// logit is NaN or Inf (then the outputs are unspecified). `scratch` holds (K + 1) chunks.
    template <class T>
    VITA_INLINE bool first_pass(const fused_image<T>& im, T* __restrict scratch, T& u_max) const
    {
        using V = detail::lanes<T, 1>;
        using L = detail::lanes_backend;
        const T k_count = static_cast<T>(im.k_count);
        detail::ordered_key_t<T> key_max = detail::ordered_key(std::numeric_limits<T>::lowest());
        detail::bits_t<T> bad = 0;
        for (std::int64_t i0 = 0; i0 < im.pixels; i0 += chunk_pixels) {
            const std::int64_t c = std::min(chunk_pixels, im.pixels - i0);
            T* __restrict squares = scratch + im.k_count * chunk_pixels;
            T* __restrict mean = im.probability + i0;
            T* __restrict u = im.uncertainty + i0;
            for (std::int64_t k = 0; k < im.k_count; ++k) {
                const T* __restrict logit = im.semantic + k * im.pixels + i0;
                T* __restrict p = scratch + k * chunk_pixels;
                for (std::int64_t j = 0; j < c; ++j) {
                    bad |= detail::non_finite_bits(logit[j]);
                    p[j] = L::sigmoid(V{{logit[j]}}).v[0];
                }
            }
            // P = (Σ_k p_k) / K and p_var = (Σ_k (p_k − P)²) / K, summed in k order as the generic path
            for (std::int64_t j = 0; j < c; ++j)
                mean[j] = scratch[j];
            for (std::int64_t k = 1; k < im.k_count; ++k)
                for (std::int64_t j = 0; j < c; ++j)
                    mean[j] += scratch[k * chunk_pixels + j];
            for (std::int64_t j = 0; j < c; ++j) {
                mean[j] /= k_count;
                squares[j] = T(0);
            }
            for (std::int64_t k = 0; k < im.k_count; ++k)
                for (std::int64_t j = 0; j < c; ++j) {
                    const T d = scratch[k * chunk_pixels + j] - mean[j];
                    squares[j] += d * d;
                }
            for (std::int64_t j = 0; j < c; ++j) {
                u[j] = detail::policy_formula(measure, V{{mean[j]}}, V{{squares[j] / k_count}}).v[0];
                key_max = std::max(key_max, detail::ordered_key(u[j]));
            }
        }
        u_max = detail::from_ordered_key<T>(key_max);
        return bad == 0;
    }

    /// Pass 2 over one image: C and T from P, u and the geometric logits; false when a geometric
    /// logit is NaN or Inf.
    template <class T>
    VITA_INLINE bool second_pass(const fused_image<T>& im, T u_max) const
    {
        using V = detail::lanes<T, 1>;
        using L = detail::lanes_backend;
        const T* __restrict g_slope = im.geometric;
        const T* __restrict g_elev = im.geometric + im.pixels;
        const T* __restrict u = im.uncertainty;
        const T* __restrict p = im.probability;
        T* __restrict confidence_out = im.confidence;
        T* __restrict traversability_out = im.traversability;
        const V image_max{{u_max}};
        detail::bits_t<T> bad = 0;
        for (std::int64_t i = 0; i < im.pixels; ++i) {
            bad |= detail::non_finite_bits(g_slope[i]) | detail::non_finite_bits(g_elev[i]);
            const V c = detail::policy_formula(confidence, normalize.formula(V{{u[i]}}, image_max));
            confidence_out[i] = c.v[0];
            traversability_out[i] =
                detail::policy_formula(fuse, c, V{{p[i]}}, L::sigmoid(V{{g_slope[i]}}), L::sigmoid(V{{g_elev[i]}})).v[0];
        }
        return bad == 0;
    }

    /// Throws naming the first NaN or Inf among the `count` values at `base` (flat index + `offset`).
    template <class T>
    [[noreturn]] static void throw_not_finite(const char* name, const T* base, std::int64_t count, std::int64_t offset)
    {
        std::int64_t index = 0;
        while (index + 1 < count && std::isfinite(base[index]))
            ++index;
        throw argument_error("argument '" + std::string(name) + "' has a NaN or Inf value at flat index " +
                             std::to_string(offset + index) + "; expected finite values");
    }
};

}  // namespace vita::pipeline
