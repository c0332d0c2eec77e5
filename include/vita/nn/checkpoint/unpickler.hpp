#pragma once
/// @file
/// An unpickler for the part of the pickle format that `torch.save` writes.
///
/// `torch.save` pickles the saved object with protocol 2 (`pickle_protocol` can raise it) and
/// replaces each tensor storage by a persistent id `('storage', torch.<Type>Storage, key,
/// location, numel)`, whose bytes are a separate record. This unpickler runs the opcodes of
/// protocols 2 to 5 that describe None, bools, ints, floats, strings, bytes (read as strings),
/// tuples, lists, dicts, the memo, globals, `REDUCE`, `BUILD` and persistent ids. It calls no
/// Python code: `REDUCE` is evaluated only for the callables `torch.save` emits for tensors and
/// state dicts, and any other global is rejected where it appears:
/// - `collections.OrderedDict()` → an empty `dict`; the `BUILD` that follows (a state dict's
///   `_metadata`, the per-module versions) is read and dropped, since C++ modules have no use for it;
/// - `torch._utils._rebuild_tensor_v2(storage, offset, size, stride, requires_grad, hooks[, metadata])`
///   → a tensor viewing the storage with that offset, sizes and strides (shared storages stay shared);
/// - `torch._utils._rebuild_parameter(tensor, requires_grad, hooks)` → the tensor;
/// - `torch.<Type>Storage` (see storage_types.hpp) and `torch.<dtype>` → a `global_ref` value.
/// Legacy (pre-1.6) `torch.save` files, `torch.storage._load_from_bytes` and TorchScript
/// archives are not of this kind. Each storage key is loaded once, on first use.
///
/// Objects are trees: a list or dict that is modified after a second reference to it was taken
/// (DUP, or BINGET from the memo) is refused, so a recursive object (a list that contains itself,
/// which `pickle` can write and `torch.save` never does) cannot leak as a reference cycle; shared
/// references to finished objects load and stay shared. Containers nest at most
/// `max_pickle_depth` (1000, Python's own recursion limit, which bounds what `pickle` writes)
/// levels deep, so that destroying the result cannot overflow the stack.
///
/// Errors are `vita::io_error`s that name the opcode or global, its byte offset and the source:
/// "unsupported pickle opcode 0x63 at offset 18 in 'model.pt' (data.pkl)".
///
/// @code
/// auto obj = vita::nn::checkpoint::unpickle(bytes.data(), bytes.size(), load_storage, "'model.pt' (data.pkl)");
/// @endcode

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <optional>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include <torch/types.h>

#include <vita/core/error.hpp>
#include <vita/core/shape.hpp>
#include <vita/nn/checkpoint/storage_types.hpp>
#include <vita/nn/checkpoint/value.hpp>

namespace vita::nn::checkpoint {

/// Returns the storage of persistent id key `key`: a 1-D CPU tensor of `numel` elements of `dtype`
/// that views its whole storage from offset 0 (tensors are rebuilt as strided views of it).
using storage_loader = std::function<torch::Tensor(const std::string& key, torch::Dtype dtype, std::int64_t numel)>;

/// The deepest nesting of lists, tuples and dicts that `unpickle` reads (see the file comment).
inline constexpr std::size_t max_pickle_depth = 1000;

namespace detail {

class unpickler
{
public:
    unpickler(const std::uint8_t* data, std::size_t size, const storage_loader& load_storage, std::string source)
        : data_(data), size_(size), load_storage_(load_storage), source_(std::move(source))
    {}

