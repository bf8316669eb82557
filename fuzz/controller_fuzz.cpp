// libFuzzer target: the input is a script of controller, resource and scene operations
// (fuzz/controller_script.hpp); every operation is followed by the invariant check, and a
// broken invariant aborts with its description. Build with -DANIM_BUILD_FUZZERS=ON and
// clang; see docs/fuzzing.md for how to run it.

#include "controller_script.hpp"

#include <cstdio>
#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    anim_fuzz::byte_reader in(data, size);
    anim_fuzz::controller_script script;
    for (std::size_t steps = 0; !in.done() && steps < 4096; ++steps) {
        const std::string broken = script.step(in);
        if (!broken.empty()) {
            std::fprintf(stderr, "invariant broken after operation %u (step %zu): %s\n",
                         static_cast<unsigned>(script.last_op()), steps, broken.c_str());
            std::abort();
        }
    }
    return 0;
}
