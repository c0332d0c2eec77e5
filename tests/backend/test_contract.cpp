// Every backend satisfies the contract of docs/backends.md, checked at compile time; the scalar
// backend satisfies its element-wise part. (tests/compile_fail/incomplete_backend.cpp is the
// negative case: a backend missing a primitive fails with a sentence naming it.)
#include <catch2/catch.hpp>

#include <vita/backend/contract.hpp>
#include <vita/backend/scalar.hpp>

#include "support/backends.hpp"

namespace {

using vita::backend::check_backend;
using vita::backend::check_elementwise_backend;

template <class T, int N>
using eigen_tensor = Eigen::Tensor<T, N, Eigen::RowMajor>;
template <class T, int N>
using eigen_map = Eigen::TensorMap<eigen_tensor<T, N>>;

static_assert(check_backend<vita::backend::eigen, eigen_tensor<float, 3>>());
static_assert(check_backend<vita::backend::eigen, eigen_tensor<double, 2>>());
static_assert(check_backend<vita::backend::eigen, eigen_map<float, 4>>());
static_assert(check_backend<vita::backend::xtensor, xt::xarray<float>>());
static_assert(check_backend<vita::backend::xtensor, xt::xarray<double>>());
static_assert(check_backend<vita::test::vector_backend, vita::test::vec_tensor<float>>());
static_assert(check_backend<vita::test::vector_backend, vita::test::vec_tensor<double>>());
#ifdef VITA_WITH_TORCH
static_assert(check_backend<vita::backend::torch, torch::Tensor>());
#endif
static_assert(check_elementwise_backend<vita::backend::scalar, float>());
static_assert(check_elementwise_backend<vita::backend::scalar, double>());

// Deduction picks the backend from the value type alone.
static_assert(std::is_same_v<vita::backend_for_t<eigen_map<const double, 2>>, vita::backend::eigen>);
static_assert(std::is_same_v<vita::backend_for_t<const xt::xarray<float>&>, vita::backend::xtensor>);
static_assert(std::is_same_v<vita::backend_for_t<vita::test::vec_tensor<float>>, vita::test::vector_backend>);
static_assert(std::is_same_v<vita::backend_for_t<float>, vita::backend::scalar>);
static_assert(!vita::has_backend_v<std::vector<float>>);

}  // namespace

TEMPLATE_LIST_TEST_CASE("every maker's values deduce a backend that satisfies the contract", "[backend][contract]",
                        vita::test::all_makers)
{
    using X = decltype(TestType::template make<2>({}, {0, 0}));
    using B = vita::backend_for_t<X>;
    STATIC_REQUIRE(check_backend<B, X>());
}