    value run()
    {
        for (;;) {
            const std::size_t at = pos_;
            const std::uint8_t op = read<std::uint8_t>(at);
            switch (op) {
                case 0x80:  // PROTO
                    if (const auto v = read<std::uint8_t>(at); v > 5)
                        fail(at, "pickle protocol " + std::to_string(v) + " is newer than 5");
                    break;
                case 0x95:  // FRAME: a length prefix, the data follows inline
                    read<std::uint64_t>(at);
                    break;
                case '.':  // STOP
                    if (stack_.size() != 1 || !marks_.empty())
                        fail(at, "malformed pickle: STOP with " + std::to_string(stack_.size()) +
                                     " values on the stack");
                    return std::move(stack_.back());
                case '(': marks_.push_back(stack_.size()); break;  // MARK
                case '0': pop(at); break;                           // POP
                case '1': pop_mark(at); break;                      // POP_MARK
                case '2': push_reference(top(at)); break;           // DUP
                case 'N': stack_.emplace_back(); break;             // NONE
                case 0x88: stack_.emplace_back(true); break;        // NEWTRUE
                case 0x89: stack_.emplace_back(false); break;       // NEWFALSE
                case 'J': stack_.emplace_back(std::int64_t{read<std::int32_t>(at)}); break;   // BININT
                case 'K': stack_.emplace_back(std::int64_t{read<std::uint8_t>(at)}); break;   // BININT1
                case 'M': stack_.emplace_back(std::int64_t{read<std::uint16_t>(at)}); break;  // BININT2
                case 0x8a: stack_.emplace_back(read_long(read<std::uint8_t>(at), at)); break; // LONG1
                case 0x8b: stack_.emplace_back(read_long(read<std::uint32_t>(at), at)); break; // LONG4
                case 'G': stack_.emplace_back(read_binfloat(at)); break;                       // BINFLOAT
                case 'X': stack_.emplace_back(read_string(read<std::uint32_t>(at), at)); break; // BINUNICODE
                case 0x8c: stack_.emplace_back(read_string(read<std::uint8_t>(at), at)); break; // SHORT_BINUNICODE
                case 0x8d: stack_.emplace_back(read_string(read<std::uint64_t>(at), at)); break; // BINUNICODE8
                case 'T': stack_.emplace_back(read_string(read<std::uint32_t>(at), at)); break; // BINSTRING
                case 'U': stack_.emplace_back(read_string(read<std::uint8_t>(at), at)); break;  // SHORT_BINSTRING
                case 'B': stack_.emplace_back(read_string(read<std::uint32_t>(at), at)); break; // BINBYTES
                case 'C': stack_.emplace_back(read_string(read<std::uint8_t>(at), at)); break;  // SHORT_BINBYTES
                case 0x8e: stack_.emplace_back(read_string(read<std::uint64_t>(at), at)); break; // BINBYTES8
                case ')': push_container(value::tuple({}), {}, at); break;                      // EMPTY_TUPLE
                case 't': push_tuple(pop_mark(at), at); break;                                   // TUPLE
                case 0x85: push_tuple(pop_n(1, at), at); break;                                  // TUPLE1
                case 0x86: push_tuple(pop_n(2, at), at); break;                                  // TUPLE2
                case 0x87: push_tuple(pop_n(3, at), at); break;                                  // TUPLE3
                case ']': push_container(list{}, {}, at); break;                                 // EMPTY_LIST
                case 'l': {                                                                      // LIST
                    auto items = pop_mark(at);
                    const auto depth = 1 + max_depth(items);
                    push_container(std::move(items), depth, at);
                    break;
                }
                case 'a': {  // APPEND
                    auto item = pop(at);
                    auto& l = mutable_top(value::kind::list, "APPEND", at);
                    grow(l, depth_of(item) + 1, at);
                    l.as_list().push_back(std::move(item));
                    break;
                }
                case 'e': {  // APPENDS
                    auto items = pop_mark(at);
                    auto& l = mutable_top(value::kind::list, "APPENDS", at);
                    grow(l, max_depth(items) + 1, at);
                    l.as_list().insert(l.as_list().end(), std::make_move_iterator(items.begin()),
                                       std::make_move_iterator(items.end()));
                    break;
                }
                case '}': push_container(dict{}, {}, at); break;  // EMPTY_DICT
                case 'd': {                                       // DICT
                    auto items = pop_mark(at);
                    value d{dict{}};
                    const auto depth = 1 + max_depth(items);
                    set_items(d.as_dict(), std::move(items), at);
                    push_container(std::move(d), depth, at);
                    break;
                }
                case 's': {  // SETITEM
                    auto v = pop(at);
                    auto k = pop(at);
                    auto& d = mutable_top(value::kind::dict, "SETITEM", at);
                    grow(d, std::max(depth_of(k), depth_of(v)) + 1, at);
                    d.as_dict().set(std::move(k), std::move(v));
                    break;
                }
                case 'u': {  // SETITEMS
                    auto items = pop_mark(at);
                    auto& d = mutable_top(value::kind::dict, "SETITEMS", at);
                    grow(d, max_depth(items) + 1, at);
                    set_items(d.as_dict(), std::move(items), at);
                    break;
                }
                case 'q': memo_[read<std::uint8_t>(at)] = top(at); break;   // BINPUT
                case 'r': memo_[read<std::uint32_t>(at)] = top(at); break;  // LONG_BINPUT
                case 0x94: {                                                // MEMOIZE
                    const auto index = memo_.size();
                    memo_[index] = top(at);
                    break;
                }
                case 'h': push_reference(memo(read<std::uint8_t>(at), at)); break;   // BINGET
                case 'j': push_reference(memo(read<std::uint32_t>(at), at)); break;  // LONG_BINGET
                case 'c': {                                                            // GLOBAL
                    auto module = read_line(at);
                    auto name = read_line(at);
                    stack_.push_back(resolve_global(std::move(module), std::move(name), at));
                    break;
                }
                case 0x93: {  // STACK_GLOBAL
                    auto name = pop(at);
                    auto module = pop(at);
                    if (!name.is(value::kind::string) || !module.is(value::kind::string))
                        fail(at, "malformed pickle: STACK_GLOBAL needs two strings");
                    stack_.push_back(resolve_global(module.as_string(), name.as_string(), at));
                    break;
                }
                case 'R': {  // REDUCE
                    auto args = pop(at);
                    auto callable = pop(at);
                    auto result = call(callable, args, at);
                    if (result.is(value::kind::dict))  // collections.OrderedDict(): a new, empty dict
                        push_container(std::move(result), {}, at);
                    else
                        stack_.push_back(std::move(result));
                    break;
                }
                case 'b': {  // BUILD: only the instance state of an OrderedDict (a state dict's _metadata)
                    pop(at);
                    top_of(value::kind::dict, "BUILD", at);
                    break;
                }
                case 'Q': {  // BINPERSID
                    auto pid = pop(at);
                    stack_.push_back(persistent_load(pid, at));
                    break;
                }
                default: {
                    char hex[8];
                    std::snprintf(hex, sizeof hex, "0x%02x", op);
                    fail(at, std::string("unsupported pickle opcode ") + hex);
                }
            }
        }
    }

private:
    [[noreturn]] void fail(std::size_t at, const std::string& what, const std::string& hint = "") const
    {
        throw corrupt_file_error(what + " at offset " + std::to_string(at) + " in " + source_ + hint);
    }

