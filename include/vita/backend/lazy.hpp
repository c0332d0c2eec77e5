#pragma once
/// @file
/// Lazy element-wise chains and the expression façade. `vita::backend::lazy<B>` is a backend
/// whose values defer the element-wise primitives of backend `B`; its operators (`+ − * /` with
/// values and scalars) and free functions (`sigmoid`, `square`, `max`, …) let a formula read like
/// its equation.
///
/// - On a backend whose values are contiguous row-major host memory (`B::host_contiguous`:
///   Eigen, xtensor's containers), a chain such as `1 − α·u/(max u + ε)` stays a tree of deferred operations until a
///   reduction, a shape operation or `vita::evaluate` needs its values. Then the tree is evaluated
///   in one pass over the output, a chunk of `lazy_chunk` values at a time (each operation a
///   loop over the chunk in L1), with the element-wise primitives of the lanes backend
///   (<vita/backend/lanes.hpp>) inside `vita::isa::run`: vectorised for the CPU's widest
///   instruction set, as the fused post-processing is. Reductions consume the chunks as they
///   come (sums and means accumulated in double) and never store the operand.
/// - On any other backend (LibTorch, the test suite's vector backend, the scalar and lanes
///   backends) every primitive calls `B` at once and the value holds the result: the
///   façade reads the same and costs nothing, LibTorch's autograd included.
///
/// Lifetime: `vita::lazy(x)` refers to `x` without a copy, like an Eigen `TensorMap`; values
/// computed along the way (reductions, `eval`) are shared by the expressions that read them.
/// Keep what you wrapped alive until the result is evaluated. vita's functions that take plain
/// backend values return plain, evaluated values (`vita::like_input`), so no expression outlives
/// the call that made it.
///
/// @code
/// template <class U> auto confidence(const U& u, double alpha)       // any backend
/// {
///     const auto x = vita::lazy(u);
///     using L = vita::backend_for_t<decltype(x)>;
///     return vita::like_input<U>(1.0 - alpha * x / L::expand_trailing(max(x) + 1e-6, x));
/// }
/// @endcode

#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include <vita/backend/backend.hpp>
#include <vita/backend/lanes.hpp>
#include <vita/backend/primitive_checks.hpp>
#include <vita/backend/static_rank.hpp>
#include <vita/backend/strided.hpp>
#include <vita/config.hpp>
#include <vita/core/isa.hpp>
#include <vita/core/shape.hpp>

