// The backend-generic entry of the pseudo-labels gives the host core's results exactly, for every
// backend, and returns values of the input's backend.
#include <catch2/catch.hpp>

#include <vector>

#include <vita/backend/eigen.hpp>
#include <vita/backend/xtensor.hpp>
#ifdef VITA_WITH_TORCH
#include <vita/backend/torch.hpp>
#endif
#include <vita/geometry/pseudo_labels.hpp>

#include "scene.hpp"

using namespace vita::geometry;
using vita::test::surface;

namespace {

struct reference
{
    vita::test::rendering scene;
    std::vector<float> depth, mask;
    pseudo_labels_result<image<float>> host;
};

/// A box-and-ramp scene with holes, as float depth and a float 0/1 mask, and the host result.
const reference& scene_and_reference()
{
    static const reference r = [] {
        vita::test::scene s;
        s.has_ramp = true;
        s.boxes.push_back({});
        reference out{vita::test::render(s), {}, {}, {}};
        out.scene.depth(70, 40) = 0;
        out.depth = vita::test::as_kind<float>(out.scene.depth, false).values;
        const auto m = out.scene.mask(surface::ground);
        out.mask.assign(m.values.begin(), m.values.end());
        const image_view<const float> depth{out.depth.data(), s.cam.rows, s.cam.cols};
        out.host = paper_pseudo_labeler{depth_kind::depth}(depth, m.view());
        return out;
    }();
    return r;
}

template <class Values>
void check_same(const Values& got, const std::vector<float>& expected)
{
    REQUIRE(got.size() == expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i)
        REQUIRE(static_cast<float>(got[i]) == expected[i]);
}

}  // namespace

TEST_CASE("Eigen tensors and maps give the host result", "[geometry][pseudo_labels][backend]")
{
    const auto& ref = scene_and_reference();
    const auto rows = ref.scene.depth.rows, cols = ref.scene.depth.cols;
    using tensor = Eigen::Tensor<float, 2, Eigen::RowMajor>;
    std::vector<float> buffer = ref.depth;
    const Eigen::TensorMap<tensor> depth(buffer.data(), rows, cols);  // a map over the caller's memory
    tensor mask(rows, cols);
    std::copy(ref.mask.begin(), ref.mask.end(), mask.data());
    const auto labels = pseudo_labels(depth, mask, paper_pseudo_labeler{depth_kind::depth});
    static_assert(std::is_same_v<std::decay_t<decltype(labels.slope)>, tensor>);
    check_same(std::vector<float>(labels.slope.data(), labels.slope.data() + labels.slope.size()), ref.host.slope.values);
    check_same(std::vector<float>(labels.elevation.data(), labels.elevation.data() + labels.elevation.size()),
               ref.host.elevation.values);
    check_same(std::vector<float>(labels.valid.data(), labels.valid.data() + labels.valid.size()), ref.host.valid.values);
    CHECK(labels.valid_pixels == ref.host.valid_pixels);
}

TEST_CASE("xtensor arrays give the host result", "[geometry][pseudo_labels][backend]")
{
    const auto& ref = scene_and_reference();
    const std::vector<std::size_t> shape{static_cast<std::size_t>(ref.scene.depth.rows),
                                         static_cast<std::size_t>(ref.scene.depth.cols)};
    const xt::xarray<float> depth = xt::adapt(ref.depth, shape);
    const xt::xarray<float> mask = xt::adapt(ref.mask, shape);
    const auto labels = paper_pseudo_labeler{depth_kind::depth}(depth, mask);
    check_same(std::vector<float>(labels.slope.begin(), labels.slope.end()), ref.host.slope.values);
    check_same(std::vector<float>(labels.elevation.begin(), labels.elevation.end()), ref.host.elevation.values);
    check_same(std::vector<float>(labels.valid.begin(), labels.valid.end()), ref.host.valid.values);
}

#ifdef VITA_WITH_TORCH
TEST_CASE("torch tensors give the host result in their own dtype", "[geometry][pseudo_labels][backend][torch]")
{
    const auto& ref = scene_and_reference();
    const auto rows = ref.scene.depth.rows, cols = ref.scene.depth.cols;
    const auto depth = torch::from_blob(const_cast<float*>(ref.depth.data()), {rows, cols}, torch::kFloat32);
    const auto mask = torch::from_blob(const_cast<float*>(ref.mask.data()), {rows, cols}, torch::kFloat32).to(torch::kBool);
    const auto labels = paper_pseudo_labeler{depth_kind::depth}(depth, mask);
    CHECK(labels.slope.dtype() == torch::kFloat32);
    // torch values are computed in double (the dtype is known only at run time) and cast back
    const auto expected = torch::from_blob(const_cast<float*>(ref.host.slope.values.data()), {rows, cols}, torch::kFloat32);
    CHECK(torch::allclose(labels.slope, expected, 1e-5, 1e-6));
    const auto valid = torch::from_blob(const_cast<float*>(ref.host.valid.values.data()), {rows, cols}, torch::kFloat32);
    CHECK(torch::equal(labels.valid, valid));
}
#endif

TEST_CASE("the backend entry checks the rank and the mask's shape", "[geometry][pseudo_labels][backend][errors]")
{
    Eigen::Tensor<double, 3, Eigen::RowMajor> volume(2, 4, 5);
    volume.setConstant(1.0);
    Eigen::Tensor<double, 2, Eigen::RowMajor> depth(4, 5), mask(4, 6);
    depth.setConstant(1.0);
    mask.setConstant(1.0);
    CHECK_THROWS_MATCHES(paper_pseudo_labeler{}(volume, depth), vita::shape_error,
                         Catch::Matchers::Message("vita: argument 'depth' has shape (2, 4, 5) but expected (H, W)"));
    CHECK_THROWS_MATCHES(paper_pseudo_labeler{}(depth, mask), vita::shape_error,
                         Catch::Matchers::Message("vita: argument 'traversable' has shape (4, 6) but expected (4, 5) "
                                                  "(the shape of 'depth')"));
}
