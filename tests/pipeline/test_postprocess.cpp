// The inference post-processing: a double reference on every backend, the fused host pass equal to
// the generic one (same policy objects), per-image normalisation in a batch, swapped policies and
// the errors naming the argument.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <vita/fusion/min_of_factors.hpp>
#include <vita/pipeline/postprocess.hpp>
#include <vita/uncertainty/entropy.hpp>

#include "support/backends.hpp"
#include "support/isa.hpp"
#include "support/random.hpp"
#include "support/tolerances.hpp"

using vita::shape_t;
using vita::test::host;
using vita::test::require_all_close;

namespace {

double sigmoid(double x) { return 1 / (1 + std::exp(-x)); }

/// The paper's post-processing in double, written out plainly: (images, 3, H·W) and (images, 2, H·W).
vita::pipeline::postprocess_result<std::vector<double>> reference(const std::vector<double>& sem,
                                                                  const std::vector<double>& geo,
                                                                  std::int64_t images, std::int64_t pixels)
{
    vita::pipeline::postprocess_result<std::vector<double>> r;
    for (std::int64_t b = 0; b < images; ++b) {
        std::vector<double> var(pixels);
        for (std::int64_t i = 0; i < pixels; ++i) {
            double p[3], m = 0;
            for (int k = 0; k < 3; ++k)
                m += (p[k] = sigmoid(sem[(b * 3 + k) * pixels + i])) / 3;
            var[i] = (std::pow(p[0] - m, 2) + std::pow(p[1] - m, 2) + std::pow(p[2] - m, 2)) / 3;
            r.probability.push_back(m);
            r.uncertainty.push_back(var[i]);
        }
        const double vmax = *std::max_element(var.begin(), var.end());
        for (std::int64_t i = 0; i < pixels; ++i) {
            const double c = 1 - 0.7 * var[i] / (vmax + 1e-6);
            const double rs = sigmoid(geo[(b * 2) * pixels + i]), re = sigmoid(geo[(b * 2 + 1) * pixels + i]);
            r.confidence.push_back(c);
            r.traversability.push_back(c * r.probability[b * pixels + i] * (1 - (rs + re) / 2));
        }
    }
    return r;
}

template <class T>
std::vector<double> as_double(const std::vector<T>& v)
{
    return std::vector<double>(v.begin(), v.end());
}

}  // namespace

TEMPLATE_LIST_TEST_CASE("the post-processing matches a double reference on every backend", "[pipeline][postprocess]",
                        vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const double tol = vita::test::tolerance<T>();
    const std::int64_t images = 2, h = 5, w = 6;
    const auto sem = vita::test::uniform<T>(images * 3 * h * w, -6, 6, 61);
    const auto geo = vita::test::uniform<T>(images * 2 * h * w, -6, 6, 62);
    const auto ref = reference(as_double(sem), as_double(geo), images, h * w);
    const vita::pipeline::postprocess<> post;

    const auto batch = post(TestType::template make<4>(sem, {images, 3, h, w}), TestType::template make<4>(geo, {images, 2, h, w}));
    using B = vita::backend_for_t<decltype(batch.traversability)>;
    REQUIRE(B::shape(batch.traversability) == shape_t{images, h, w});
    require_all_close(host(batch.probability), ref.probability, tol, "P");
    require_all_close(host(batch.uncertainty), ref.uncertainty, tol, "p_var");
    require_all_close(host(batch.confidence), ref.confidence, tol, "C");
    require_all_close(host(batch.traversability), ref.traversability, tol, "T");

    // One image (K, H, W): the first image of the batch, normalised by its own maximum.
    const std::vector<T> sem0(sem.begin(), sem.begin() + 3 * h * w), geo0(geo.begin(), geo.begin() + 2 * h * w);
    const auto one = post(TestType::template make<3>(sem0, {3, h, w}), TestType::template make<3>(geo0, {2, h, w}));
    REQUIRE(B::shape(one.confidence) == shape_t{h, w});
    require_all_close(host(one.traversability),
                      std::vector<double>(ref.traversability.begin(), ref.traversability.begin() + h * w), tol, "T of one image");
}

