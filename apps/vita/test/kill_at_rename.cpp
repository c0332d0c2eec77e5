// LD_PRELOAD shim of the checkpoint test (test/checkpoint_kill.sh): SIGKILLs the process right
// after its VITA_KILL_AT_COUNT-th rename (default 1) onto a file named VITA_KILL_AT (e.g. best.pt)
// has succeeded, the moment a killed run can leave behind, as no signal sent from outside can hit
// it (the two checkpoint writes of an epoch's end lie milliseconds apart). The program itself
// holds no hook for tests: every atomic write of vita ends in rename(2), which this interposes.
#include <dlfcn.h>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>

extern "C" int rename(const char* from, const char* to)
{
    using rename_fn = int (*)(const char*, const char*);
    static const auto next = reinterpret_cast<rename_fn>(dlsym(RTLD_NEXT, "rename"));
    static int seen = 0;
    const int result = next(from, to);
    const char* name = std::getenv("VITA_KILL_AT");
    if (result == 0 && name != nullptr) {
        const char* slash = std::strrchr(to, '/');
        const char* base = slash ? slash + 1 : to;
        const char* count = std::getenv("VITA_KILL_AT_COUNT");
        if (std::strcmp(base, name) == 0 && ++seen == (count ? std::atoi(count) : 1)) {
            std::fprintf(stderr, "kill_at_rename: SIGKILL after the write of %s\n", to);
            std::raise(SIGKILL);
        }
    }
    return result;
}
