// PDT, the paper's per-hypothesis loss: pinned perspective by perspective against the reference
// focal and Tversky formulas at the paper's values, both readings of γ_k, the term weights, every
// strategy over it as one expression, the ordering of the hypotheses it trains, and its errors.
#include <catch2/catch.hpp>

#include <algorithm>
#include <limits>
#include <vector>

#include <vita/loss/bce.hpp>
#include <vita/loss/pdt.hpp>
#include <vita/strategy/amcl.hpp>
#include <vita/strategy/independent.hpp>
#include <vita/strategy/relaxed_wta.hpp>
#include <vita/strategy/wta.hpp>

#include "loss/inputs.hpp"
#include "loss/reference.hpp"
#include "support/backends.hpp"
#include "support/random.hpp"
#include "support/tolerances.hpp"

using vita::test::as_double;
using vita::test::host;
using vita::test::labels_with_ignored;
using vita::test::require_all_close;
namespace ref = vita::test::ref;

namespace {

const auto& dims = vita::test::loss_dims;

/// The reference L_bk of one perspective per hypothesis: w_f · focal(α_k, γ_k) + w_T · Tversky(α_FP,k, α_FN,k).
std::vector<double> reference_pdt(const std::vector<double>& x, const std::vector<double>& y,
                                  const std::vector<vita::loss::perspective>& ps, double eps)
{
    std::vector<double> out(dims.b * dims.k);
    for (int k = 0; k < dims.k; ++k) {
        const auto& p = ps[k];
        const ref::dims one{dims.b, 1, dims.h, dims.w};
        std::vector<double> xk;  // hypothesis k of every image, as (B, 1, H, W)
        for (int b = 0; b < dims.b; ++b)
            xk.insert(xk.end(), x.begin() + (b * dims.k + k) * dims.pixels(), x.begin() + (b * dims.k + k + 1) * dims.pixels());
        const auto f = ref::per_image_mean(one, xk, y, [&](double a, double t) {
            return ref::focal(a, t, p.focal_alpha, p.focal_gamma);
        });
        const auto t = ref::tversky(one, xk, y, p.alpha_fp, p.alpha_fn, eps);
        for (int b = 0; b < dims.b; ++b)
            out[b * dims.k + k] = p.focal_weight * f[b] + p.tversky_weight * t[b];
    }
    return out;
}

}  // namespace

TEMPLATE_LIST_TEST_CASE("PDT equals focal + Tversky perspective by perspective at the paper's values", "[loss][pdt]",
                        vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const auto xv = vita::test::uniform<T>(dims.b * dims.k * dims.pixels(), -4, 4, 201);
    const auto yv = labels_with_ignored<T>(202);
    const auto x = TestType::template make<4>(xv, {dims.b, dims.k, dims.h, dims.w});
    const auto y = TestType::template make<3>(yv, {dims.b, dims.h, dims.w});
    const auto xd = as_double(xv), yd = as_double(yv);
    const double tol = vita::test::tolerance<T>();

    // Sec. IV-B, written out here rather than read from the library's defaults: con, neu, agg.
    const std::vector<vita::loss::perspective> paper = {{0.2, 2.0, 3.0, 0.3}, {0.5, 2.0, 1.0, 1.0}, {0.8, 2.0, 0.3, 3.0}};
    const vita::loss::pdt pdt;
    require_all_close(host(pdt.per_image(x, y)), reference_pdt(xd, yd, paper, 1e-6), tol, "pdt (alpha reading)");

    // the literal reading: γ_k as focusing exponents, no class balance
    const std::vector<vita::loss::perspective> literal = {{-1.0, 0.2, 3.0, 0.3}, {-1.0, 0.5, 1.0, 1.0}, {-1.0, 0.8, 0.3, 3.0}};
    require_all_close(host(vita::loss::pdt::gamma_as_focusing().per_image(x, y)), reference_pdt(xd, yd, literal, 1e-6),
                      tol, "pdt (gamma reading)");

    // SAM2's mask loss as one perspective: 20 · focal(0.25, 2) + Dice with +1 smoothing
    const auto x1 = TestType::template make<4>(std::vector<T>(xv.begin(), xv.begin() + dims.b * dims.pixels()), {dims.b, 1, dims.h, dims.w});
    const auto sam2_mask = vita::loss::pdt::sam2_mask();
    const std::vector<double> x1d(xd.begin(), xd.begin() + dims.b * dims.pixels());
    std::vector<double> expect(dims.b);
    const ref::dims one{dims.b, 1, dims.h, dims.w};
    const auto f = ref::per_image_mean(one, x1d, yd, [](double a, double t) { return ref::focal(a, t, 0.25, 2.0); });
    for (int b = 0; b < dims.b; ++b) {
        double inter = 0, sp = 0, sy = 0;  // SAM2's dice_loss: 1 − (2 Σ p y + 1) / (Σ p + Σ y + 1)
        for (int i = 0; i < dims.pixels(); ++i) {
            const double t = yd[b * dims.pixels() + i];
            if (t == 255)
                continue;
            const double p = ref::sigmoid(x1d[b * dims.pixels() + i]);
            inter += p * t, sp += p, sy += t;
        }
        expect[b] = 20 * f[b] + 1 - (2 * inter + 1) / (sp + sy + 1);
    }
    require_all_close(host(sam2_mask.per_image(x1, y)), expect, tol, "SAM2 mask loss");
}