    void need(std::size_t n, std::size_t at) const
    {
        if (n > size_ - pos_)
            fail(at, "truncated pickle: the opcode needs " + std::to_string(n) + " more bytes than the " +
                         std::to_string(size_ - pos_) + " left");
    }

    /// A little-endian integer of type T.
    template <class T>
    T read(std::size_t at)
    {
        need(sizeof(T), at);
        std::uint64_t u = 0;
        for (std::size_t i = 0; i < sizeof(T); ++i)
            u |= std::uint64_t{data_[pos_ + i]} << (8 * i);
        pos_ += sizeof(T);
        return static_cast<T>(u);
    }

    std::int64_t read_long(std::uint64_t n, std::size_t at)
    {
        if (n > 8)
            fail(at, "an integer of " + std::to_string(n) + " bytes does not fit in 64 bits");
        need(n, at);
        std::uint64_t u = 0;
        for (std::size_t i = 0; i < n; ++i)
            u |= std::uint64_t{data_[pos_ + i]} << (8 * i);
        if (n > 0 && n < 8 && (data_[pos_ + n - 1] & 0x80))  // sign-extend two's complement
            u |= ~std::uint64_t{0} << (8 * n);
        pos_ += n;
        return static_cast<std::int64_t>(u);
    }

    double read_binfloat(std::size_t at)  // big-endian IEEE 754 double
    {
        need(8, at);
        std::uint64_t u = 0;
        for (std::size_t i = 0; i < 8; ++i)
            u = (u << 8) | data_[pos_ + i];
        pos_ += 8;
        double d;
        std::memcpy(&d, &u, sizeof d);
        return d;
    }

