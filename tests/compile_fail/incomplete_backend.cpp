// expect: vita: the backend has no primitive 'sigmoid' for this value type \(see docs/backends\.md#sigmoid\)
// A backend that forgets one primitive is rejected with a sentence naming it and its doc anchor.
#include <vita/backend/contract.hpp>
#include <vita/backend/scalar.hpp>

// Everything of the scalar backend except sigmoid.
struct no_sigmoid_backend : vita::backend::scalar
{
    template <class T>
    static void sigmoid(T) = delete;
};

static_assert(vita::backend::check_elementwise_backend<no_sigmoid_backend, float>());

int main() { return 0; }