TEMPLATE_LIST_TEST_CASE("every strategy over PDT is one expression", "[loss][pdt][strategy]", vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const auto x = TestType::template make<4>(vita::test::uniform<T>(dims.b * dims.k * dims.pixels(), -3, 3, 211), {dims.b, dims.k, dims.h, dims.w});
    const auto y = TestType::template make<3>(labels_with_ignored<T>(212), {dims.b, dims.h, dims.w});
    const auto valid = TestType::template make<3>(vita::test::bernoulli<T>(dims.b * dims.pixels(), 0.8, 213), {dims.b, dims.h, dims.w});
    using B = vita::backend_for_t<decltype(x)>;
    const vita::loss::pdt pdt;
    const auto l = host(pdt.per_image(x, y));
    const double tol = vita::test::tolerance<T>();
    // L_sem = Σ_k L_k, averaged over the batch
    double sem = 0, best = 0;
    for (int b = 0; b < dims.b; ++b) {
        sem += (l[b * 3] + l[b * 3 + 1] + l[b * 3 + 2]) / dims.b;
        best += std::min({l[b * 3], l[b * 3 + 1], l[b * 3 + 2]}) / dims.b;
    }
    REQUIRE(B::item(vita::strategy::independent{}(pdt, x, y)) == Approx(sem).epsilon(tol));
    REQUIRE(B::item(vita::strategy::wta{}(pdt, x, y)) == Approx(best).epsilon(tol));
    REQUIRE(B::item(vita::strategy::amcl{0.3}(pdt, x, y)) ==
            Approx(B::item(vita::strategy::amcl{0.3}(pdt.per_image(x, y)))).epsilon(tol));
    REQUIRE(B::item(vita::strategy::relaxed_wta{0.1}(pdt, x, y, valid)) ==
            Approx(B::item(vita::strategy::relaxed_wta{0.1}(pdt.per_image(x, y, valid)))).epsilon(tol));
    // and the same for any other loss applied to every hypothesis alike
    const vita::loss::bce bce;
    REQUIRE(B::item(vita::strategy::wta{}(bce, x, y)) == Approx(B::item(vita::strategy::wta{}(bce.per_image(x, y)))).epsilon(tol));
}

TEMPLATE_LIST_TEST_CASE("PDT orders the hypotheses' positive rates: conservative < neutral < aggressive",
                        "[loss][pdt]", vita::test::all_makers)
{
    using T = typename TestType::scalar;
    // One ambiguous label: in a band of columns the annotation is a coin flip from row to row. Each
    // hypothesis is a per-column logit (shared by the rows, so it cannot memorise the flips), the
    // three start equal and are trained by plain gradient descent on L_sem = Σ_k L_k.
    const int h = 8, w = 16;
    std::vector<T> yv(h * w);
    const auto coin = vita::test::bernoulli<T>(h * w, 0.5, 101);
    for (int r = 0; r < h; ++r)
        for (int c = 0; c < w; ++c)
            yv[r * w + c] = c < 5 ? T(1) : c >= 11 ? T(0) : coin[r * w + c];
    const auto y = TestType::template make<3>(yv, {1, h, w});
    auto x = TestType::template make<4>(std::vector<T>(3 * h * w, T(0)), {1, 3, h, w});
    using B = vita::backend_for_t<decltype(x)>;
    const vita::loss::pdt pdt;
    for (int step = 0; step < 300; ++step)
    {
        const auto g = vita::strategy::independent{}.value_and_grad(pdt, x, y).grad;
        x = B::sub(x, B::mul(B::expand(B::sum(g, 2), 2, g), 20.0));  // the gradient of a per-column parameter
    }
    const auto p = host(B::greater(x, 0.0));
    double rate[3] = {0, 0, 0};
    for (int k = 0; k < 3; ++k)
        for (int i = 0; i < h * w; ++i)
            rate[k] += p[k * h * w + i] / (h * w);
    INFO("positive rates con/neu/agg: " << rate[0] << " " << rate[1] << " " << rate[2]);
    REQUIRE(rate[0] < rate[1]);
    REQUIRE(rate[1] < rate[2]);
}

