// expect: vita: no backend handles this argument type
#include <vector>

#include <vita/backend/backend.hpp>

int main()
{
    using B = vita::backend_for_t<std::vector<float>>;  // std::vector is no backend
    return sizeof(B*) > 0 ? 0 : 1;
}
