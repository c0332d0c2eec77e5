// Analytic gradients of every loss, PDT included, against central finite differences (double), and
// against LibTorch autograd through the same generic code.
#include <catch2/catch.hpp>

#include <vita/backend/eigen.hpp>
#include <vita/loss/bce.hpp>
#include <vita/loss/focal.hpp>
#include <vita/loss/smooth_l1.hpp>
#include <vita/loss/ssi_depth.hpp>
#include <vita/loss/tversky.hpp>
#include <vita/loss/pdt.hpp>
#include <vita/strategy/independent.hpp>
#include <vita/strategy/wta.hpp>
#ifdef VITA_WITH_TORCH
#include <vita/backend/torch.hpp>
#endif

#include "support/random.hpp"
#include "support/tolerances.hpp"

namespace {

using tensor4 = Eigen::Tensor<double, 4, Eigen::RowMajor>;
using tensor3 = Eigen::Tensor<double, 3, Eigen::RowMajor>;
using B = vita::backend::eigen;

tensor4 random4(int b, int k, int h, int w, double lo, double hi, unsigned salt)
{
    tensor4 t(b, k, h, w);
    const auto v = vita::test::uniform<double>(t.size(), lo, hi, salt);
    std::copy(v.begin(), v.end(), t.data());
    return t;
}

tensor3 labels(int b, int h, int w, unsigned salt, bool with_ignored = true)
{
    tensor3 t(b, h, w);
    const auto v = vita::test::bernoulli<double>(t.size(), 0.45, salt);
    std::copy(v.begin(), v.end(), t.data());
    if (with_ignored)
        t.data()[2] = 255;
    return t;
}

/// Central differences of scalar(x) = Σ f(x) (any per-image output summed) at every element.
template <class F>
std::vector<double> numeric_gradient(const tensor4& x, F f, double h = 1e-6)
{
    std::vector<double> g(x.size());
    tensor4 y = x;
    for (Eigen::Index i = 0; i < x.size(); ++i) {
        const double keep = y.data()[i];
        y.data()[i] = keep + h;
        const double up = f(y);
        y.data()[i] = keep - h;
        const double down = f(y);
        y.data()[i] = keep;
        g[i] = (up - down) / (2 * h);
    }
    return g;
}

template <class Loss>
void check_against_finite_differences(const Loss& loss, const tensor4& x, const tensor3& y, double tol)
{
    const auto r = loss.value_and_grad(x, y);
    const auto expect = numeric_gradient(x, [&](const tensor4& z) { return B::item(B::sum(loss.per_image(z, y))); });
    vita::test::require_all_close(B::to_host<double>(r.grad), expect, tol, "gradient");
}

}  // namespace

TEST_CASE("analytic loss gradients match central finite differences", "[loss][gradient]")
{
    const auto x = random4(2, 2, 3, 4, -3, 3, 51);
    const auto y = labels(2, 3, 4, 52);
    check_against_finite_differences(vita::loss::bce{}, x, y, 1e-7);
    for (double gamma : {0.0, 0.3, 2.0})
        check_against_finite_differences(vita::loss::focal{0.3, gamma}, x, y, 1e-7);
    check_against_finite_differences(vita::loss::tversky{3.0, 0.3}, x, y, 1e-7);
    check_against_finite_differences(vita::loss::tversky{0.5, 0.5}, x, y, 1e-7);

    const auto p = random4(2, 2, 3, 4, 0, 1, 53);
    tensor3 g(2, 3, 4);
    const auto gv = vita::test::uniform<double>(g.size(), 0, 1, 54);
    std::copy(gv.begin(), gv.end(), g.data());
    check_against_finite_differences(vita::loss::smooth_l1{0.3}, p, g, 1e-7);
    check_against_finite_differences(vita::loss::ssi_depth{}, p, g, 1e-6);
}

TEST_CASE("the BCE gradient is exact at a logit of exactly 0", "[loss][gradient]")
{
    tensor4 x(1, 1, 1, 2);
    x.setValues({{{{0.0, 0.0}}}});
    tensor3 y(1, 1, 2);
    y.setValues({{{1.0, 0.0}}});
    const auto g = B::to_host<double>(vita::loss::bce{}.value_and_grad(x, y).grad);
    REQUIRE(g[0] == Approx(-0.25));  // (σ(0) − 1) / 2 pixels
    REQUIRE(g[1] == Approx(0.25));
}

TEST_CASE("PDT's analytic gradient matches finite differences", "[loss][pdt][gradient]")
{
    const auto x = random4(2, 3, 3, 3, -2, 2, 61);
    const auto y = labels(2, 3, 3, 62);
    const vita::loss::pdt pdt;
    // per hypothesis: d L_bk / d M_bkhw, so the sum over (b, k) has the gradient of the sum
    const auto r = pdt.value_and_grad(x, y);
    const auto expect = numeric_gradient(x, [&](const tensor4& z) { return B::item(B::sum(pdt.per_image(z, y))); });
    vita::test::require_all_close(B::to_host<double>(r.grad), expect, 1e-7, "pdt gradient");
    vita::test::require_all_close(B::to_host<double>(r.value), B::to_host<double>(pdt.per_image(x, y)), 1e-12, "pdt value");
    // L_sem = independent over PDT: the same gradient divided by B
    const vita::strategy::independent sum_k;
    const auto l = sum_k.value_and_grad(pdt, x, y);
    const auto expect_sem = numeric_gradient(x, [&](const tensor4& z) { return B::item(sum_k(pdt, z, y)); });
    vita::test::require_all_close(B::to_host<double>(l.grad), expect_sem, 1e-7, "L_sem gradient");
    REQUIRE(B::item(l.value) == Approx(B::item(sum_k(pdt, x, y))).epsilon(1e-12));
}

