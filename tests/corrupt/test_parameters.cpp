// The published severity tables (imagecorruptions/corruptions.py, Hendrycks & Dietterich 2019),
// written here from the reference, and the names and per-file seeds.
#ifdef VITA_WITH_OPENCV
#include <catch2/catch.hpp>

#include <set>
#include <string>

#include <vita/core/random.hpp>
#include <vita/corrupt/corruption.hpp>
#include <vita/corrupt/detail/random.hpp>

using namespace vita::corrupt;

TEST_CASE("The severity tables hold the published parameters", "[corrupt][parameters]")
{
    // gaussian_noise: c = [.08, .12, 0.18, 0.26, 0.38]
    CHECK(at_severity<gaussian_noise>(3).sigma == 0.18);
    CHECK(at_severity<gaussian_noise>(5).sigma == 0.38);
    // shot_noise: c = [60, 25, 12, 5, 3]
    CHECK(at_severity<shot_noise>(1).photons == 60);
    CHECK(at_severity<shot_noise>(5).photons == 3);
    // impulse_noise: c = [.03, .06, .09, 0.17, 0.27]
    CHECK(at_severity<impulse_noise>(4).amount == 0.17);
    // defocus_blur: (10, 0.5) at 5, (3, 0.1) at 1
    CHECK(at_severity<defocus_blur>(5).radius == 10);
    CHECK(at_severity<defocus_blur>(1).alias_blur == 0.1);
    // glass_blur: (1.1, 3, 2) at 4
    CHECK(at_severity<glass_blur>(4).sigma == 1.1);
    CHECK(at_severity<glass_blur>(4).max_delta == 3);
    CHECK(at_severity<glass_blur>(4).iterations == 2);
    // motion_blur: (20, 15) at 5
    CHECK(at_severity<motion_blur>(5).radius == 20);
    CHECK(at_severity<motion_blur>(5).sigma == 15);
    // zoom_blur: np.arange(1, 1.11, 0.01) … np.arange(1, 1.31, 0.03): 12, 16, 11, 13, 11 zooms
    const int layers[] = {12, 16, 11, 13, 11};
    const double steps[] = {0.01, 0.01, 0.02, 0.02, 0.03};
    for (int s = 1; s <= 5; ++s) {
        CHECK(at_severity<zoom_blur>(s).layers == layers[s - 1]);
        CHECK(at_severity<zoom_blur>(s).step == steps[s - 1]);
    }
    // snow: (0.55, 0.3, 4, 0.9, 12, 8, 0.7) at 3
    const snow s3 = at_severity<snow>(3);
    CHECK(s3.mean == 0.55);
    CHECK(s3.stddev == 0.3);
    CHECK(s3.zoom == 4);
    CHECK(s3.threshold == 0.9);
    CHECK(s3.blur_radius == 12);
    CHECK(s3.blur_sigma == 8);
    CHECK(s3.blend == 0.7);
    // frost: (0.8, 0.6) at 2
    CHECK(at_severity<frost>(2).image_weight == 0.8);
    CHECK(at_severity<frost>(2).frost_weight == 0.6);
    // fog: (3., 1.4) at 5
    CHECK(at_severity<fog>(5).thickness == 3.0);
    CHECK(at_severity<fog>(5).decay == 1.4);
    // brightness: c = [.1, .2, .3, .4, .5]
    CHECK(at_severity<brightness>(3).shift == 0.3);
    // contrast: c = [0.4, .3, .2, .1, .05]
    CHECK(at_severity<contrast>(5).factor == 0.05);
    // elastic_transform: alpha = 250 * [0.05, 0.065, 0.085, 0.1, 0.12]
    CHECK(at_severity<elastic_transform>(1).alpha == Approx(12.5));
    CHECK(at_severity<elastic_transform>(5).alpha == Approx(30.0));
    // pixelate: c = [0.6, 0.5, 0.4, 0.3, 0.25]
    CHECK(at_severity<pixelate>(5).factor == 0.25);
    // jpeg_compression: c = [25, 18, 15, 10, 7]
    const int quality[] = {25, 18, 15, 10, 7};
    for (int s = 1; s <= 5; ++s)
        CHECK(at_severity<jpeg_compression>(s).quality == quality[s - 1]);
}

TEST_CASE("The 15 names are ImageNet-C's and map back to their corruptions", "[corrupt][parameters]")
{
    std::set<std::string> names;
    for (const corruption c : all_corruptions) {
        names.insert(name(c));
        CHECK(corruption_from_name(name(c)) == c);
    }
    CHECK(names == std::set<std::string>{"gaussian_noise", "shot_noise", "impulse_noise", "defocus_blur", "glass_blur",
                                         "motion_blur", "zoom_blur", "snow", "frost", "fog", "brightness", "contrast",
                                         "elastic_transform", "pixelate", "jpeg_compression"});
    CHECK(std::string(name(corruption::gaussian_noise)) == "gaussian_noise");
    CHECK(std::string(name(corruption::jpeg_compression)) == "jpeg_compression");
}

TEST_CASE("Each file, corruption and severity gets its own seed from the user seed", "[corrupt][parameters]")
{
    // FNV-1a 64 of "" and "a" (the published test vectors)
    CHECK(vita::corrupt::detail::fnv1a("") == 0xcbf29ce484222325ull);
    CHECK(vita::corrupt::detail::fnv1a("a") == 0xaf63dc4c8601ec8cull);
    const auto base = corruption_seed(0, "seq/000001.png", corruption::fog, 3);
    CHECK(base == corruption_seed(0, "seq/000001.png", corruption::fog, 3));
    CHECK(base != corruption_seed(1, "seq/000001.png", corruption::fog, 3));
    CHECK(base != corruption_seed(0, "seq/000002.png", corruption::fog, 3));
    CHECK(base != corruption_seed(0, "seq/000001.png", corruption::snow, 3));
    CHECK(base != corruption_seed(0, "seq/000001.png", corruption::fog, 4));
    CHECK(base == vita::hash(0, vita::corrupt::detail::fnv1a("seq/000001.png"), 9, 3));  // the documented formula
}

TEST_CASE("A corruption's random streams give the pinned values (a change here changes every corrupted byte)", "[corrupt][parameters]")
{
    using namespace vita::corrupt::detail;
    const auto key = stream_key(1, 2);
    CHECK(key == 0x12357961b81f4425ull);
    CHECK(bits_at(key, 3) == 0x21695cf16805ec36ull);
    CHECK(uniform_at(key, 4) == 0x1.47ff4bb5c2f2cp-3);
}

#endif  // VITA_WITH_OPENCV
