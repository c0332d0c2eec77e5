// The one Catch2 main of every vita test program: prints the library versions and the seed.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <xtensor/xtensor_config.hpp>

#include <vita/version.hpp>

#include "support/random.hpp"

#ifdef VITA_WITH_TORCH
#include <torch/version.h>
#endif

int main(int argc, char* argv[])
{
    Catch::Session session;
    if (const int rc = session.applyCommandLine(argc, argv); rc != 0)
        return rc;
    std::printf("vita %s | Eigen %d.%d.%d | xtensor %d.%d.%d", vita::version_string, EIGEN_WORLD_VERSION,
                EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION, XTENSOR_VERSION_MAJOR, XTENSOR_VERSION_MINOR,
                XTENSOR_VERSION_PATCH);
#ifdef VITA_WITH_TORCH
    std::printf(" | LibTorch %s", TORCH_VERSION);
#endif
    std::printf(" | seed %u\n", vita::test::seed());
    return session.run();
}