namespace vita::backend {

template <class B>
struct lazy;

/// Values per chunk of a lazy evaluation (each deferred operation's buffer stays in L1).
inline constexpr std::int64_t lazy_chunk = 512;

namespace lazy_detail {

template <class B, class = void>
struct defers : std::false_type
{
};
template <class B>
struct defers<B, std::void_t<decltype(B::host_contiguous)>> : std::bool_constant<B::host_contiguous>
{
};

/// A leaf that refers to a value the caller owns.
template <class X>
struct ref_leaf
{
    using value_type = X;
    static constexpr int rank = static_rank_v<X>;
    const X* value;
    const X& get() const { return *value; }
};

/// A leaf that owns a value computed along the way, shared by the expressions that read it
/// (allocated non-const, so that the last owner can move it out: `lazy<B>::value`).
template <class X>
struct shared_leaf
{
    using value_type = X;
    static constexpr int rank = static_rank_v<X>;
    std::shared_ptr<const X> value;
    const X& get() const { return *value; }
};

/// A leaf that holds its value (backends that do not defer: the primitive's result).
template <class X>
struct value_leaf
{
    using value_type = X;
    static constexpr int rank = static_rank_v<X>;
    X value;
    const X& get() const { return value; }
};

/// A deferred operation `Op` over the trees `Args` (held by value).
template <class Op, class... Args>
struct node
{
    using value_type = typename std::tuple_element_t<0, std::tuple<Args...>>::value_type;
    static constexpr int rank = Op::template rank<std::tuple_element_t<0, std::tuple<Args...>>::rank>;
    Op op;
    std::tuple<Args...> args;
};

template <class Tree>
struct is_node : std::false_type
{
};
template <class Op, class... Args>
struct is_node<node<Op, Args...>> : std::true_type
{
};

// The element-wise operations: `call<P>` applies primitive set P (the lanes backend when a
// chain is evaluated, B itself where B does not defer). An operation that the lanes backend
// cannot vectorise (its log and log1p are the library's scalar calls) is not `deferrable`: it
// evaluates its operand and calls B's own (vectorised) primitive at once.
#define VITA_LAZY_OP(name, is_deferrable)                                                              \
    struct op_##name                                                                                   \
    {                                                                                                  \
        static constexpr bool deferrable = is_deferrable;                                              \
        template <int R>                                                                               \
        static constexpr int rank = R;                                                                 \
        template <class P, class... X>                                                                 \
        VITA_INLINE auto call(const X&... x) const                                                     \
        {                                                                                              \
            return P::name(x...);                                                                      \
        }                                                                                              \
    };
VITA_LAZY_OP(neg, true)
VITA_LAZY_OP(exp, true)
VITA_LAZY_OP(log, false)
VITA_LAZY_OP(log1p, false)
VITA_LAZY_OP(abs, true)
VITA_LAZY_OP(sqrt, true)
VITA_LAZY_OP(square, true)
VITA_LAZY_OP(sigmoid, true)
VITA_LAZY_OP(log_sigmoid, false)
VITA_LAZY_OP(sign, true)
VITA_LAZY_OP(add, true)
VITA_LAZY_OP(sub, true)
VITA_LAZY_OP(mul, true)
VITA_LAZY_OP(div, true)
VITA_LAZY_OP(maximum, true)
VITA_LAZY_OP(minimum, true)
VITA_LAZY_OP(pow, false)
VITA_LAZY_OP(greater, true)
VITA_LAZY_OP(equal, true)
#undef VITA_LAZY_OP

/// Operations with a scalar on either side: `x ∘ s` (`scalar_right`: also pow, greater and
/// equal, whose parameter is that scalar) or `s ∘ x`.
template <class Op, bool scalar_right>
struct with_scalar
{
    static constexpr bool deferrable = Op::deferrable;
    double s;
    template <int R>
    static constexpr int rank = R;
    template <class P, class X>
    VITA_INLINE auto call(const X& x) const
    {
        if constexpr (scalar_right)
            return Op{}.template call<P>(x, s);
        else
            return Op{}.template call<P>(s, x);
    }
};

struct op_clamp
{
    static constexpr bool deferrable = true;
    double lo, hi;
    template <int R>
    static constexpr int rank = R;
    template <class P, class X>
    VITA_INLINE auto call(const X& x) const { return P::clamp(x, lo, hi); }
};

// The shape operations: output flat index → operand flat index, run by run.

/// Operand (outer, inner) repeated `count` times along a new middle axis: (outer, count, inner).
struct op_expand
{
    std::int64_t count, inner;
    template <int R>
    static constexpr int rank = R < 0 ? R : R + 1;
};

/// Slice `index` of an operand (outer, n, inner): (outer, inner).
struct op_select
{
    std::int64_t n, index, inner;
    template <int R>
    static constexpr int rank = R < 0 ? R : R - 1;
};

/// Operand (prefix) repeated over `trailing` values each: (prefix, trailing), of rank N.
template <int N>
struct op_expand_trailing
{
    std::int64_t trailing;
    template <int R>
    static constexpr int rank = N;
};

template <class Op>
struct is_expand_trailing : std::false_type
{
};
template <int N>
struct is_expand_trailing<op_expand_trailing<N>> : std::true_type
{
};

// --- evaluation of a tree over values [begin, begin + count), count <= lazy_chunk -------------
// `run` returns a pointer to the values: into a leaf's memory, or `out` where it wrote them.

template <class T, class Tree>
VITA_INLINE const T* run(const Tree& leaf, std::int64_t begin, std::int64_t, T*)
{
    return leaf.get().data() + begin;
}

/// Writes the values of `tree` for [begin, begin + count) into `out` (copying where `run` points
/// elsewhere).
template <class T, class Tree>
VITA_INLINE void run_into(const Tree& tree, std::int64_t begin, std::int64_t count, T* out)
{
    const T* v = run<T>(tree, begin, count, out);
    if (v != out)
        std::copy_n(v, count, out);
}

template <class T, class Op, class... Args>
VITA_INLINE const T* run(const node<Op, Args...>& n, std::int64_t begin, std::int64_t count, T* out)
{
    using V = lanes<T, 1>;
    using L = lanes_backend;
    if constexpr (std::is_same_v<Op, op_expand>) {
        const auto& x = std::get<0>(n.args);
        const std::int64_t inner = n.op.inner, count_ = n.op.count;
        for (std::int64_t done = 0; done < count;) {
            const std::int64_t j = begin + done, row = j / inner, i = j % inner;
            const std::int64_t len = std::min(count - done, inner - i);
            run_into(x, (row / count_) * inner + i, len, out + done);
            done += len;
        }
        return out;
    } else if constexpr (std::is_same_v<Op, op_select>) {
        const auto& x = std::get<0>(n.args);
        const std::int64_t inner = n.op.inner;
        const auto source = [&](std::int64_t j) { return ((j / inner) * n.op.n + n.op.index) * inner + j % inner; };
        if (begin % inner + count <= inner)  // one run: the operand's own values
            return run<T>(x, source(begin), count, out);
        for (std::int64_t done = 0; done < count;) {
            const std::int64_t j = begin + done, len = std::min(count - done, inner - j % inner);
            run_into(x, source(j), len, out + done);
            done += len;
        }
        return out;
    } else if constexpr (is_expand_trailing<Op>::value) {
        const auto& x = std::get<0>(n.args);
        const std::int64_t trailing = n.op.trailing;
        for (std::int64_t done = 0; done < count;) {
            const std::int64_t j = begin + done, len = std::min(count - done, trailing - j % trailing);
            T value;
            run_into(x, j / trailing, 1, &value);
            std::fill_n(out + done, len, value);
            done += len;
        }
        return out;
    } else if constexpr (sizeof...(Args) == 1) {
        const T* a = run<T>(std::get<0>(n.args), begin, count, out);
        for (std::int64_t j = 0; j < count; ++j)
            out[j] = n.op.template call<L>(V{{a[j]}}).v[0];
        return out;
    } else {
        static_assert(sizeof...(Args) == 2);
        alignas(64) T other[lazy_chunk];
        const T* a = run<T>(std::get<0>(n.args), begin, count, out);
        const T* b = run<T>(std::get<1>(n.args), begin, count, other);
        for (std::int64_t j = 0; j < count; ++j)
            out[j] = n.op.template call<L>(V{{a[j]}}, V{{b[j]}}).v[0];
        return out;
    }
}

/// Calls `consume(begin, values, count)` for the values of `tree` over [0, n) in chunks, inside
/// `vita::isa::run` (the consumer is compiled for the same instruction set).
template <class T, class Tree, class Consume>
void for_each_chunk(const Tree& tree, std::int64_t begin, std::int64_t n, Consume& consume)
{
    isa::run([&]() VITA_INLINE_LAMBDA {
        alignas(64) T buffer[lazy_chunk];
        for (std::int64_t i0 = 0; i0 < n; i0 += lazy_chunk) {
            const std::int64_t c = std::min(lazy_chunk, n - i0);
            consume(i0, run<T>(tree, begin + i0, c, buffer), c);
        }
    });
}

}  // namespace lazy_detail

/// A value of `lazy<B>`: a tree of leaves (values of `B`) and deferred operations, and its shape.
template <class B, class Tree>
struct lazy_value
{
    using backend = B;
    Tree tree;
    shape_t shape;
};

namespace lazy_detail {
template <class X>
struct is_lazy : std::false_type
{
};
template <class B, class Tree>
struct is_lazy<lazy_value<B, Tree>> : std::true_type
{
};
}  // namespace lazy_detail

/// The lazy adaptor of backend `B` (see the file comment): the contract of docs/backends.md over
/// `lazy_value<B, …>`. `vita::lazy(x)` makes a value from one of `B`, `vita::evaluate(v)` gives
/// the value of `B` back.
template <class B>
struct lazy
{
    /// vita's tests run the contract check on lazy values of every backend they serve.
    static constexpr bool verified_contract = true;
    /// True where element-wise chains are deferred (`B::host_contiguous`).
    static constexpr bool deferred = lazy_detail::defers<B>::value;