TEMPLATE_TEST_CASE("the fused host pass equals the generic post-processing", "[pipeline][fused]", float, double)
{
    const double tol = vita::test::tolerance<TestType>();
    // 37 × 41 = 1517 pixels: two full chunks of the fused pass 1 and a partial one
    const std::int64_t images = 3, h = 37, w = 41;
    static_assert(vita::pipeline::postprocess<>::chunk_pixels == 512, "the sizes above are chosen for 512");
    const auto sem = vita::test::uniform<TestType>(images * 3 * h * w, -8, 8, 63);
    const auto geo = vita::test::uniform<TestType>(images * 2 * h * w, -8, 8, 64);
    using eigen = vita::test::eigen_maker<TestType>;

    auto check = [&](const auto& post, const char* what) {
        const auto generic = post(eigen::template make<4>(sem, {images, 3, h, w}), eigen::template make<4>(geo, {images, 2, h, w}));
        // every instruction-set copy of the fused loops that this CPU can run, each once; the
        // others are reported as skipped (support/isa.hpp)
        for (const auto level : vita::test::isa_copies("the fused post-processing")) {
            const vita::isa::scoped_limit limit{level};
            vita::test::ran("the fused post-processing");
            const auto fused = post.fused(sem.data(), geo.data(), {images, 3, h, w});
            INFO(what << ", instruction set " << vita::isa::to_string(vita::isa::active()));
            require_all_close(as_double(fused.probability), host(generic.probability), tol, "P");
            require_all_close(as_double(fused.uncertainty), host(generic.uncertainty), tol, "u");
            require_all_close(as_double(fused.confidence), host(generic.confidence), tol, "C");
            require_all_close(as_double(fused.traversability), host(generic.traversability), tol, "T");
        }
    };
    check(vita::pipeline::postprocess<>{}, "paper");
    check(vita::pipeline::postprocess<vita::uncertainty::entropy, vita::fusion::min_of_factors>{}, "entropy + min");
    vita::pipeline::postprocess<> weak;
    weak.confidence.alpha = 0.3;
    weak.normalize.eps = 1e-3;
    check(weak, "alpha 0.3, eps 1e-3");

    // One image without the batch axis.
    const auto single = vita::pipeline::postprocess<>{}.fused(sem.data(), geo.data(), {3, h, w});
    REQUIRE(single.traversability.size() == static_cast<std::size_t>(h * w));
}

TEMPLATE_LIST_TEST_CASE("the post-processing rejects bad input naming the argument", "[pipeline][errors]",
                        vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const vita::pipeline::postprocess<> post;
    const auto sem = TestType::template make<3>(std::vector<T>(3 * 4, T(0)), {3, 2, 2});
    const auto geo = TestType::template make<3>(std::vector<T>(2 * 4, T(0)), {2, 2, 2});
    REQUIRE_NOTHROW(post(sem, geo));
    REQUIRE_THROWS_WITH(post(sem, TestType::template make<3>(std::vector<T>(3 * 4, T(0)), {3, 2, 2})),
                        Catch::Contains("'geometric_logits'") && Catch::Contains("(3, 2, 2)") &&
                            Catch::Contains("expected (2, 2, 2)"));
    REQUIRE_THROWS_WITH(post(TestType::template make<3>(std::vector<T>(4, T(0)), {1, 2, 2}), geo),
                        Catch::Contains("'semantic_logits'") && Catch::Contains("K >= 2"));
    std::vector<T> bad(2 * 4, T(0));
    bad[3] = std::numeric_limits<T>::infinity();
    REQUIRE_THROWS_WITH(post(sem, TestType::template make<3>(bad, {2, 2, 2})),
                        Catch::Contains("'geometric_logits'") && Catch::Contains("NaN or Inf"));
}

TEST_CASE("the fused pass rejects bad input naming the argument", "[pipeline][errors]")
{
    const vita::pipeline::postprocess<> post;
    std::vector<float> sem(3 * 4, 0.f), geo(2 * 4, 0.f);
    REQUIRE_THROWS_WITH(post.fused(sem.data(), geo.data(), {1, 2, 2}), Catch::Contains("'semantic_logits'") && Catch::Contains("K >= 2"));
    REQUIRE_THROWS_WITH(post.fused(sem.data(), geo.data(), {12}), Catch::Contains("expected (K, H, W) or (B, K, H, W)"));
    REQUIRE_THROWS_WITH(post.fused(sem.data(), static_cast<const float*>(nullptr), {3, 2, 2}), Catch::Contains("'geometric_logits'"));
    sem[5] = std::numeric_limits<float>::quiet_NaN();
    REQUIRE_THROWS_WITH(post.fused(sem.data(), geo.data(), {3, 2, 2}),
                        Catch::Contains("'semantic_logits'") && Catch::Contains("flat index 5"));
    sem[5] = 0;
    geo[6] = std::numeric_limits<float>::infinity();
    REQUIRE_THROWS_WITH(post.fused(sem.data(), geo.data(), {3, 2, 2}),
                        Catch::Contains("'geometric_logits'") && Catch::Contains("flat index 6"));
    geo[6] = 0;
    // a NaN in the second image of a batch: the index counts from the start of the batch
    std::vector<float> sem2(2 * 3 * 4, 0.f), geo2(2 * 2 * 4, 0.f);
    sem2[12 + 7] = std::numeric_limits<float>::quiet_NaN();
    REQUIRE_THROWS_WITH(post.fused(sem2.data(), geo2.data(), {2, 3, 2, 2}),
                        Catch::Contains("'semantic_logits'") && Catch::Contains("flat index 19"));
    // the policies' parameters are checked once per call, before the loops
    vita::pipeline::postprocess<> bad_alpha;
    bad_alpha.confidence.alpha = 1.5;
    REQUIRE_THROWS_WITH(bad_alpha.fused(sem.data(), geo.data(), {3, 2, 2}), Catch::Contains("'alpha'"));
    vita::pipeline::postprocess<> bad_eps;
    bad_eps.normalize.eps = 0;
    REQUIRE_THROWS_WITH(bad_eps.fused(sem.data(), geo.data(), {3, 2, 2}), Catch::Contains("'eps'"));
}
