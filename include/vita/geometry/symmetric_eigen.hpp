#pragma once
/// @file
/// Eigen-decomposition of a symmetric 3×3 matrix by cyclic Jacobi rotations.
///
/// The ground-plane fit needs only the eigenvector of the smallest eigenvalue of a 3×3 scatter
/// matrix. Eigen's `SelfAdjointEigenSolver<Matrix3d>` would do, but outside `vita/backend/` no
/// header includes Eigen (house rule 2), and Jacobi on 3×3 is a few dozen lines, accurate to
/// machine precision for eigenvectors of well-separated eigenvalues and converging in ≤ 6 sweeps.

#include <array>
#include <cmath>
#include <utility>

#include <vita/geometry/vec3.hpp>

namespace vita::geometry {

/// Eigenvalues in ascending order and the matching unit eigenvectors.
struct symmetric_eigen3
{
    std::array<double, 3> values;
    std::array<vec3, 3> vectors;
};

/// Eigen-decomposition of the symmetric matrix `a` (only its upper triangle is read).
///
/// @code
/// auto e = vita::geometry::eigen_symmetric({{{2, 0, 0}, {0, 1, 0}, {0, 0, 3}}});  // e.values == {1, 2, 3}
/// @endcode
inline symmetric_eigen3 eigen_symmetric(std::array<std::array<double, 3>, 3> a)
{
    a[1][0] = a[0][1];
    a[2][0] = a[0][2];
    a[2][1] = a[1][2];
    double v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    double scale = 0;
    for (const auto& row : a)
        for (double x : row)
            scale += x * x;
    for (int sweep = 0; sweep < 32; ++sweep) {
        const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
        if (off <= 1e-34 * scale)
            break;
        for (int p = 0; p < 2; ++p)
            for (int q = p + 1; q < 3; ++q) {
                if (a[p][q] == 0)
                    continue;
                const double theta = (a[q][q] - a[p][p]) / (2 * a[p][q]);
                const double t = std::abs(theta) > 1e150
                                     ? 0.5 / theta
                                     : (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1));
                const double c = 1 / std::sqrt(t * t + 1), s = t * c;
                for (int k = 0; k < 3; ++k) {  // A ← A J
                    const double akp = a[k][p], akq = a[k][q];
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for (int k = 0; k < 3; ++k) {  // A ← Jᵀ A
                    const double apk = a[p][k], aqk = a[q][k];
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for (int k = 0; k < 3; ++k) {  // V ← V J
                    const double vkp = v[k][p], vkq = v[k][q];
                    v[k][p] = c * vkp - s * vkq;
                    v[k][q] = s * vkp + c * vkq;
                }
            }
    }
    std::array<int, 3> order{0, 1, 2};
    for (int i = 0; i < 3; ++i)
        for (int j = i + 1; j < 3; ++j)
            if (a[order[j]][order[j]] < a[order[i]][order[i]])
                std::swap(order[i], order[j]);
    symmetric_eigen3 result{};
    for (int i = 0; i < 3; ++i) {
        const int k = order[i];
        result.values[i] = a[k][k];
        result.vectors[i] = {v[0][k], v[1][k], v[2][k]};
    }
    return result;
}

}  // namespace vita::geometry