    std::string read_string(std::uint64_t n, std::size_t at)
    {
        need(n, at);
        std::string s(reinterpret_cast<const char*>(data_ + pos_), n);
        pos_ += n;
        return s;
    }

    std::string read_line(std::size_t at)
    {
        const void* nl = std::memchr(data_ + pos_, '\n', size_ - pos_);
        if (!nl)
            fail(at, "truncated pickle: GLOBAL without a line end");
        const auto n = static_cast<std::size_t>(static_cast<const std::uint8_t*>(nl) - (data_ + pos_));
        std::string s = read_string(n, at);
        ++pos_;
        return s;
    }

    value& top(std::size_t at)
    {
        if (stack_.empty() || (!marks_.empty() && marks_.back() == stack_.size()))
            fail(at, "malformed pickle: the stack is empty");
        return stack_.back();
    }

    value& top_of(value::kind k, const char* opcode, std::size_t at)
    {
        value& v = top(at);
        if (!v.is(k))
            fail(at, std::string("malformed pickle: ") + opcode + " on a value of type " + v.type_name());
        return v;
    }

    // The identity of a container (the address of its items), nullptr for other values.
    static const void* address_of(const value& v)
    {
        switch (v.type()) {
            case value::kind::list: return &v.as_list();
            case value::kind::tuple: return &v.as_tuple();
            case value::kind::dict: return &v.as_dict();
            default: return nullptr;
        }
    }

    /// The nesting depth of `v`: 0 for a scalar, 1 for an empty container.
    std::size_t depth_of(const value& v) const
    {
        const void* a = address_of(v);
        if (!a)
            return 0;
        const auto it = depth_.find(a);
        return it == depth_.end() ? 1 : it->second;
    }

    std::size_t max_depth(const std::vector<value>& items) const
    {
        std::size_t d = 0;
        for (const auto& v : items)
            d = std::max(d, depth_of(v));
        return d;
    }

    void check_depth(std::size_t depth, std::size_t at) const
    {
        if (depth > max_pickle_depth)
            fail(at, "malformed pickle: containers nested deeper than " + std::to_string(max_pickle_depth) + " levels");
    }

    /// Pushes a container made here (not yet referred to elsewhere) of nesting depth `depth`
    /// (default: 1, empty).
    void push_container(value v, std::optional<std::size_t> depth, std::size_t at)
    {
        const std::size_t d = depth.value_or(1);
        check_depth(d, at);
        const void* a = address_of(v);
        depth_[a] = d;
        shared_.erase(a);  // the address of a destroyed container may be reused
        stack_.push_back(std::move(v));
    }

    void push_tuple(std::vector<value> items, std::size_t at)
    {
        const auto depth = 1 + max_depth(items);
        push_container(value::tuple(std::move(items)), depth, at);
    }

    /// Pushes a second reference to `v` (DUP, BINGET): a list or dict is from then on read-only.
    void push_reference(value v)
    {
        if (v.is(value::kind::list) || v.is(value::kind::dict))
            shared_.insert(address_of(v));
        stack_.push_back(std::move(v));
    }

    /// The list or dict on top of the stack, to be modified (see the file comment).
    value& mutable_top(value::kind k, const char* opcode, std::size_t at)
    {
        value& v = top_of(k, opcode, at);
        if (shared_.count(address_of(v)))
            fail(at, std::string("unsupported pickle: ") + opcode + " modifies a " + v.type_name() +
                         " after a second reference to it was taken (a recursive object, which vita does not read)");
        return v;
    }

    void grow(value& container, std::size_t depth, std::size_t at)
    {
        check_depth(depth, at);
        auto& d = depth_[address_of(container)];
        d = std::max({d, depth, std::size_t{1}});
    }

    value pop(std::size_t at)
    {
        value v = std::move(top(at));
        stack_.pop_back();
        return v;
    }

    std::vector<value> pop_n(std::size_t n, std::size_t at)
    {
        const std::size_t floor = marks_.empty() ? 0 : marks_.back();
        if (stack_.size() - floor < n)
            fail(at, "malformed pickle: the stack holds fewer than " + std::to_string(n) + " values");
        std::vector<value> items(std::make_move_iterator(stack_.end() - static_cast<std::ptrdiff_t>(n)),
                                 std::make_move_iterator(stack_.end()));
        stack_.resize(stack_.size() - n);
        return items;
    }

