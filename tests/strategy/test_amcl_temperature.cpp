// aMCL at finite temperatures: the Boltzmann weights and the loss pinned against values computed
// independently, on rows whose losses all differ. The limits T → 0 and T → ∞ and the sum of the
// weights do not see how T enters the exponent; these do (T = 1 would not tell L/T from L/T²,
// so none of the temperatures here is 1).
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include <vita/loss/bce.hpp>
#include <vita/strategy/amcl.hpp>

#include "support/backends.hpp"
#include "support/random.hpp"
#include "support/tolerances.hpp"

using vita::test::host;
using vita::test::require_all_close;

namespace {

// w_bk = exp(−L_bk / T) / Σ_j exp(−L_bj / T), straight from the definition (no shift by the minimum)
std::vector<double> boltzmann(const std::vector<double>& l, int k, double t)
{
    std::vector<double> w(l.size());
    for (std::size_t b = 0; b < l.size() / k; ++b) {
        double z = 0;
        for (int j = 0; j < k; ++j)
            z += std::exp(-l[b * k + j] / t);
        for (int j = 0; j < k; ++j)
            w[b * k + j] = std::exp(-l[b * k + j] / t) / z;
    }
    return w;
}

double weighted_mean(const std::vector<double>& w, const std::vector<double>& l, int k)
{
    double total = 0;
    for (std::size_t i = 0; i < l.size(); ++i)
        total += w[i] * l[i];
    return total / static_cast<double>(l.size() / k);
}

}  // namespace

TEMPLATE_LIST_TEST_CASE("aMCL weights and loss at T = 0.5 and T = 2 equal hand-computed values",
                        "[strategy][amcl]", vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const std::vector<double> lv{0.2, 0.5, 1.1, /**/ 1.5, 0.3, 0.9, /**/ 0.8, 2.0, 0.6};
    const auto l = TestType::template make<2>(std::vector<T>(lv.begin(), lv.end()), {3, 3});
    using B = vita::backend_for_t<decltype(l)>;
    const double tol = vita::test::tolerance<T>() * 10;
    // e.g. row 0 at T = 0.5: e^−0.4, e^−1, e^−2.2 = 0.670320, 0.367879, 0.110803, sum 1.149003
    const std::vector<double> w_half{0.583392952679797, 0.320172840845924, 0.096434206474279,
                                     0.065175055982266, 0.718436137710710, 0.216388806307024,
                                     0.387215289412403, 0.035127378537861, 0.577657332049736};
    const std::vector<double> w_two{0.400266396812581, 0.344512480431506, 0.255221122755913,
                                    0.239694479205850, 0.436751816910791, 0.323553703883359,
                                    0.376792228128591, 0.206787959186766, 0.416419812684644};
    require_all_close(host(vita::strategy::amcl{0.5}.weights(l)), w_half, tol, "weights at T = 0.5");
    require_all_close(host(vita::strategy::amcl{2.0}.weights(l)), w_two, tol, "weights at T = 2");
    REQUIRE(B::item(vita::strategy::amcl{0.5}(l)) == Approx(0.539169125626349).epsilon(tol));
    REQUIRE(B::item(vita::strategy::amcl{2.0}(l)) == Approx(0.759893313491333).epsilon(tol));
    // the hand table and the reference loop agree (so the loop below can serve other temperatures)
    require_all_close(boltzmann(lv, 3, 0.5), w_half, 1e-14, "reference at T = 0.5");
    // above wta_below the weights stay soft
    require_all_close(host((vita::strategy::amcl{0.5, 0.25}.weights(l))), w_half, tol, "T above wta_below");
}

TEMPLATE_LIST_TEST_CASE("aMCL at finite temperatures matches the Boltzmann weights, in value and gradient",
                        "[strategy][amcl]", vita::test::all_makers)
{
    using T = typename TestType::scalar;
    const int b = 4, k = 3, h = 2, w = 3;
    const auto xv = vita::test::uniform<T>(b * k * h * w, -3, 3, 111);
    const auto yv = vita::test::bernoulli<T>(b * h * w, 0.5, 112);
    const auto x = TestType::template make<4>(xv, {b, k, h, w});
    const auto y = TestType::template make<3>(yv, {b, h, w});
    using B = vita::backend_for_t<decltype(x)>;
    const auto per = vita::loss::bce{}.value_and_grad(x, y);
    const auto lv = host(per.value);
    const auto grad = host(per.grad);
    for (std::size_t i = 0; i < lv.size(); ++i)  // distinct losses in every row
        for (std::size_t j = i + 1; j < (i / k + 1) * k; ++j)
            REQUIRE(std::abs(lv[i] - lv[j]) > 1e-3);
    const double tol = vita::test::tolerance<T>() * 10;
    for (double t : {0.05, 0.25, 0.7, 3.0, 20.0}) {
        INFO("temperature " << t);
        const vita::strategy::amcl s{t};
        const auto wr = boltzmann(lv, k, t);
        require_all_close(host(s.weights(per.value)), wr, tol, "weights");
        REQUIRE(B::item(s(per.value)) == Approx(weighted_mean(wr, lv, k)).epsilon(tol));
        // value_and_grad: the same scalar, and dL/dM_bk = w_bk / B · dL_bk/dM_bk
        const auto r = s.value_and_grad(vita::loss::bce{}, x, y);
        REQUIRE(B::item(r.value) == Approx(weighted_mean(wr, lv, k)).epsilon(tol));
        std::vector<double> expect(grad.size());
        for (std::size_t i = 0; i < grad.size(); ++i)
            expect[i] = wr[i / (h * w)] / b * grad[i];
        require_all_close(host(r.grad), expect, tol, "gradient");
    }
}