    template <class V>
    using scalar_type = typename B::template scalar_type<typename decltype(std::declval<V>().tree)::value_type>;

    // --- making, evaluating -------------------------------------------------------------------

    /// A lazy value that refers to `x` (where B defers and `x` is not contiguous host memory,
    /// such as an xtensor function: that holds `x` evaluated).
    template <class X>
    static auto wrap(const X& x)
    {
        if constexpr (deferred) {
            if constexpr (!B::template is_host_contiguous<X>)
                return own(B::eval(x));
            else
                return lazy_value<B, lazy_detail::ref_leaf<X>>{{&x}, B::shape(x)};
        } else {
            return lazy_value<B, lazy_detail::ref_leaf<X>>{{&x}, B::shape(x)};
        }
    }

    /// A lazy value that holds `x`, a value of `B` just computed.
    template <class X>
    static auto own(X&& x)
    {
        using V = std::decay_t<X>;
        shape_t s = B::shape(x);
        if constexpr (deferred)
            return lazy_value<B, lazy_detail::shared_leaf<V>>{{std::make_shared<V>(std::forward<X>(x))}, std::move(s)};
        else
            return lazy_value<B, lazy_detail::value_leaf<V>>{{std::forward<X>(x)}, std::move(s)};
    }

    /// The value of `B` that `v` stands for: its tree evaluated in one pass (where `B` defers),
    /// else the value itself (moved out of an expiring `v` that holds it).
    template <class V>
    static auto value(V&& v)
    {
        using Tree = std::decay_t<decltype(v.tree)>;
        if constexpr (deferred && lazy_detail::is_node<Tree>::value) {
            using T = scalar_type<std::decay_t<V>>;
            auto out = make_output<T, Tree::rank>(v.shape);
            T* dst = out.data();
            const std::int64_t n = numel(v.shape);
            isa::run([&]() VITA_INLINE_LAMBDA {
                for (std::int64_t i0 = 0; i0 < n; i0 += lazy_chunk)
                    lazy_detail::run_into(v.tree, i0, std::min(lazy_chunk, n - i0), dst + i0);
            });
            return out;
        } else if constexpr (std::is_rvalue_reference_v<V&&> && std::is_same_v<Tree, lazy_detail::value_leaf<typename Tree::value_type>>) {
            return std::move(v.tree.value);
        } else if constexpr (std::is_rvalue_reference_v<V&&> && std::is_same_v<Tree, lazy_detail::shared_leaf<typename Tree::value_type>>) {
            using X = typename Tree::value_type;
            if (v.tree.value.use_count() == 1)  // the last owner, expiring: moved out, not copied
                return std::move(const_cast<X&>(*v.tree.value));  // made non-const by `own`
            return X(*v.tree.value);
        } else {
            return typename Tree::value_type(v.tree.get());
        }
    }

