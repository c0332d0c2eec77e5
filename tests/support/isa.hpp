#pragma once
// What the instruction-set tests ran, and what they could not run on this CPU.
//
// `vita::isa::scoped_limit{level::avx512}` on a CPU without AVX-512 silently runs the AVX2 copy
// again, so a loop over {baseline, avx2, avx512} would claim coverage it lacks. Tests loop over
// `isa_copies(what)` instead: the levels this CPU runs, each once, with the copy `vita::isa::run`
// actually picks recorded; each level above the CPU's is reported as skipped, with a WARN in the
// test's output (Catch2 v2 prints warnings of passing tests too). A test case that exists only
// for one level calls `skip_test_case(reason)`; when every test case of a run was skipped the
// test main exits with `skip_exit_code`, which CTest (SKIP_RETURN_CODE) lists as "Skipped"
// rather than passed. The test main prints the tally of copies run and skipped at the end.
#include <map>
#include <set>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include <vita/core/isa.hpp>

namespace vita::test {

/// The exit code of a test run whose every test case was skipped (CTest's SKIP_RETURN_CODE).
inline constexpr int skip_exit_code = 77;

/// The record of one test program's run.
struct isa_tally
{
    std::map<std::string, std::set<vita::isa::level>> ran;      ///< per tested code, the copies that ran
    std::map<std::string, std::set<vita::isa::level>> skipped;  ///< per tested code, the copies this CPU lacks
    bool case_skipped = false;                                  ///< the current test case called skip_test_case
};

inline isa_tally& isa_record()
{
    static isa_tally tally;
    return tally;
}

/// Marks the running test case as skipped: a WARN naming `reason`, and the test main's count.
inline void skip_test_case(const std::string& reason)
{
    isa_record().case_skipped = true;
    WARN("SKIPPED: " << reason);
}

/// The levels this CPU runs, in increasing order, each to be entered once with a
/// `vita::isa::scoped_limit`; the levels above `vita::isa::supported()` are WARNed and recorded
/// as skipped for `what`. Call `ran(what)` inside the limit to record the copy that ran.
inline std::vector<vita::isa::level> isa_copies(const std::string& what)
{
    using vita::isa::level;
    std::vector<level> out;
    for (const level l : {level::baseline, level::avx2, level::avx512}) {
        if (l <= vita::isa::supported()) {
            out.push_back(l);
        } else if (isa_record().skipped[what].insert(l).second) {  // once per tested code
            WARN("SKIPPED: the " << vita::isa::to_string(l) << " copy of " << what << " (this CPU runs up to "
                                 << vita::isa::to_string(vita::isa::supported()) << ")");
        }
    }
    return out;
}

/// Records that `what` ran in the copy `vita::isa::run` picks on this thread now.
inline void ran(const std::string& what)
{
    isa_record().ran[what].insert(vita::isa::active());
}

/// "baseline, avx2" for a set of levels.
inline std::string isa_list(const std::set<vita::isa::level>& levels)
{
    std::string s;
    for (const auto l : levels)
        s += (s.empty() ? "" : ", ") + std::string(vita::isa::to_string(l));
    return s;
}

}  // namespace vita::test
