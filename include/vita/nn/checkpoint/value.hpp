#pragma once
/// @file
/// The values a `torch.save` file holds, as the unpickler returns them and the pickler takes them.
///
/// A checkpoint is a Python object graph. vita reads the part of it that `torch.save` writes for
/// models and training state: None, bool, int, float, str, list, tuple, dict (plain or
/// `collections.OrderedDict`, both in insertion order) and tensors. Lists and dicts are shared by
/// reference, as in Python, so an object that the pickle refers to twice is one object here too.
/// A `global_ref` names a Python global (`torch.float32`, `torch.FloatStorage`) that the file
/// refers to as a value; vita never imports or runs it.
///
/// @code
/// const auto& top = vita::nn::checkpoint::read_checkpoint("run.pt").as_dict();
/// std::int64_t epoch = top.at("epoch").as_int();
/// @endcode

#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <utility>
#include <variant>
#include <vector>

// <torch/types.h> first: <torch/ordered_dict.h> uses TORCH_CHECK without including c10's macros,
// which clang (unlike gcc) reports in the uninstantiated templates.
#include <torch/types.h>
#include <torch/ordered_dict.h>

#include <vita/core/error.hpp>

namespace vita::nn::checkpoint {

/// Parameters and buffers by their dotted name (`image_encoder.trunk.pos_embed`), in file order:
/// the type that `Module::named_parameters()` returns.
using state_dict = torch::OrderedDict<std::string, torch::Tensor>;

/// Python's None.
struct none
{};

/// A Python global referred to as a value: `module.name`, e.g. `torch.float32`.
struct global_ref
{
    std::string module;
    std::string name;

    std::string qualified_name() const { return module + "." + name; }
};

class value;
class dict;

/// A Python list (shared by reference).
using list = std::vector<value>;

/// One value of a checkpoint's object graph.
class value
{
    struct tuple_items
    {
        std::shared_ptr<const std::vector<value>> items;
    };
public:
    /// The Python type of a value, for dispatch and error messages.
    enum class kind
    {
        none,
        boolean,
        integer,
        floating,
        string,
        list,
        tuple,
        dict,
        tensor,
        global
    };

    value() = default;  ///< None
    value(none) {}
    value(bool b) : v_(b) {}
    value(std::int64_t i) : v_(i) {}
    value(int i) : v_(static_cast<std::int64_t>(i)) {}
    value(double d) : v_(d) {}
    value(std::string s) : v_(std::move(s)) {}
    value(const char* s) : v_(std::string(s)) {}
    value(torch::Tensor t) : v_(std::move(t)) {}
    value(global_ref g) : v_(std::move(g)) {}
    value(list l) : v_(std::make_shared<list>(std::move(l))) {}
    value(dict d);

    /// A tuple: immutable, distinct from a list of the same items.
    static value tuple(std::vector<value> items)
    {
        value t;
        t.v_ = tuple_items{std::make_shared<const std::vector<value>>(std::move(items))};
        return t;
    }

    kind type() const { return static_cast<kind>(v_.index()); }
    /// "None", "bool", "int", "float", "str", "list", "tuple", "dict", "tensor" or "global".
    const char* type_name() const { return name_of(type()); }
    static const char* name_of(kind k)
    {
        constexpr const char* names[] = {"None", "bool", "int", "float", "str",
                                         "list", "tuple", "dict", "tensor", "global"};
        return names[static_cast<int>(k)];
    }

    bool is_none() const { return type() == kind::none; }
    bool is(kind k) const { return type() == k; }

    // Typed access: each throws `vita::io_error` "expected <kind>, found <kind>" on a mismatch.
    bool as_bool() const { return std::get<bool>(checked(kind::boolean)); }
    std::int64_t as_int() const { return std::get<std::int64_t>(checked(kind::integer)); }
    /// A float, or an int converted to double (Python accepts both where a number is expected).
    double as_double() const
    {
        if (type() == kind::integer)
            return static_cast<double>(std::get<std::int64_t>(v_));
        return std::get<double>(checked(kind::floating));
    }
    const std::string& as_string() const { return std::get<std::string>(checked(kind::string)); }
    const torch::Tensor& as_tensor() const { return std::get<torch::Tensor>(checked(kind::tensor)); }
    const global_ref& as_global() const { return std::get<global_ref>(checked(kind::global)); }
    const list& as_list() const { return *std::get<std::shared_ptr<list>>(checked(kind::list)); }
    list& as_list() { return *std::get<std::shared_ptr<list>>(checked(kind::list)); }
    const std::vector<value>& as_tuple() const { return *std::get<tuple_items>(checked(kind::tuple)).items; }
    const dict& as_dict() const { return *std::get<std::shared_ptr<dict>>(checked(kind::dict)); }
    dict& as_dict() { return *std::get<std::shared_ptr<dict>>(checked(kind::dict)); }

    /// True when both are equal None/bool/int/str values: the keys that dicts compare.
    friend bool same_key(const value& a, const value& b)
    {
        if (a.type() != b.type())
            return false;
        switch (a.type()) {
            case kind::none: return true;
            case kind::boolean: return a.as_bool() == b.as_bool();
            case kind::integer: return a.as_int() == b.as_int();
            case kind::string: return a.as_string() == b.as_string();
            default: return false;
        }
    }

private:
    // The order of the alternatives is that of `kind`.
    using variant_type = std::variant<none, bool, std::int64_t, double, std::string, std::shared_ptr<list>, tuple_items,
                                      std::shared_ptr<dict>, torch::Tensor, global_ref>;

    const variant_type& checked(kind expected) const
    {
        if (type() != expected)
            throw io_error(std::string("expected ") + name_of(expected) + ", found " + type_name());
        return v_;
    }

    variant_type v_;
};

/// A Python dict or `collections.OrderedDict`: entries in insertion order; setting an existing key
/// replaces its value, as in Python. String keys (all of a state dict's) are found by hashing.
class dict
{
public:
    using entry = std::pair<value, value>;

    std::size_t size() const { return entries_.size(); }
    bool empty() const { return entries_.empty(); }
    auto begin() const { return entries_.begin(); }
    auto end() const { return entries_.end(); }

    /// The value of `key`, or nullptr.
    const value* find(const value& key) const
    {
        const auto i = index_of(key);
        return i == npos ? nullptr : &entries_[i].second;
    }
    /// The value of `key`; throws `vita::io_error` "no key '<key>'" when absent.
    const value& at(const std::string& key) const
    {
        if (const value* v = find(key))
            return *v;
        throw missing_key_error("no key '" + key + "'");
    }
    void set(value key, value v)
    {
        if (const auto i = index_of(key); i != npos) {
            entries_[i].second = std::move(v);
            return;
        }
        if (key.is(value::kind::string))
            by_string_.emplace(key.as_string(), entries_.size());
        entries_.emplace_back(std::move(key), std::move(v));
    }

private:
    static constexpr std::size_t npos = static_cast<std::size_t>(-1);

    std::size_t index_of(const value& key) const
    {
        if (key.is(value::kind::string)) {
            const auto it = by_string_.find(key.as_string());
            return it == by_string_.end() ? npos : it->second;
        }
        for (std::size_t i = 0; i < entries_.size(); ++i)
            if (same_key(entries_[i].first, key))
                return i;
        return npos;
    }

    std::vector<entry> entries_;
    std::unordered_map<std::string, std::size_t> by_string_;
};

inline value::value(dict d) : v_(std::make_shared<dict>(std::move(d))) {}

}  // namespace vita::nn::checkpoint
