// A user's program: includes the umbrella header of the installed package and runs the paper's
// inference post-processing on Eigen tensors.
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
    return s > 2.9 && s < 3.1 ? 0 : 1;
}
