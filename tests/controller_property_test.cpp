// Property test: 100,000 random operations (a fixed random start value) on controllers, animations and the
// scene, with the fuzzer's invariants checked after every one (fuzz/controller_script.hpp,
// docs/fuzzing.md). The scripts are short so that fresh states are explored too.

#include "../fuzz/controller_script.hpp"

#include <doctest/doctest.h>

#include <cstdint>
#include <random>
#include <vector>

TEST_CASE("property: 100,000 random operations keep every controller invariant") {
    std::mt19937 random(20261214u);  // fixed start value: the same operations on every run
    constexpr int scripts = 200;
    constexpr int operations_per_script = 500;
    std::vector<std::uint8_t> bytes(operations_per_script * 40);
    int operations = 0;
    for (int s = 0; s < scripts; ++s) {
        for (auto& b : bytes) b = static_cast<std::uint8_t>(random() & 0xFF);
        anim_fuzz::byte_reader in(bytes.data(), bytes.size());
        anim_fuzz::controller_script script;
        for (int i = 0; i < operations_per_script; ++i, ++operations) {
            const std::string broken = script.step(in);
            if (!broken.empty()) {
                CAPTURE(s);
                CAPTURE(i);
                CAPTURE(static_cast<int>(script.last_op()));
                FAIL(broken);
            }
        }
    }
    CHECK(operations == 100000);
}