TEST_CASE("a strategy's value_and_grad weights each hypothesis' gradient", "[strategy][gradient]")
{
    const auto x = random4(2, 3, 2, 3, -2, 2, 71);
    const auto y = labels(2, 2, 3, 72, false);
    const vita::loss::bce loss;
    const auto r = vita::strategy::wta{}.value_and_grad(loss, x, y);
    // away from ties the winner is locally constant, so finite differences are valid
    const auto expect = numeric_gradient(x, [&](const tensor4& z) { return B::item(vita::strategy::wta{}(loss.per_image(z, y))); });
    vita::test::require_all_close(B::to_host<double>(r.grad), expect, 1e-7, "wta gradient");
}

TEST_CASE("per-pixel WTA's value_and_grad trains the winner of every valid pixel", "[strategy][wta][gradient]")
{
    const auto x = random4(2, 3, 3, 4, -2, 2, 81);
    const auto y = labels(2, 3, 4, 82);  // one ignored pixel
    tensor3 valid(2, 3, 4);
    valid.setConstant(1.0);
    valid(1, 2, 3) = 0.0;
    const vita::loss::focal loss{0.25, 2.0};
    const vita::strategy::wta_per_pixel s;
    const auto r = s.value_and_grad(loss, x, y, valid);
    // the value is per-pixel WTA over the loss's pixel losses, masked by the ignore label and valid
    tensor3 mask = valid;
    for (Eigen::Index i = 0; i < mask.size(); ++i)
        mask.data()[i] *= y.data()[i] == 255 ? 0.0 : 1.0;
    tensor3 y01 = y;
    for (Eigen::Index i = 0; i < y01.size(); ++i)
        y01.data()[i] = y.data()[i] == 255 ? 0.0 : y.data()[i];
    REQUIRE(B::item(r.value) == Approx(B::item(s(loss.pixelwise(x, B::expand(y01, 1, x)), mask))).epsilon(1e-12));
    REQUIRE(B::item(s(loss, x, y, valid)) == Approx(B::item(r.value)).epsilon(1e-12));
    // away from ties the winner is locally constant, so finite differences are valid
    const auto expect = numeric_gradient(x, [&](const tensor4& z) { return B::item(s(loss, z, y, valid)); });
    vita::test::require_all_close(B::to_host<double>(r.grad), expect, 1e-7, "wta_per_pixel gradient");
}

#ifdef VITA_WITH_TORCH
TEST_CASE("analytic gradients equal LibTorch autograd through the same generic code", "[loss][gradient][torch]")
{
    namespace T = vita::backend;
    torch::manual_seed(vita::test::seed());
    auto x = (torch::randn({2, 3, 4, 5}, torch::kDouble) * 4).set_requires_grad(true);
    auto y = torch::bernoulli(torch::full({2, 4, 5}, 0.4, torch::kDouble));
    y.index_put_({0, 1, 1}, 255.0);
    auto check = [&](const auto& loss) {
        if (x.grad().defined())
            x.grad().zero_();
        loss.per_image(x, y).sum().backward();
        const auto analytic = loss.value_and_grad(x.detach(), y).grad;
        REQUIRE(torch::allclose(analytic, x.grad(), 1e-10, 1e-12));
    };
    check(vita::loss::bce{});
    check(vita::loss::focal{0.25, 2.0});
    check(vita::loss::focal{0.5, 0.5});
    check(vita::loss::tversky{3.0, 0.3});
    check(vita::loss::ssi_depth{});
    check(vita::loss::smooth_l1{0.5});

    check(vita::loss::pdt{});

    // L_sem: autograd of the strategy's scalar vs its analytic gradient
    x.grad().zero_();
    const vita::loss::pdt pdt;
    vita::strategy::independent{}(pdt, x, y).backward();
    REQUIRE(torch::allclose(vita::strategy::independent{}.value_and_grad(pdt, x.detach(), y).grad, x.grad(), 1e-10,
                            1e-12));
}

TEST_CASE("the focal loss' autograd is finite on confidently correct float pixels", "[loss][stability][torch]")
{
    auto x = torch::tensor({30.0f, -30.0f, 100.0f, -100.0f}).reshape({1, 1, 2, 2}).set_requires_grad(true);
    auto y = torch::tensor({1.0f, 0.0f, 1.0f, 0.0f}).reshape({1, 2, 2});
    vita::loss::focal{0.25, 0.5}(x, y).backward();
    REQUIRE(torch::isfinite(x.grad()).all().item<bool>());
}
#endif
