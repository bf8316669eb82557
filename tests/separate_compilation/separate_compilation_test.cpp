// Separate compilation (docs/build_modes.md): units compiled with ANIM_SEPARATE_COMPILATION
// link against one implementation unit and compute what header-only units compute. The
// expected values are worked out by hand from the keys in scenarios.hpp.

#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include "scenarios.hpp"

#include <glm/gtc/quaternion.hpp>

#include <cmath>

namespace {

bool near(const glm::vec3& a, const glm::vec3& b) { return glm::all(glm::lessThan(glm::abs(a - b), glm::vec3(1e-5f))); }
bool near(const glm::quat& a, const glm::quat& b) { return std::fabs(std::fabs(glm::dot(a, b)) - 1.0f) < 1e-6f; }

}  // namespace

TEST_CASE("separate compilation: a looped clip interpolates position and rotation") {
    const scenario::walk_result r = scenario::walk();
    REQUIRE(r.ok);
    // A quarter of the way from (0,0,0) to (4,0,0), then three quarters.
    CHECK(near(r.position_at_quarter, {1.0f, 0.0f, 0.0f}));
    CHECK(near(r.position_at_three_quarters, {3.0f, 0.0f, 0.0f}));
    // A quarter of a 90-degree turn about z: 22.5 degrees.
    CHECK(near(r.rotation_at_quarter, glm::angleAxis(glm::radians(22.5f), glm::vec3(0, 0, 1))));
}

TEST_CASE("separate compilation: two instances blend and a variant track writes a node variable") {
    const scenario::blend_result r = scenario::blend();
    REQUIRE(r.ok);
    // "a" at weight 1 gives (2,0,0); "b" at weight 0.5 moves half way to (0,2,0).
    CHECK(near(r.position, {1.0f, 1.0f, 0.0f}));
    // Half way from 0 to 10.
    CHECK(r.speed == doctest::Approx(5.0f).epsilon(1e-6));
}

TEST_CASE("separate compilation: the same results as header-only units") {
    const scenario::walk_result separate_walk = scenario::walk();
    const scenario::walk_result header_walk = scenario::header_only::walk();
    REQUIRE(header_walk.ok);
    CHECK(near(separate_walk.position_at_quarter, header_walk.position_at_quarter));
    CHECK(near(separate_walk.rotation_at_quarter, header_walk.rotation_at_quarter));
    CHECK(near(separate_walk.position_at_three_quarters, header_walk.position_at_three_quarters));
    const scenario::blend_result separate_blend = scenario::blend();
    const scenario::blend_result header_blend = scenario::header_only::blend();
    REQUIRE(header_blend.ok);
    CHECK(near(separate_blend.position, header_blend.position));
    CHECK(separate_blend.speed == header_blend.speed);
}

TEST_CASE("separate compilation: a controller over the user's own policies, instantiated by the user") {
    const scenario::walk_result r = scenario::custom::walk();
    REQUIRE(r.ok);
    CHECK(near(r.position_at_quarter, {1.0f, 0.0f, 0.0f}));
    CHECK(near(r.position_at_three_quarters, {3.0f, 0.0f, 0.0f}));
    CHECK(near(r.rotation_at_quarter, glm::angleAxis(glm::radians(22.5f), glm::vec3(0, 0, 1))));
}

TEST_CASE("separate compilation: files written in one unit are read back in another") {
    const scenario::io::written w = scenario::io::write_line();
    REQUIRE(w.ok);
    // The BVH text has one joint and no End Site.
    CHECK(w.bvh_nodes == 1);
    // Three collinear position keys: the middle one is what the line between the others gives.
    CHECK(w.keys_before == 3);
    CHECK(w.keys_after == 2);
    const scenario::io::read_back r = scenario::io::read_line(w);
    REQUIRE(r.ok);
    // The .ani holds the clip as read (not reduced): three keys, 1 s, the middle at (1,0,0).
    CHECK(r.ani_track == "Hips");
    CHECK(r.ani_length == 1.0f);
    CHECK(r.ani_positions == 3);
    CHECK(r.ani_middle == glm::vec3(1.0f, 0.0f, 0.0f));
    // The compact clip: one track, the two kept keys, at 2 Hz.
    CHECK(r.compact_tracks == 1);
    CHECK(r.compact_keys == 2);
    CHECK(r.compact_frame_rate == 2.0f);
}
