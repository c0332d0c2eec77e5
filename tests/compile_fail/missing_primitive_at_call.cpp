// expect: vita: the backend has no primitive 'expand' for this value type \(see docs/backends\.md#expand\)
// A backend that lacks a primitive is rejected where the user calls an algorithm with its values,
// in a sentence naming the primitive, not deep inside the algorithm: deduction checks the contract.
#include <vector>

#include <vita/loss/bce.hpp>

#include "../backend/vector_backend.hpp"

struct no_expand_tensor;

// The test suite's vector backend for a value type of its own, without `expand` (declaring it
// hides the base's overloads); `stack` is declared for the new type, the rest is inherited.
struct no_expand_backend : vita::test::vector_backend
{
    template <class... A>
    static void expand(A&&...) = delete;
    static vita::test::vec_tensor<float> stack(const std::vector<no_expand_tensor>& parts, int axis);
};

struct no_expand_tensor : vita::test::vec_tensor<float>
{
};

template <>
struct vita::backend_for<no_expand_tensor>
{
    using type = no_expand_backend;
};

int main()
{
    no_expand_tensor logits, target;
    logits.shape = {1, 2, 2};
    logits.data = std::vector<float>(4, 0.0f);
    target = logits;
    return static_cast<int>(vita::loss::bce{}.per_image(logits, target).data.size());
}
