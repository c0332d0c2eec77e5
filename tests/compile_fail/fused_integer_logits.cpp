// expect: vita: fused post-processing needs float or double logits
// The fused host pass computes in the logits' own element type, which must be floating point.
#include <vector>

#include <vita/pipeline/postprocess.hpp>

int main()
{
    const std::vector<int> semantic(3 * 4), geometric(2 * 4);
    const auto out = vita::pipeline::postprocess<>{}.fused(semantic.data(), geometric.data(), {3, 2, 2});
    return static_cast<int>(out.traversability.size());
}
