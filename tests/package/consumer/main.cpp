// A user's program: includes the umbrella header of the installed package and runs the paper's
// inference post-processing on Eigen tensors.
#include <cmath>
#include <cstdio>

#include <vita/backend/eigen.hpp>
#include <vita/vita.hpp>

int main()
{
    Eigen::Tensor<double, 2, Eigen::RowMajor> x(2, 3);
    x.setValues({{-1.0, 0.0, 1.0}, {2.0, -2.0, 0.5}});
    using B = vita::backend_for_t<decltype(x)>;
    const double s = B::item(B::sum(B::sigmoid(x)));
    std::printf("vita %s consumer: sum of sigmoids = %.6f\n", vita::version_string, s);
    // σ(−1) + σ(1) = σ(−2) + σ(2) = 1, σ(0) = 0.5, σ(0.5) = 0.622459
    return std::abs(s - 3.122459) < 1e-6 ? 0 : 1;
}
