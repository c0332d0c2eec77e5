#pragma once
/// @file
/// The storage classes of `torch.save` files and their element types.
///
/// A tensor's storage is written as one record, and the pickle names its element type through a
/// storage class: `torch.FloatStorage` holds float32, `torch.HalfStorage` float16, and so on.
/// This table is the one place that maps those names to LibTorch scalar types, in both directions.
///
/// @code
/// auto dtype = vita::nn::checkpoint::dtype_of_storage("HalfStorage");   // torch::kHalf
/// auto name  = vita::nn::checkpoint::storage_of_dtype(torch::kFloat);   // "FloatStorage"
/// @endcode

#include <array>
#include <optional>
#include <string>
#include <utility>

#include <torch/types.h>

#include <vita/core/error.hpp>

namespace vita::nn::checkpoint {

namespace detail {
inline const auto& storage_table()
{
    static const std::array<std::pair<const char*, torch::Dtype>, 11> table{{
        {"FloatStorage", torch::kFloat},
        {"DoubleStorage", torch::kDouble},
        {"HalfStorage", torch::kHalf},
        {"BFloat16Storage", torch::kBFloat16},
        {"LongStorage", torch::kLong},
        {"IntStorage", torch::kInt},
        {"ShortStorage", torch::kShort},
        {"CharStorage", torch::kChar},
        {"ByteStorage", torch::kByte},
        {"BoolStorage", torch::kBool},
        {"ComplexFloatStorage", torch::kComplexFloat},
    }};
    return table;
}
}  // namespace detail

/// The element type of storage class `torch.<name>`, or nothing for an unknown class.
inline std::optional<torch::Dtype> dtype_of_storage(const std::string& name)
{
    for (const auto& [storage, dtype] : detail::storage_table())
        if (name == storage)
            return dtype;
    return std::nullopt;
}

/// The storage class (without "torch.") that holds elements of `dtype`; throws
/// `vita::argument_error` for a type that `torch.save` files cannot hold.
inline std::string storage_of_dtype(torch::Dtype dtype)
{
    for (const auto& [storage, d] : detail::storage_table())
        if (d == dtype)
            return storage;
    throw argument_error(std::string("tensors of type ") + c10::toString(dtype) +
                         " cannot be written to a checkpoint");
}

}  // namespace vita::nn::checkpoint
