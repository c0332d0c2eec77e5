#pragma once
// `throws_exactly<E>(f)`: whether `f()` throws an exception whose dynamic type is E itself, not a
// base of it nor a type derived from it. The error tests check with it that each site throws the
// type of its cause (vita/core/error.hpp), and with CHECK_THROWS_AS that the base still catches it.
#include <typeinfo>

namespace vita::test {

template <class E, class F>
bool throws_exactly(F&& f)
{
    try {
        f();
    } catch (const E& e) {
        return typeid(e) == typeid(E);
    } catch (...) {
        return false;
    }
    return false;
}

}  // namespace vita::test