    /// `v` with its tree evaluated once and kept, for a value that later steps read often.
    template <class Tree>
    static auto eval(const lazy_value<B, Tree>& v)
    {
        if constexpr (lazy_detail::is_node<Tree>::value)
            return own(value(v));
        else
            return v;
    }

    // --- introspection and conversion ---------------------------------------------------------

    template <class V> static shape_t shape(const V& v) { return v.shape; }
    template <class V> static double item(const V& v) { return B::item(leaf(v)); }
    template <class V> static bool all_finite(const V& v) { return B::all_finite(leaf(v)); }
    template <class T, class V> static std::vector<T> to_host(const V& v) { return B::template to_host<T>(leaf(v)); }
    template <class V, class T>
    static auto from_host(const std::vector<T>& values, const shape_t& s, const V& like)
    {
        return own(B::from_host(values, s, leaf(like)));
    }
    template <class V> static auto full_like(const V& v, double s) { return own(B::full_like(leaf(v), s)); }
    template <class V>
    static auto stop_gradient(const V& v)
    {
        if constexpr (deferred)
            return v;  // host values carry no gradient
        else
            return own(B::stop_gradient(leaf(v)));
    }

    // --- element-wise -------------------------------------------------------------------------

    template <class V> static auto neg(const V& x) { return apply(lazy_detail::op_neg{}, x); }
    template <class V> static auto exp(const V& x) { return apply(lazy_detail::op_exp{}, x); }
    template <class V> static auto log(const V& x) { return apply(lazy_detail::op_log{}, x); }
    template <class V> static auto log1p(const V& x) { return apply(lazy_detail::op_log1p{}, x); }
    template <class V> static auto abs(const V& x) { return apply(lazy_detail::op_abs{}, x); }
    template <class V> static auto sqrt(const V& x) { return apply(lazy_detail::op_sqrt{}, x); }
    template <class V> static auto square(const V& x) { return apply(lazy_detail::op_square{}, x); }
    template <class V> static auto sigmoid(const V& x) { return apply(lazy_detail::op_sigmoid{}, x); }
    template <class V> static auto log_sigmoid(const V& x) { return apply(lazy_detail::op_log_sigmoid{}, x); }
    template <class V> static auto sign(const V& x) { return apply(lazy_detail::op_sign{}, x); }
    template <class V> static auto pow(const V& x, double p) { return apply(lazy_detail::with_scalar<lazy_detail::op_pow, true>{p}, x); }
    template <class V> static auto clamp(const V& x, double lo, double hi) { return apply(lazy_detail::op_clamp{lo, hi}, x); }
    template <class V> static auto greater(const V& x, double s) { return apply(lazy_detail::with_scalar<lazy_detail::op_greater, true>{s}, x); }
    template <class V> static auto equal(const V& x, double s) { return apply(lazy_detail::with_scalar<lazy_detail::op_equal, true>{s}, x); }

#define VITA_LAZY_BINARY(name)                                                                                     \
    template <class A, class Bv, std::enable_if_t<!std::is_arithmetic_v<A> && !std::is_arithmetic_v<Bv>, int> = 0> \
    static auto name(const A& a, const Bv& b)                                                                      \
    {                                                                                                              \
        detail::check_operands(a.shape, b.shape, #name);                                                           \
        return apply(lazy_detail::op_##name{}, a, b);                                                              \
    }                                                                                                              \
    template <class V, std::enable_if_t<!std::is_arithmetic_v<V>, int> = 0>                                        \
    static auto name(const V& x, double s)                                                                         \
    {                                                                                                              \
        return apply(lazy_detail::with_scalar<lazy_detail::op_##name, true>{s}, x);                                \
    }                                                                                                              \
    template <class V, std::enable_if_t<!std::is_arithmetic_v<V>, int> = 0>                                        \
    static auto name(double s, const V& x)                                                                         \
    {                                                                                                              \
        return apply(lazy_detail::with_scalar<lazy_detail::op_##name, false>{s}, x);                               \
    }
    VITA_LAZY_BINARY(add)
    VITA_LAZY_BINARY(sub)
    VITA_LAZY_BINARY(mul)
    VITA_LAZY_BINARY(div)
    VITA_LAZY_BINARY(maximum)
    VITA_LAZY_BINARY(minimum)
#undef VITA_LAZY_BINARY

    /// a where mask is nonzero, else b: evaluates its operands (a select reads all three).
    template <class M, class A, class Bv>
    static auto where(const M& mask, const A& a, const Bv& b)
    {
        return own(B::where(leaf(mask), leaf(a), leaf(b)));
    }

    // --- reductions (where B defers: over the chunks of the operand, never stored) ------------

    template <class V> static auto sum(const V& x) { return reduce_all(x, reduction::sum, [](const auto& v) { return B::sum(v); }); }
    template <class V> static auto mean(const V& x) { return reduce_all(x, reduction::mean, [](const auto& v) { return B::mean(v); }); }
    template <class V>
    static auto max(const V& x)
    {
        detail::check_nonempty(numel(x.shape), "max");
        return reduce_all(x, reduction::max, [](const auto& v) { return B::max(v); });
    }
    template <class V>
    static auto min(const V& x)
    {
        detail::check_nonempty(numel(x.shape), "min");
        return reduce_all(x, reduction::min, [](const auto& v) { return B::min(v); });
    }
    template <class V> static auto sum(const V& x, int axis) { return reduce_along(x, axis, reduction::sum, [axis](const auto& v) { return B::sum(v, axis); }); }
    template <class V> static auto mean(const V& x, int axis) { return reduce_along(x, axis, reduction::mean, [axis](const auto& v) { return B::mean(v, axis); }); }
    template <class V> static auto max(const V& x, int axis) { return reduce_along(x, axis, reduction::max, [axis](const auto& v) { return B::max(v, axis); }); }
    template <class V> static auto min(const V& x, int axis) { return reduce_along(x, axis, reduction::min, [axis](const auto& v) { return B::min(v, axis); }); }

    // --- shape operations ---------------------------------------------------------------------

    template <class V> static auto one_hot_argmin(const V& x, int axis) { return own(B::one_hot_argmin(leaf(x), axis)); }

    template <class V>
    static auto stack(const std::vector<V>& parts, int axis)
    {
        std::vector<std::decay_t<decltype(leaf(parts.front()))>> values;
        values.reserve(parts.size());
        for (const auto& p : parts)
            values.push_back(leaf(p));
        return own(B::stack(values, axis));
    }

    template <class V, class Like>
    static auto expand(const V& x, int axis, const Like& like)
    {
        const int a = detail::check_expand(x.shape, axis, like.shape);
        if constexpr (deferred) {
            const detail::axis_split sp(like.shape, a);
            return make(lazy_detail::op_expand{sp.n, sp.inner}, like.shape, x.tree);
        } else {
            return own(B::expand(leaf(x), a, leaf(like)));
        }
    }

    template <class V, class Like>
    static auto expand_trailing(const V& x, const Like& like)
    {
        detail::check_trailing(x.shape, like.shape);
        if constexpr (deferred) {
            constexpr int N = decltype(like.tree)::rank;
            const std::int64_t trailing = numel(like.shape) / std::max<std::int64_t>(numel(x.shape), 1);
            return make(lazy_detail::op_expand_trailing<N>{trailing}, like.shape, x.tree);
        } else {
            return own(B::expand_trailing(leaf(x), leaf(like)));
        }
    }

    template <class V>
    static auto select(const V& x, int axis, std::int64_t index)
    {
        if constexpr (deferred) {
            const int a = detail::normalize_axis(axis, x.shape.size());
            const detail::axis_split sp(x.shape, a);
            if (index < 0 || index >= sp.n)
                throw shape_error("select: index " + std::to_string(index) + " is out of range for axis " +
                                  std::to_string(a) + " of shape " + to_string(x.shape));
            shape_t s = x.shape;
            s.erase(s.begin() + a);
            return make(lazy_detail::op_select{sp.n, index, sp.inner}, std::move(s), x.tree);
        } else {
            return own(B::select(leaf(x), axis, index));
        }
    }

private:
    enum class reduction { sum, mean, max, min };

    /// The value of `B` of a lazy value: the leaf's own where there is one (no copy).
    template <class Tree>
    static decltype(auto) leaf(const lazy_value<B, Tree>& v)
    {
        if constexpr (lazy_detail::is_node<Tree>::value)
            return value(v);
        else
            return v.tree.get();
    }

    /// An uninitialised value of B of shape `s` (rank N where B's ranks are static).
    template <class T, int N>
    static auto make_output(const shape_t& s)
    {
        return B::template empty<T, N>(s);
    }

    template <class Op, class... Trees>
    static auto make(Op op, shape_t s, const Trees&... trees)
    {
        using N = lazy_detail::node<Op, Trees...>;
        return lazy_value<B, N>{N{std::move(op), {trees...}}, std::move(s)};
    }

    template <class Op, class... V>
    static auto apply(Op op, const V&... x)
    {
        const shape_t& s = std::get<0>(std::forward_as_tuple(x...)).shape;
        if constexpr (deferred && Op::deferrable)
            return make(std::move(op), s, x.tree...);
        else
            return own(op.template call<B>(leaf(x)...));
    }

    /// A full reduction: over the chunks of `x`'s tree where B defers, else `eager(value)`.
    template <class V, class F>
    static auto reduce_all(const V& x, reduction r, F eager)
    {
        if constexpr (deferred) {
            using T = scalar_type<V>;
            const std::int64_t n = numel(x.shape);
            std::array<double, 8> acc{};  // eight lanes: a vectorisable double sum
            T extreme = T(0);
            auto consume = [&](std::int64_t i0, const T* v, std::int64_t c) VITA_INLINE_LAMBDA {
                if (r == reduction::sum || r == reduction::mean) {
                    std::int64_t j = 0;
                    for (; j + 8 <= c; j += 8)
                        for (int l = 0; l < 8; ++l)
                            acc[l] += static_cast<double>(v[j + l]);
                    for (; j < c; ++j)
                        acc[0] += static_cast<double>(v[j]);
                } else {
                    T e = i0 == 0 ? v[0] : extreme;
                    for (std::int64_t j = 0; j < c; ++j)
                        e = r == reduction::max ? std::max(e, v[j]) : std::min(e, v[j]);
                    extreme = e;
                }
            };
            lazy_detail::for_each_chunk<T>(x.tree, 0, n, consume);
            auto out = make_output<T, 0>({});
            if (r == reduction::sum || r == reduction::mean) {
                double total = 0;
                for (double a : acc)
                    total += a;
                out() = static_cast<T>(r == reduction::mean ? total / static_cast<double>(n) : total);
            } else {
                out() = extreme;
            }
            return own(std::move(out));
        } else {
            return own(eager(leaf(x)));
        }
    }

    /// A reduction along `axis`: for every (outer, inner chunk), the n operand chunks in turn.
    template <class V, class F>
    static auto reduce_along(const V& x, int axis, reduction r, F eager)
    {
        const int a = detail::check_reduction_axis(x.shape, axis, r == reduction::max || r == reduction::min);
        if constexpr (deferred) {
            using T = scalar_type<V>;
            constexpr int N = decltype(x.tree)::rank;  // −1: a run-time rank (checked above)
            static_assert(N != 0, "vita: cannot reduce a rank-0 tensor along an axis");
            const detail::axis_split sp(x.shape, a);
            shape_t s = x.shape;
            s.erase(s.begin() + a);
            auto out = make_output<T, (N < 0 ? N : N - 1)>(s);
            T* dst_all = out.data();
            const double scale = r == reduction::mean ? 1.0 / static_cast<double>(sp.n) : 1.0;
            isa::run([&]() VITA_INLINE_LAMBDA {
                alignas(64) T buffer[lazy_chunk];
                alignas(64) double acc[lazy_chunk];
                for (std::int64_t o = 0; o < sp.outer; ++o)
                    for (std::int64_t i0 = 0; i0 < sp.inner; i0 += lazy_chunk) {
                        const std::int64_t c = std::min(lazy_chunk, sp.inner - i0);
                        T* dst = dst_all + o * sp.inner + i0;
                        const auto at = [&](std::int64_t k) { return (o * sp.n + k) * sp.inner + i0; };
                        if (r == reduction::sum || r == reduction::mean) {
                            std::fill_n(acc, c, 0.0);
                            for (std::int64_t k = 0; k < sp.n; ++k) {
                                const T* v = lazy_detail::run<T>(x.tree, at(k), c, buffer);
                                for (std::int64_t j = 0; j < c; ++j)
                                    acc[j] += static_cast<double>(v[j]);
                            }
                            for (std::int64_t j = 0; j < c; ++j)
                                dst[j] = static_cast<T>(acc[j] * scale);
                        } else {
                            lazy_detail::run_into(x.tree, at(0), c, dst);
                            for (std::int64_t k = 1; k < sp.n; ++k) {
                                const T* v = lazy_detail::run<T>(x.tree, at(k), c, buffer);
                                for (std::int64_t j = 0; j < c; ++j)
                                    dst[j] = r == reduction::max ? std::max(dst[j], v[j]) : std::min(dst[j], v[j]);
                            }
                        }
                    }
            });
            return own(std::move(out));
        } else {
            return own(eager(leaf(x)));
        }
    }
};

}  // namespace vita::backend

namespace vita {

template <class B, class Tree>
struct backend_for<backend::lazy_value<B, Tree>>
{
    using type = backend::lazy<B>;
};

template <class B, class Tree>
struct static_rank<backend::lazy_value<B, Tree>> : std::integral_constant<int, Tree::rank>
{
};

/// True for the values of a lazy backend.
template <class X>
inline constexpr bool is_lazy_v = backend::lazy_detail::is_lazy<std::remove_cv_t<std::remove_reference_t<X>>>::value;

/// `x` as a lazy value that refers to it (a lazy `x` is returned as it is).
template <class X>
auto lazy(const X& x)
{
    if constexpr (is_lazy_v<X>)
        return x;
    else
        return backend::lazy<backend_for_t<X>>::wrap(x);
}

/// `x` as a lazy value where its backend defers element-wise chains (Eigen, xtensor containers),
/// else `x` itself (a reference): what a generic algorithm that hands values to user-defined
/// policies wraps its inputs with, so that a policy written for LibTorch (or any backend that does
/// not defer) keeps receiving that backend's own values.
template <class X>
decltype(auto) lazy_where_deferred(const X& x)
{
    if constexpr (is_lazy_v<X>)
        return X(x);
    else if constexpr (backend::lazy<backend_for_t<X>>::deferred)
        return backend::lazy<backend_for_t<X>>::wrap(x);
    else
        return (x);
}

/// The value of the underlying backend (a value that is not lazy is returned as it is).
template <class X>
auto evaluate(X&& x)
{
    using V = std::remove_cv_t<std::remove_reference_t<X>>;
    if constexpr (is_lazy_v<V>)
        return backend::lazy<typename V::backend>::value(std::forward<X>(x));
    else
        return V(std::forward<X>(x));
}

/// `r` in the kind of the input `X`: evaluated when `X` is a plain backend value, lazy when `X` is
/// lazy. What a function written with the façade returns, so that its callers get what they gave.
template <class X, class R>
auto like_input(R&& r)
{
    if constexpr (is_lazy_v<X>)
        return std::forward<R>(r);
    else
        return evaluate(std::forward<R>(r));
}

}  // namespace vita

namespace vita::backend {

// --- the façade: operators and functions on lazy values (found by argument-dependent lookup) ---
// Taken by value (a copy shares the tree): a by-value parameter of a lazy value outranks the
// forwarding-reference overloads of other libraries that ADL also finds (xtensor's xt::square
// and friends would otherwise take a temporary lazy value as a scalar).

#define VITA_LAZY_OPERATOR(op, name)                                                        \
    template <class B, class T1, class T2>                                                  \
    auto operator op(lazy_value<B, T1> a, lazy_value<B, T2> b)                \
    {                                                                                       \
        return lazy<B>::name(a, b);                                                         \
    }                                                                                       \
    template <class B, class T1>                                                            \
    auto operator op(lazy_value<B, T1> a, double s)                                  \
    {                                                                                       \
        return lazy<B>::name(a, s);                                                         \
    }                                                                                       \
    template <class B, class T1>                                                            \
    auto operator op(double s, lazy_value<B, T1> a)                                  \
    {                                                                                       \
        return lazy<B>::name(s, a);                                                         \
    }
VITA_LAZY_OPERATOR(+, add)
VITA_LAZY_OPERATOR(-, sub)
VITA_LAZY_OPERATOR(*, mul)
VITA_LAZY_OPERATOR(/, div)
#undef VITA_LAZY_OPERATOR

template <class B, class T1>
auto operator-(lazy_value<B, T1> a)
{
    return lazy<B>::neg(a);
}

#define VITA_LAZY_FUNCTION(name)                  \
    template <class B, class T1>                  \
    auto name(lazy_value<B, T1> a)         \
    {                                             \
        return lazy<B>::name(a);                  \
    }
VITA_LAZY_FUNCTION(exp)
VITA_LAZY_FUNCTION(log)
VITA_LAZY_FUNCTION(log1p)
VITA_LAZY_FUNCTION(abs)
VITA_LAZY_FUNCTION(sqrt)
VITA_LAZY_FUNCTION(square)
VITA_LAZY_FUNCTION(sigmoid)
VITA_LAZY_FUNCTION(log_sigmoid)
VITA_LAZY_FUNCTION(sign)
VITA_LAZY_FUNCTION(sum)
VITA_LAZY_FUNCTION(mean)
VITA_LAZY_FUNCTION(max)
VITA_LAZY_FUNCTION(min)
#undef VITA_LAZY_FUNCTION

template <class B, class T1>
auto pow(lazy_value<B, T1> a, double p)
{
    return lazy<B>::pow(a, p);
}

}  // namespace vita::backend