    std::vector<value> pop_mark(std::size_t at)
    {
        if (marks_.empty())
            fail(at, "malformed pickle: no MARK on the stack");
        const std::size_t mark = marks_.back();
        marks_.pop_back();
        std::vector<value> items(std::make_move_iterator(stack_.begin() + static_cast<std::ptrdiff_t>(mark)),
                                 std::make_move_iterator(stack_.end()));
        stack_.resize(mark);
        return items;
    }

    void set_items(dict& d, std::vector<value> items, std::size_t at)
    {
        if (items.size() % 2 != 0)
            fail(at, "malformed pickle: an odd number of values for dict items");
        for (std::size_t i = 0; i < items.size(); i += 2)
            d.set(std::move(items[i]), std::move(items[i + 1]));
    }

    const value& memo(std::uint64_t index, std::size_t at) const
    {
        const auto it = memo_.find(index);
        if (it == memo_.end())
            fail(at, "malformed pickle: memo entry " + std::to_string(index) + " was never stored");
        return it->second;
    }

    value resolve_global(std::string module, std::string name, std::size_t at) const
    {
        static const char* const dtypes[] = {"float32", "float64", "float16", "bfloat16", "int64",
                                             "int32",   "int16",   "int8",    "uint8",    "bool"};
        bool known = (module == "collections" && name == "OrderedDict") ||
                     (module == "torch._utils" && (name == "_rebuild_tensor_v2" || name == "_rebuild_parameter"));
        if (module == "torch") {
            known = known || dtype_of_storage(name).has_value();
            for (const char* d : dtypes)
                known = known || name == d;
        }
        if (!known)
            fail(at, "unsupported pickle global '" + module + "." + name + "'",
                 "; vita reads checkpoints of tensors, containers, strings and numbers only");
        return global_ref{std::move(module), std::move(name)};
    }

    value call(const value& callable, const value& args_value, std::size_t at) const
    {
        if (!callable.is(value::kind::global) || !args_value.is(value::kind::tuple))
            fail(at, std::string("malformed pickle: REDUCE of a value of type ") + callable.type_name() +
                         " with arguments of type " + args_value.type_name());
        const auto& fn = callable.as_global();
        const auto& args = args_value.as_tuple();
        const auto qualified = fn.qualified_name();
        if (qualified == "collections.OrderedDict") {
            if (!args.empty())
                fail(at, "unsupported call: collections.OrderedDict with arguments");
            return dict{};
        }
        if (qualified == "torch._utils._rebuild_tensor_v2")
            return rebuild_tensor(args, at);
        if (qualified == "torch._utils._rebuild_parameter") {
            if (args.size() != 3 || !args[0].is(value::kind::tensor))
                fail(at, "malformed pickle: _rebuild_parameter expects (tensor, requires_grad, hooks)");
            return args[0];
        }
        fail(at, "unsupported call of '" + qualified + "'");
    }

    std::vector<std::int64_t> int_tuple(const value& v, const char* what, std::size_t at) const
    {
        if (!v.is(value::kind::tuple))
            fail(at, std::string("malformed tensor: its ") + what + " is of type " + v.type_name() + ", not tuple");
        std::vector<std::int64_t> out;
        for (const auto& e : v.as_tuple()) {
            if (!e.is(value::kind::integer))
                fail(at, std::string("malformed tensor: its ") + what + " holds a value of type " + e.type_name());
            out.push_back(e.as_int());
        }
        return out;
    }

