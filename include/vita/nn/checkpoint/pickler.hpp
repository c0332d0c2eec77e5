#pragma once
/// @file
/// A pickler that writes checkpoint values as `torch.save` does: pickle protocol 2, tensors as
/// `torch._utils._rebuild_tensor_v2` calls over persistent storage ids.
///
/// Output opcodes: PROTO 2, NONE, NEWTRUE/NEWFALSE, BININT1/BININT2/BININT/LONG1, BINFLOAT,
/// BINUNICODE, EMPTY_TUPLE/TUPLE, EMPTY_LIST/APPENDS, EMPTY_DICT/SETITEMS, GLOBAL, REDUCE,
/// BINPERSID and STOP (no memo: every object is written where it occurs). Dicts are written as
/// plain dicts, which Python's `Module.load_state_dict` accepts as it does an `OrderedDict`.
/// Each tensor is written as its own contiguous CPU storage, so views are saved as copies.
///
/// @code
/// std::string bytes = vita::nn::checkpoint::pickle(object, save_storage);  // the data.pkl record
/// @endcode

#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <string>

#include <torch/types.h>

#include <vita/nn/checkpoint/storage_types.hpp>
#include <vita/nn/checkpoint/value.hpp>

namespace vita::nn::checkpoint {

/// Stores the bytes of a contiguous CPU tensor as a storage record and returns its key ("0", "1", ...).
using storage_saver = std::function<std::string(const torch::Tensor& contiguous_cpu)>;

namespace detail {

class pickler
{
public:
    explicit pickler(const storage_saver& save_storage) : save_storage_(save_storage) {}

    std::string run(const value& v)
    {
        out_ += "\x80\x02";
        write(v);
        out_ += '.';
        return std::move(out_);
    }

private:
    template <class T>
    void put_le(T x, std::size_t bytes = sizeof(T))
    {
        const auto u = static_cast<std::uint64_t>(x);
        for (std::size_t i = 0; i < bytes; ++i)
            out_ += static_cast<char>((u >> (8 * i)) & 0xff);
    }

    void write_int(std::int64_t i)
    {
        if (i >= 0 && i < 256) {
            out_ += 'K';
            put_le(i, 1);
        } else if (i >= 0 && i < 65536) {
            out_ += 'M';
            put_le(i, 2);
        } else if (i >= std::numeric_limits<std::int32_t>::min() && i <= std::numeric_limits<std::int32_t>::max()) {
            out_ += 'J';
            put_le(i, 4);
        } else {
            out_ += "\x8a\x08";  // LONG1 with 8 bytes of two's complement
            put_le(i, 8);
        }
    }

    void write_double(double d)
    {
        std::uint64_t u;
        std::memcpy(&u, &d, sizeof u);
        out_ += 'G';
        for (int i = 7; i >= 0; --i)
            out_ += static_cast<char>((u >> (8 * i)) & 0xff);
    }

    void write_string(const std::string& s)
    {
        out_ += 'X';
        put_le(static_cast<std::uint32_t>(s.size()));
        out_ += s;
    }

    void write_global(const std::string& module, const std::string& name)
    {
        out_ += 'c';
        out_ += module + '\n' + name + '\n';
    }

    void write_int_tuple(c10::IntArrayRef xs)
    {
        out_ += '(';
        for (auto x : xs)
            write_int(x);
        out_ += 't';
    }

    void write_tensor(const torch::Tensor& t)
    {
        const auto contiguous = t.detach().to(torch::kCPU).contiguous();
        const auto type = storage_of_dtype(contiguous.scalar_type());
        write_global("torch._utils", "_rebuild_tensor_v2");
        out_ += '(';
        out_ += '(';  // the persistent id ('storage', torch.<Type>Storage, key, 'cpu', numel)
        write_string("storage");
        write_global("torch", type);
        write_string(save_storage_(contiguous));
        write_string("cpu");
        write_int(contiguous.numel());
        out_ += "tQ";
        write_int(0);  // storage offset
        write_int_tuple(contiguous.sizes());
        write_int_tuple(contiguous.strides());
        out_ += '\x89';  // requires_grad False
        write_global("collections", "OrderedDict");
        out_ += ")R";  // backward hooks: OrderedDict()
        out_ += "tR";
    }

    void write(const value& v)
    {
        switch (v.type()) {
            case value::kind::none: out_ += 'N'; break;
            case value::kind::boolean: out_ += v.as_bool() ? '\x88' : '\x89'; break;
            case value::kind::integer: write_int(v.as_int()); break;
            case value::kind::floating: write_double(v.as_double()); break;
            case value::kind::string: write_string(v.as_string()); break;
            case value::kind::tensor: write_tensor(v.as_tensor()); break;
            case value::kind::global: write_global(v.as_global().module, v.as_global().name); break;
            case value::kind::list:
                out_ += ']';
                if (!v.as_list().empty()) {
                    out_ += '(';
                    for (const auto& item : v.as_list())
                        write(item);
                    out_ += 'e';
                }
                break;
            case value::kind::tuple:
                out_ += '(';
                for (const auto& item : v.as_tuple())
                    write(item);
                out_ += 't';
                break;
            case value::kind::dict:
                out_ += '}';
                if (!v.as_dict().empty()) {
                    out_ += '(';
                    for (const auto& [key, item] : v.as_dict()) {
                        write(key);
                        write(item);
                    }
                    out_ += 'u';
                }
                break;
        }
    }

    const storage_saver& save_storage_;
    std::string out_;
};

}  // namespace detail

/// The pickle of `v`; each tensor's bytes go to `save_storage`. Throws `vita::argument_error`
/// for a tensor type that checkpoints cannot hold (see storage_types.hpp).
inline std::string pickle(const value& v, const storage_saver& save_storage)
{
    return detail::pickler(save_storage).run(v);
}

}  // namespace vita::nn::checkpoint
