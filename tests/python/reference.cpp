// The C++ side of tests/python/test_reference.py (target vita_python_reference, python/CMakeLists.txt): the same losses, strategies and post-processing
// as the Python module, called from C++ on the torch backend, on inputs the test writes as .npy.
//
//   vita_python_reference IN OUT
// reads IN/logits.npy (B, K, H, W) float64, IN/target.npy (B, H, W) float64, IN/semantic.npy
// (B, 3, H, W) float32 and IN/geometric.npy (B, 2, H, W) float32, and writes to OUT, as float64:
// pdt_per_image, pdt_grad (the analytic d per_image / d logits), pdt_autograd (d Σ per_image /
// d logits), <strategy>_value and <strategy>_grad (the strategy over PDT, analytic) for
// independent, wta, relaxed_wta and amcl, and fused_T / generic_T (the traversability of the
// paper's post-processing on each path, float32).
#include <cstdio>
#include <string>
#include <vector>

#include <vita/backend/torch.hpp>
#include <vita/io/npy.hpp>
#include <vita/loss/pdt.hpp>
#include <vita/pipeline/postprocess.hpp>
#include <vita/strategy/amcl.hpp>
#include <vita/strategy/independent.hpp>
#include <vita/strategy/relaxed_wta.hpp>
#include <vita/strategy/wta.hpp>

namespace {

template <class T>
torch::Tensor read(const std::string& path)
{
    auto a = vita::io::read_npy<T>(path);
    std::vector<std::int64_t> shape(a.shape.begin(), a.shape.end());
    return vita::backend::torch::view(a.values.data(), shape).clone();
}

void write(const std::string& path, const torch::Tensor& x)
{
    const auto c = x.detach().contiguous();
    const vita::shape_t shape(c.sizes().begin(), c.sizes().end());
    if (c.scalar_type() == torch::kFloat)
        vita::io::write_npy(path, c.data_ptr<float>(), shape);
    else
        vita::io::write_npy(path, c.to(torch::kDouble).data_ptr<double>(), shape);
}

template <class Strategy>
void strategy_files(const std::string& out, const std::string& name, const Strategy& s, const vita::loss::pdt& pdt,
                    const torch::Tensor& logits, const torch::Tensor& target)
{
    const auto r = s.value_and_grad(pdt, logits, target);
    write(out + "/" + name + "_value.npy", r.value.reshape({1}));
    write(out + "/" + name + "_grad.npy", r.grad);
}

}  // namespace

int main(int argc, char** argv)
{
    if (argc != 3) {
        std::fprintf(stderr, "usage: vita_python_reference IN OUT\n");
        return 2;
    }
    const std::string in = argv[1], out = argv[2];
    const auto logits = read<double>(in + "/logits.npy");
    const auto target = read<double>(in + "/target.npy");
    const vita::loss::pdt pdt;
    write(out + "/pdt_per_image.npy", pdt.per_image(logits, target));
    write(out + "/pdt_grad.npy", pdt.value_and_grad(logits, target).grad);
    const auto x = logits.clone().set_requires_grad(true);
    pdt.per_image(x, target).sum().backward();
    write(out + "/pdt_autograd.npy", x.grad());
    strategy_files(out, "independent", vita::strategy::independent{}, pdt, logits, target);
    strategy_files(out, "wta", vita::strategy::wta{}, pdt, logits, target);
    strategy_files(out, "relaxed_wta", vita::strategy::relaxed_wta{}, pdt, logits, target);
    strategy_files(out, "amcl", vita::strategy::amcl{}, pdt, logits, target);

    const auto semantic = read<float>(in + "/semantic.npy");
    const auto geometric = read<float>(in + "/geometric.npy");
    const vita::pipeline::postprocess<> post;
    const vita::shape_t shape(semantic.sizes().begin(), semantic.sizes().end());
    auto fused = post.fused(semantic.data_ptr<float>(), geometric.data_ptr<float>(), shape);
    vita::shape_t maps = shape;
    maps.erase(maps.begin() + 1);
    vita::io::write_npy(out + "/fused_T.npy", fused.traversability.data(), maps);
    write(out + "/generic_T.npy", post(semantic, geometric).traversability);
    return 0;
}