    value rebuild_tensor(const std::vector<value>& args, std::size_t at) const
    {
        // (storage, storage_offset, size, stride, requires_grad, backward_hooks[, metadata])
        if ((args.size() != 6 && args.size() != 7) || !args[0].is(value::kind::tensor) ||
            !args[1].is(value::kind::integer))
            fail(at, "malformed pickle: _rebuild_tensor_v2 expects (storage, offset, size, stride, "
                     "requires_grad, hooks[, metadata])");
        if (args.size() == 7 && !(args[6].is_none() || (args[6].is(value::kind::dict) && args[6].as_dict().empty())))
            fail(at, "unsupported tensor metadata in _rebuild_tensor_v2");
        const auto& storage = args[0].as_tensor();
        const auto offset = args[1].as_int();
        const auto sizes = int_tuple(args[2], "size", at);
        const auto strides = int_tuple(args[3], "stride", at);
        if (sizes.size() != strides.size())
            fail(at, "malformed tensor: " + std::to_string(sizes.size()) + " sizes but " +
                         std::to_string(strides.size()) + " strides");
        // The last element the view reaches must lie inside the storage (computed without
        // overflow: a size or stride of 2^62 in a small file is refused, not wrapped around), and
        // its number of elements must fit in 64 bits.
        if (offset < 0)
            fail(at, "malformed tensor: a negative storage offset " + std::to_string(offset));
        std::int64_t last = offset;
        std::int64_t count = 1;
        bool empty = false, overflow = false;
        for (std::size_t d = 0; d < sizes.size(); ++d) {
            if (sizes[d] < 0 || strides[d] < 0)
                fail(at, "malformed tensor: a negative size or stride");
            empty = empty || sizes[d] == 0;
            std::int64_t reach = 0;
            overflow = overflow || (sizes[d] > 0 && __builtin_mul_overflow(sizes[d] - 1, strides[d], &reach)) ||
                       __builtin_add_overflow(last, reach, &last) || __builtin_mul_overflow(count, sizes[d], &count);
        }
        if (overflow && !empty)
            fail(at, "malformed tensor: sizes " + vita::to_string(sizes) + " and strides " + vita::to_string(strides) +
                         " overflow 64 bits");
        if (!empty && last >= storage.numel())
            fail(at, "malformed tensor: a view of offset " + std::to_string(offset) + " reaches element " +
                         std::to_string(last) + " of a storage of " + std::to_string(storage.numel()));
        return storage.as_strided(sizes, strides, offset);
    }

    value persistent_load(const value& pid, std::size_t at)
    {
        // ('storage', torch.<Type>Storage, key, location, numel); the location is ignored: CPU.
        const auto* t = pid.is(value::kind::tuple) ? &pid.as_tuple() : nullptr;
        if (!t || t->size() != 5 || !(*t)[0].is(value::kind::string) || (*t)[0].as_string() != "storage" ||
            !(*t)[1].is(value::kind::global) || !(*t)[2].is(value::kind::string) ||
            !(*t)[4].is(value::kind::integer))
            fail(at, "unsupported persistent id (expected ('storage', type, key, location, numel))");
        const auto& type = (*t)[1].as_global();
        const auto dtype = type.module == "torch" ? dtype_of_storage(type.name) : std::nullopt;
        if (!dtype)
            fail(at, "unsupported storage type '" + type.qualified_name() + "'");
        const auto& key = (*t)[2].as_string();
        const auto numel = (*t)[4].as_int();
        if (const auto it = storages_.find(key); it != storages_.end()) {
            if (it->second.scalar_type() != *dtype || it->second.numel() != numel)
                fail(at, "storage '" + key + "' is referred to with two different types or sizes");
            return it->second;
        }
        auto storage = load_storage_(key, *dtype, numel);
        storages_.emplace(key, storage);
        return storage;
    }

    const std::uint8_t* data_;
    std::size_t size_;
    std::size_t pos_ = 0;
    const storage_loader& load_storage_;
    std::string source_;
    std::vector<value> stack_;
    std::vector<std::size_t> marks_;
    std::unordered_map<std::uint64_t, value> memo_;
    std::unordered_map<std::string, torch::Tensor> storages_;
    std::unordered_map<const void*, std::size_t> depth_;  // of the containers made here
    std::unordered_set<const void*> shared_;              // lists and dicts referred to twice
};

}  // namespace detail

/// Unpickles `size` bytes at `data`, loading storages through `load_storage`. `source` names the
/// bytes in error messages, e.g. "'model.pt' (data.pkl)". Throws `vita::io_error`.
inline value unpickle(const void* data, std::size_t size, const storage_loader& load_storage, const std::string& source)
{
    return detail::unpickler(static_cast<const std::uint8_t*>(data), size, load_storage, source).run();
}

}  // namespace vita::nn::checkpoint
