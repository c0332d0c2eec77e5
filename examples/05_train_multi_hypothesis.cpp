// Trains three hypotheses on one ambiguous label with each multi-hypothesis strategy, without
// autograd: every loss and strategy gives its analytic gradient (value_and_grad) on Eigen. Each
// run is one expression, strategy ∘ per-hypothesis loss: the paper's L_sem is `independent` over
// the PDT loss, and WTA over the same PDT perspectives is a change of strategy.
//
// The label has a safe region, a hazardous region and an ambiguous band in between where the
// annotation is a coin flip from row to row. Each hypothesis is a per-column logit (shared by the
// rows), so it cannot memorise the flips and has to take a position on the band. PDT gives each
// hypothesis its own perspective (conservative, neutral, aggressive): they spread over the band and
// their variance marks it as uncertain. WTA, aMCL and independent BCE give no such guarantee.
#include <cstdio>
#include <random>
#include <vector>

#include <vita/backend/eigen.hpp>
#include <vita/vita.hpp>

namespace {

constexpr int H = 16, W = 24, K = 3;
using image = Eigen::Tensor<double, 3, Eigen::RowMajor>;   // (B, H, W)
using logits = Eigen::Tensor<double, 4, Eigen::RowMajor>;  // (B, K, H, W)
using B = vita::backend::eigen;

image ambiguous_label()
{
    image y(1, H, W);
    std::mt19937 g(5);
    std::bernoulli_distribution coin(0.5);
    for (int r = 0; r < H; ++r)
        for (int c = 0; c < W; ++c)
            y(0, r, c) = c < 8 ? 1.0 : c >= 16 ? 0.0 : (coin(g) ? 1.0 : 0.0);
    return y;
}

/// Gradient descent on per-column logits: the pixel gradient summed over the rows.
template <class Step>
logits train(Step value_and_grad, int steps = 300, double rate = 20.0)
{
    logits x(1, K, H, W);
    std::mt19937 g(1);
    std::normal_distribution<double> n(0.0, 0.01);  // a tiny asymmetry so WTA can break ties
    for (int k = 0; k < K; ++k) {
        const double offset = n(g);
        for (int i = 0; i < H * W; ++i)
            x.data()[k * H * W + i] = offset;
    }
    for (int s = 0; s < steps; ++s) {
        const auto grad = value_and_grad(x);
        x = B::sub(x, B::mul(B::expand(B::sum(grad, 2), 2, grad), rate));
    }
    return x;
}

/// Prints the positive rate of each hypothesis and the mean variance on the band; returns the rates.
std::vector<double> report(const char* name, const logits& x)
{
    const auto moments = vita::uncertainty::moments_of_logits(x);
    const auto p = B::greater(x, 0.0);
    std::vector<double> rates;
    std::printf("%-24s positive rate per hypothesis:", name);
    for (int k = 0; k < K; ++k) {
        rates.push_back(B::item(B::mean(B::select(p, 1, k))));
        std::printf(" %.2f", rates.back());
    }
    std::printf("   mean variance on the band: %.4f\n", [&] {
        double v = 0;
        for (int r = 0; r < H; ++r)
            for (int c = 8; c < 16; ++c)
                v += moments.variance(0, r, c);
        return v / (H * 8);
    }());
    return rates;
}

}  // namespace

int main()
{
    const image y = ambiguous_label();
    std::printf("label: columns 0-7 traversable, 8-15 a coin flip per row, 16-23 not traversable\n\n");

    const vita::loss::pdt pdt;  // the paper's con/neu/agg perspectives
    const auto rates = report("PDT (paper's L_sem)", train([&](const logits& x) {
        return vita::strategy::independent{}.value_and_grad(pdt, x, y).grad;
    }));
    report("WTA + PDT perspectives",
           train([&](const logits& x) { return vita::strategy::wta{}.value_and_grad(pdt, x, y).grad; }));

    const vita::loss::bce bce;
    report("WTA + BCE", train([&](const logits& x) { return vita::strategy::wta{}.value_and_grad(bce, x, y).grad; }));
    report("aMCL(T=0.1) + BCE",
           train([&](const logits& x) { return vita::strategy::amcl{0.1}.value_and_grad(bce, x, y).grad; }));
    report("independent + BCE",
           train([&](const logits& x) { return vita::strategy::independent{}.value_and_grad(bce, x, y).grad; }));

    // The structural guarantee of PDT: the perspectives order the hypotheses from conservative to aggressive.
    if (!(rates[0] < rates[1] && rates[1] < rates[2])) {
        std::printf("\nFAILED: PDT did not order the hypotheses con < neu < agg\n");
        return 1;
    }
    std::printf("\nPDT orders the hypotheses con < neu < agg, as Sec. III-D guarantees\n");
    return 0;
}
