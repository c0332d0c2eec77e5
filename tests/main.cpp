// The one Catch2 main of every vita test program: prints the library versions and the seed, and at
// the end which instruction-set copies ran and which this CPU could not run (support/isa.hpp); a
// filtered run that selects no test case fails.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <xtensor/xtensor_config.hpp>

#include <vita/version.hpp>

#include "support/isa.hpp"
#include "support/random.hpp"

#ifdef VITA_WITH_TORCH
#include <torch/version.h>
#endif

namespace {

int test_cases = 0, skipped_test_cases = 0;

// Counts the test cases that called vita::test::skip_test_case.
struct skip_listener : Catch::TestEventListenerBase
{
    using TestEventListenerBase::TestEventListenerBase;
    void testCaseStarting(Catch::TestCaseInfo const&) override { vita::test::isa_record().case_skipped = false; }
    void testCaseEnded(Catch::TestCaseStats const&) override
    {
        ++test_cases;
        skipped_test_cases += vita::test::isa_record().case_skipped;
    }
};

}  // namespace

CATCH_REGISTER_LISTENER(skip_listener)

int main(int argc, char* argv[])
{
    Catch::Session session;
    if (const int rc = session.applyCommandLine(argc, argv); rc != 0)
        return rc;
    // The banner would be read as a test name by catch_discover_tests, which parses the listing.
    const auto& config = session.configData();
    const bool listing = config.listTests || config.listTestNamesOnly || config.listTags || config.listReporters;
    if (!listing) {
        std::printf("vita %s | Eigen %d.%d.%d | xtensor %d.%d.%d", vita::version_string, EIGEN_WORLD_VERSION,
                    EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION, XTENSOR_VERSION_MAJOR, XTENSOR_VERSION_MINOR,
                    XTENSOR_VERSION_PATCH);
#ifdef VITA_WITH_TORCH
        std::printf(" | LibTorch %s", TORCH_VERSION);
#endif
        std::printf(" | seed %u\n", vita::test::seed());
    }
    const int rc = session.run();
    // CTest runs one test file per process (-# "[#<file>]", tests/CMakeLists.txt): a filter that
    // selects nothing is a registration mistake, not a pass.
    if (rc == 0 && !listing && test_cases == 0 && !config.testsOrTags.empty()) {
        std::fprintf(stderr, "no test case matched the filter\n");
        return 2;
    }
    const auto& tally = vita::test::isa_record();
    for (const auto& [what, levels] : tally.ran)
        std::printf("instruction-set copies run for %s: %s\n", what.c_str(), vita::test::isa_list(levels).c_str());
    for (const auto& [what, levels] : tally.skipped)
        std::printf("instruction-set copies SKIPPED for %s (this CPU runs up to %s): %s\n", what.c_str(),
                    vita::isa::to_string(vita::isa::supported()), vita::test::isa_list(levels).c_str());
    if (skipped_test_cases > 0)
        std::printf("%d of %d test cases skipped\n", skipped_test_cases, test_cases);
    return rc == 0 && test_cases > 0 && skipped_test_cases == test_cases ? vita::test::skip_exit_code : rc;
}
