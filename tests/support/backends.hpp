#pragma once
// The backends the typed tests run over: one "maker" per backend × element type that builds a
// backend value of rank N from host values. TEMPLATE_LIST_TEST_CASE(..., vita::test::all_makers).
#include <array>
#include <string>
#include <tuple>
#include <vector>

#include <vita/backend/eigen.hpp>
#include <vita/backend/xtensor.hpp>
#ifdef VITA_WITH_TORCH
#include <vita/backend/torch.hpp>
#endif
#include <vita/core/shape.hpp>

#include "backend/vector_backend.hpp"

namespace vita::test {

template <class T>
struct eigen_maker
{
    using scalar = T;
    static constexpr const char* name = "eigen";
    template <int N>
    static Eigen::Tensor<T, N, Eigen::RowMajor> make(const std::vector<T>& v, const shape_t& s)
    {
        std::array<Eigen::Index, N> d{};
        for (int i = 0; i < N; ++i)
            d[i] = s.at(i);
        Eigen::Tensor<T, N, Eigen::RowMajor> out(d);
        std::copy(v.begin(), v.end(), out.data());
        return out;
    }
};

template <class T>
struct xtensor_maker
{
    using scalar = T;
    static constexpr const char* name = "xtensor";
    template <int N>
    static xt::xarray<T> make(const std::vector<T>& v, const shape_t& s)
    {
        xt::xarray<T> out = xt::xarray<T>::from_shape(std::vector<std::size_t>(s.begin(), s.end()));
        std::copy(v.begin(), v.end(), out.data());
        return out;
    }
};

/// The test suite's own backend (backend/vector_backend.hpp): proves that a fourth backend needs no algorithm change.
template <class T>
struct vector_maker
{
    using scalar = T;
    static constexpr const char* name = "vector";
    template <int N>
    static vec_tensor<T> make(const std::vector<T>& v, const shape_t& s)
    {
        return {s, v};
    }
};

#ifdef VITA_WITH_TORCH
template <class T>
struct torch_maker
{
    using scalar = T;
    static constexpr const char* name = "torch";
    template <int N>
    static ::torch::Tensor make(const std::vector<T>& v, const shape_t& s)
    {
        return ::torch::from_blob(const_cast<T*>(v.data()), s, ::c10::CppTypeToScalarType<T>::value).clone();
    }
};
#endif

using all_makers = std::tuple<eigen_maker<float>, eigen_maker<double>, xtensor_maker<float>, xtensor_maker<double>,
                              vector_maker<float>, vector_maker<double>
#ifdef VITA_WITH_TORCH
                              ,
                              torch_maker<float>, torch_maker<double>
#endif
                              >;

/// Host copy in double of any backend value.
template <class X>
std::vector<double> host(const X& x)
{
    return vita::backend_for_t<X>::template to_host<double>(x);
}

}  // namespace vita::test