TEMPLATE_LIST_TEST_CASE("a validity mask hides non-finite targets from every loss", "[loss][pdt][valid]",
                        vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const T nan = std::numeric_limits<T>::quiet_NaN(), inf = std::numeric_limits<T>::infinity();
    const auto xv = vita::test::uniform<T>(dims.b * dims.k * dims.pixels(), -3, 3, 221);
    auto yv = labels_with_ignored<T>(222);
    std::vector<T> vv(dims.b * dims.pixels(), T(1));
    auto clean = yv;
    for (int i : {0, 9, dims.pixels() + 3}) {
        vv[i] = T(0);
        yv[i] = i == 9 ? inf : nan;  // what a depth teacher writes where it has no value
    }
    const auto x = TestType::template make<4>(xv, {dims.b, dims.k, dims.h, dims.w});
    const auto y = TestType::template make<3>(yv, {dims.b, dims.h, dims.w});
    const auto y_clean = TestType::template make<3>(clean, {dims.b, dims.h, dims.w});
    const auto valid = TestType::template make<3>(vv, {dims.b, dims.h, dims.w});
    const double tol = vita::test::tolerance<T>();
    const vita::loss::pdt pdt;
    require_all_close(host(pdt.per_image(x, y, valid)), host(pdt.per_image(x, y_clean, valid)), tol, "pdt");
    const vita::loss::bce bce;
    require_all_close(host(bce.per_image(x, y, valid)), host(bce.per_image(x, y_clean, valid)), tol, "bce");
    // a non-finite target on a valid pixel is still an error
    REQUIRE_THROWS_WITH(pdt.per_image(x, y), Catch::Contains("'target'") && Catch::Contains("NaN"));
}

TEMPLATE_LIST_TEST_CASE("PDT rejects a hypothesis count other than its perspectives and bad parameters",
                        "[loss][pdt][errors]", vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const auto x = TestType::template make<4>(std::vector<T>(2 * 4, T(0)), {1, 2, 2, 2});
    const auto x3 = TestType::template make<3>(std::vector<T>(4, T(0)), {1, 2, 2});
    const auto y = TestType::template make<3>(std::vector<T>(4, T(1)), {1, 2, 2});
    REQUIRE_THROWS_WITH(vita::loss::pdt{}.per_image(x, y), Catch::Contains("'logits'") && Catch::Contains("K = 2") &&
                                                               Catch::Contains("3 perspectives"));
    if constexpr (vita::static_rank_v<decltype(x3)> == -1)  // Eigen's rank is checked at compile time
        REQUIRE_THROWS_WITH(vita::loss::pdt{}.per_image(x3, y), Catch::Contains("'logits'") && Catch::Contains("(B, K, H, W)"));
    vita::loss::pdt bad;
    bad.perspectives = {{0.5, 2.0, 1.0, -1.0}, {0.5, 2.0, 1.0, 1.0}};
    REQUIRE_THROWS_WITH(bad.per_image(x, y), Catch::Contains("'alpha_fn'"));
    bad.perspectives = {{0.5, 2.0, 1.0, 1.0, -2.0}, {0.5, 2.0, 1.0, 1.0}};
    REQUIRE_THROWS_WITH(bad.per_image(x, y), Catch::Contains("'focal_weight'"));
    bad.perspectives.clear();
    REQUIRE_THROWS_WITH(bad.per_image(x, y), Catch::Contains("'perspectives'"));
}
