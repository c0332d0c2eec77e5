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
///   u and the per-image maximum, the second C and T. It calls the same policy objects on single
///   pixels through the scalar backend, so it agrees with `operator()` to rounding.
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
    /// maps as row-major vectors of B·H·W values. T is float or double.
    template <class T>
    postprocess_result<std::vector<T>> fused(const T* semantic_logits, const T* geometric_logits,
                                             const shape_t& semantic_shape) const
    {
        static_assert(std::is_floating_point_v<T>, "vita: fused post-processing needs float or double logits");
        using S = backend_for_t<T>;
        const int axis = uncertainty::detail::hypothesis_axis(semantic_shape, "semantic_logits");
        check_arg(semantic_logits != nullptr, "semantic_logits", "is a null pointer");
        check_arg(geometric_logits != nullptr, "geometric_logits", "is a null pointer");
        const std::int64_t images = axis == 0 ? 1 : semantic_shape[0];
        const std::int64_t k_count = semantic_shape[axis];
        const std::int64_t pixels = semantic_shape[axis + 1] * semantic_shape[axis + 2];
        const auto n = static_cast<std::size_t>(images * pixels);
        postprocess_result<std::vector<T>> out{std::vector<T>(n), std::vector<T>(n), std::vector<T>(n),
                                               std::vector<T>(n)};
        std::vector<T> p(static_cast<std::size_t>(k_count));

        for (std::int64_t b = 0; b < images; ++b) {
            const T* sem = semantic_logits + b * k_count * pixels;
            const T* geo = geometric_logits + b * 2 * pixels;
            T* mean = out.probability.data() + b * pixels;
            T* u = out.uncertainty.data() + b * pixels;
            T* c = out.confidence.data() + b * pixels;
            T* t = out.traversability.data() + b * pixels;

            // Pass 1: P, p_var (accumulated in double, as the host backends' reductions), u and max u.
            T u_max = std::numeric_limits<T>::lowest();
            for (std::int64_t i = 0; i < pixels; ++i) {
                double sum = 0;
                for (std::int64_t k = 0; k < k_count; ++k) {
                    const T logit = sem[k * pixels + i];
                    if (!std::isfinite(logit))
                        throw_not_finite("semantic_logits", (b * k_count + k) * pixels + i);
                    p[k] = S::sigmoid(logit);
                    sum += p[k];
                }
                const T m = static_cast<T>(sum / static_cast<double>(k_count));
                double squares = 0;
                for (std::int64_t k = 0; k < k_count; ++k)
                    squares += S::square(S::sub(p[k], m));
                mean[i] = m;
                u[i] = measure(m, static_cast<T>(squares / static_cast<double>(k_count)));
                u_max = std::max(u_max, u[i]);
            }
            // Pass 2: C and T.
            for (std::int64_t i = 0; i < pixels; ++i) {
                const T g_slope = geo[i], g_elev = geo[pixels + i];
                if (!std::isfinite(g_slope) || !std::isfinite(g_elev))
                    throw_not_finite("geometric_logits", b * 2 * pixels + (std::isfinite(g_slope) ? pixels + i : i));
                c[i] = confidence(normalize.apply(u[i], u_max));
                t[i] = fuse(c[i], mean[i], S::sigmoid(g_slope), S::sigmoid(g_elev));
            }
        }
        return out;
    }

private:
    [[noreturn]] static void throw_not_finite(const char* name, std::int64_t index)
    {
        throw argument_error("argument '" + std::string(name) + "' has a NaN or Inf value at flat index " +
                             std::to_string(index) + "; expected finite values");
    }
};

}  // namespace vita::pipeline
