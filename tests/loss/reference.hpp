#pragma once
// Straightforward double-precision loops over host memory that restate each loss's formula, as
// the reference the backends are checked against. Layout (B, K, H, W) with target (B, H, W).
#include <cmath>
#include <vector>

namespace vita::test::ref {

inline double sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }

struct dims
{
    int b, k, h, w;
    int pixels() const { return h * w; }
};

template <class F>
std::vector<double> per_image_mean(const dims& d, const std::vector<double>& x, const std::vector<double>& y, F f)
{
    std::vector<double> out;
    for (int b = 0; b < d.b; ++b)
        for (int k = 0; k < d.k; ++k) {
            double s = 0;
            int n = 0;
            for (int i = 0; i < d.pixels(); ++i) {
                const double t = y[b * d.pixels() + i];
                if (t == 255)
                    continue;
                s += f(x[(b * d.k + k) * d.pixels() + i], t);
                ++n;
            }
            out.push_back(n ? s / n : 0.0);
        }
    return out;
}

inline double bce(double x, double y) { return -(y * std::log(sigmoid(x)) + (1 - y) * std::log(1 - sigmoid(x))); }

inline double focal(double x, double y, double alpha, double gamma)
{
    const double p = sigmoid(x);
    const double pt = y * p + (1 - y) * (1 - p);
    const double at = alpha < 0 ? 1.0 : alpha * y + (1 - alpha) * (1 - y);
    return at * std::pow(1 - pt, gamma) * bce(x, y);
}

inline std::vector<double> tversky(const dims& d, const std::vector<double>& x, const std::vector<double>& y,
                                   double afp, double afn, double eps)
{
    std::vector<double> out;
    for (int b = 0; b < d.b; ++b)
        for (int k = 0; k < d.k; ++k) {
            double tp = 0, fp = 0, fn = 0;
            for (int i = 0; i < d.pixels(); ++i) {
                const double t = y[b * d.pixels() + i];
                if (t == 255)
                    continue;
                const double p = sigmoid(x[(b * d.k + k) * d.pixels() + i]);
                tp += p * t;
                fp += p * (1 - t);
                fn += (1 - p) * t;
            }
            out.push_back(1 - (tp + eps) / (tp + afp * fp + afn * fn + eps));
        }
    return out;
}

/// Closed-form least squares by the normal equations, then the mean absolute residual.
inline std::vector<double> ssi(const dims& d, const std::vector<double>& x, const std::vector<double>& y)
{
    std::vector<double> out;
    for (int b = 0; b < d.b; ++b)
        for (int k = 0; k < d.k; ++k) {
            double n = d.pixels(), sx = 0, sy = 0, sxx = 0, sxy = 0;
            for (int i = 0; i < d.pixels(); ++i) {
                const double u = x[(b * d.k + k) * d.pixels() + i], v = y[b * d.pixels() + i];
                sx += u, sy += v, sxx += u * u, sxy += u * v;
            }
            const double s = (n * sxy - sx * sy) / (n * sxx - sx * sx), t = (sy - s * sx) / n;
            double l = 0;
            for (int i = 0; i < d.pixels(); ++i)
                l += std::abs(s * x[(b * d.k + k) * d.pixels() + i] + t - y[b * d.pixels() + i]);
            out.push_back(l / n);
        }
    return out;
}

}  // namespace vita::test::ref
