// The simulated depth teacher: affine in the true inverse depth, then blurred, noisy and holed.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include <vita/core/error.hpp>
#include <vita/synth/teacher.hpp>

using namespace vita::synth;

namespace {

const frame& test_frame()
{
    static const frame f = [] {
        scene_options o;
        o.width = o.height = 128;
        return render(generate_scene(8, o));
    }();
    return f;
}

struct fit
{
    double scale, shift, residual_rms;
};

/// Least squares d ≈ a · x + b over the pixels where d is finite.
fit least_squares(const std::vector<float>& x, const std::vector<float>& d)
{
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < x.size(); ++i)
        if (std::isfinite(d[i])) {
            n += 1;
            sx += x[i];
            sy += d[i];
            sxx += double(x[i]) * x[i];
            sxy += double(x[i]) * d[i];
        }
    const double a = (n * sxy - sx * sy) / (n * sxx - sx * sx), b = (sy - a * sx) / n;
    double r2 = 0;
    for (std::size_t i = 0; i < x.size(); ++i)
        if (std::isfinite(d[i]))
            r2 += (d[i] - a * x[i] - b) * (d[i] - a * x[i] - b);
    return {a, b, std::sqrt(r2 / n)};
}

}  // namespace

TEST_CASE("Before distortion, noise and blur the teacher is an affine function of the true inverse depth", "[synth][teacher]")
{
    const frame& f = test_frame();
    teacher_options o;
    o.distortion = 0.0;
    o.noise = 0.0;
    o.blur_sigma = 0.0;
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        const auto t = simulate_teacher(f, o, seed);
        const fit ls = least_squares(f.inverse_depth, t.inverse_depth);
        CHECK(ls.scale == Approx(t.scale).epsilon(1e-5));
        CHECK(ls.shift == Approx(t.shift).margin(1e-5));
        CHECK(ls.residual_rms < 1e-6);
        CHECK(t.scale >= o.scale_min);
        CHECK(t.scale < o.scale_max);
    }
}

TEST_CASE("The teacher's noise has the requested level; distortion and blur keep the affine trend", "[synth][teacher]")
{
    const frame& f = test_frame();
    float max_inverse = 0;
    for (float v : f.inverse_depth)
        max_inverse = std::max(max_inverse, v);
    teacher_options o;
    o.distortion = 0.0;
    o.blur_sigma = 0.0;
    o.noise = 0.02;
    const auto noisy = simulate_teacher(f, o, 3);
    const fit ls = least_squares(f.inverse_depth, noisy.inverse_depth);
    CHECK(ls.residual_rms == Approx(0.02 * noisy.scale * max_inverse).epsilon(0.1));
    o.noise = 0.0;
    o.distortion = 0.05;
    const auto distorted = simulate_teacher(f, o, 3);
    const fit warped = least_squares(f.inverse_depth, distorted.inverse_depth);
    CHECK(warped.residual_rms > 1e-4);
    CHECK(warped.scale == Approx(distorted.scale).epsilon(0.1));
    o.distortion = 0.0;
    o.blur_sigma = 1.0;
    const auto blurred = simulate_teacher(f, o, 3);
    CHECK(least_squares(f.inverse_depth, blurred.inverse_depth).scale == Approx(blurred.scale).epsilon(0.05));
    teacher_options sharp = o;
    sharp.blur_sigma = 0.0;
    const auto unblurred = simulate_teacher(f, sharp, 3);
    CHECK(unblurred.scale == blurred.scale);
    CHECK(blurred.inverse_depth != unblurred.inverse_depth);
}

TEST_CASE("The teacher drops the requested fraction of pixels and is deterministic", "[synth][teacher]")
{
    const frame& f = test_frame();
    teacher_options o;
    o.missing_fraction = 0.1;
    const auto t = simulate_teacher(f, o, 4);
    std::size_t missing = 0;
    for (float v : t.inverse_depth)
        missing += std::isnan(v);
    CHECK(double(missing) / t.inverse_depth.size() == Approx(0.1).margin(0.005));
    const auto again = simulate_teacher(f, o, 4);
    CHECK(std::equal(t.inverse_depth.begin(), t.inverse_depth.end(), again.inverse_depth.begin(),
                     [](float a, float b) { return (std::isnan(a) && std::isnan(b)) || a == b; }));
    o.missing_fraction = 1.0;
    CHECK_THROWS_WITH(simulate_teacher(f, o, 4), Catch::Contains("teacher.missing_fraction"));
    o = {};
    o.scale_min = 0.0;
    CHECK_THROWS_AS(simulate_teacher(f, o, 4), vita::argument_error);
}
