// docs/benchmarks.md, "Against ozz-animation 0.16 (2026-12-20)": when every instance that
// drives bones feeds them through plan blocks in lane order, the controller keeps the bone
// pose four-wide (controller/bone_lanes.hpp) and transposes it once per frame. The pose must
// be what the track-by-track rules give: the first writer of a channel sets it, later
// instances blend toward their sample by their weight, the rotation is renormalised.

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include "allocation_counter.hpp"
#include "test_support.hpp"

#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace {

/// Key k (at k seconds) of bone j of clip c: positions and scales that move by whole steps,
/// rotations about an axis of their own by 0.6 rad (fast_slerp corrects) or 0.04 rad per key.
anim::transform lanes_key(int c, int j, int k) {
    const float fj = static_cast<float>(j), fk = static_cast<float>(k), fc = static_cast<float>(c);
    const glm::vec3 axis = glm::normalize(glm::vec3(1.0f + fc, 2.0f + fj, 1.0f + fk));
    return {glm::vec3(fj - fk, 2.0f * fk + fc, 4.0f * fk), glm::angleAxis((j % 2 == 0 ? 0.6f : 0.04f) * fk + fc, axis),
            glm::vec3(1.0f + fk, 2.0f + fj * 0.5f, 1.0f + fc)};
}

/// Clip `c` with one track per bone "bone0" .. in bone order: keys at 0, 1, 2 s.
std::shared_ptr<anim::animation> lanes_clip(int c, int bones) {
    auto clip = anim_test::empty_animation(c == 0 ? "first" : "second", 2.0f);
    for (int j = 0; j < bones; ++j) {
        std::string name("bone");
        name.append(std::to_string(j));
        auto& track = clip->add_transform_track(name);
        for (int k = 0; k < 3; ++k) {
            const anim::transform key = lanes_key(c, j, k);
            REQUIRE(track.add_key({static_cast<float>(k), key.position, key.rotation, key.scale}));
        }
    }
    return clip;
}

/// Bone j of `clip` at t in [0, 2) by the public scalar functions: segment [floor t, floor t
/// + 1], factor t - floor t (exact for the quarter seconds used here).
anim::transform lanes_sample(const anim::animation& clip, int j, float t) {
    const auto& track = clip.transform_tracks()[static_cast<std::size_t>(j)];
    const std::size_t k = t < 1.0f ? 0 : 1;
    const float f = t - static_cast<float>(k);
    const glm::vec3 p0 = track.positions()[k], p1 = track.positions()[k + 1];
    const glm::vec3 s0 = track.scales()[k], s1 = track.scales()[k + 1];
    return {p0 + (p1 - p0) * f, anim::fast_slerp(track.rotations()[k], track.rotations()[k + 1], f),
            s0 + (s1 - s0) * f};
}

/// `first` sets, `second` blends at weight w, then the documented renormalisation.
anim::transform lanes_expected(const anim::animation& first, const anim::animation& second, int j, float t0, float t1,
                               float w) {
    const anim::transform a = lanes_sample(first, j, t0), b = lanes_sample(second, j, t1);
    anim::transform v{a.position + (b.position - a.position) * w, anim::fast_slerp(a.rotation, b.rotation, w),
                      a.scale + (b.scale - a.scale) * w};
    v.rotation = v.rotation * (1.0f / std::sqrt(glm::dot(v.rotation, v.rotation)));
    return v;
}

bool lanes_same(const anim::transform& a, const anim::transform& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// Heap allocations during `frames` steady-state updates of a character of `bones` bones
/// playing two lanes clips (weights 1 and 0.5), after 10 warm-up updates; every update must
/// succeed.
std::size_t steady_state_allocations(int bones, int frames) {
    anim::scene scene;
    anim_test::character c = anim_test::make_character(scene, "Actor", bones);
    const auto first = lanes_clip(0, bones), second = lanes_clip(1, bones);
    anim::animation_controller controller(scene, *c.actor);
    REQUIRE(controller.play_new(anim::animation_parameters(first).set_looped(), 0.0f) == 0);
    REQUIRE(controller.play_new(anim::animation_parameters(second).set_looped().set_weight(0.5f), 0.0f) == 1);
    for (int i = 0; i < 10; ++i) REQUIRE(controller.update(1.0f / 30.0f));
    anim_test::allocation_count() = 0;
    anim_test::counting_allocations() = true;
    bool ok = true;
    for (int i = 0; i < frames; ++i) ok = controller.update(1.0f / 30.0f).ok() && ok;
    anim_test::counting_allocations() = false;
    CHECK(ok);
    return anim_test::allocation_count().load();
}

}  // namespace

TEST_CASE("bone quads: blocks map onto the quads only in lane order") {
    using anim::detail::target_handle;
    using anim::detail::target_kind;
    // Six tracks on one set of key times: blocks of 4 and 2.
    auto clip = lanes_clip(0, 6);
    const auto plan = clip->sampling_plan();
#if ANIM_FAST_SLERP_SSE
    REQUIRE(plan->blocks.size() == 2);
    anim::detail::bone_lane_map map;
    SUBCASE("bones 0-5 in track order: quads 0 and 1, every lane used") {
        std::vector<target_handle> t;
        for (std::uint32_t j = 0; j < 6; ++j) t.push_back({target_kind::bone, j});
        map.make(*plan, t.data());
        CHECK(map.usable);
        CHECK(map.blocks[0].quad == 0);
        CHECK(map.blocks[0].lanes == 0xFu);
        CHECK(map.blocks[1].quad == 1);
        CHECK(map.blocks[1].lanes == 0x3u);  // bones 4 and 5: lanes 0 and 1
        // Block k feeds quad k with all its lanes: the shared identity table stands in.
        CHECK(map.identity);
        // One run of key times, searched from track 0's hint only.
        CHECK(map.hints_read == 1);
    }
    SUBCASE("bones 4-9 in track order: usable, but block 0 feeds quad 1, not the identity") {
        std::vector<target_handle> t;
        for (std::uint32_t j = 0; j < 6; ++j) t.push_back({target_kind::bone, j + 4});
        map.make(*plan, t.data());
        CHECK(map.usable);
        CHECK(map.blocks[0].quad == 1);
        CHECK(map.blocks[1].quad == 2);
        CHECK_FALSE(map.identity);
        CHECK(map.hints_read == 1);
    }
    SUBCASE("the second block drives no bone: the first one's lanes only") {
        std::vector<target_handle> t;
        for (std::uint32_t j = 0; j < 4; ++j) t.push_back({target_kind::bone, j});
        t.push_back({target_kind::node, 0});
        t.push_back({target_kind::node, 1});
        map.make(*plan, t.data());
        CHECK(map.usable);
        CHECK(map.blocks[1].lanes == 0u);
        CHECK_FALSE(map.identity);  // block 1 feeds no lane of quad 1
        CHECK(map.hints_read == 1);
    }
    SUBCASE("a node or an unbound track leaves its lane out") {
        std::vector<target_handle> t;
        for (std::uint32_t j = 0; j < 6; ++j) t.push_back({target_kind::bone, j});
        t[1] = {target_kind::node, 0};
        t[4] = target_handle{};
        map.make(*plan, t.data());
        CHECK(map.usable);
        CHECK(map.blocks[0].lanes == 0xDu);  // lanes 0, 2, 3 = 1 + 4 + 8
        CHECK(map.blocks[1].lanes == 0x2u);  // bone 5 only
        CHECK_FALSE(map.identity);
    }
    SUBCASE("bones out of lane order: not usable") {
        std::vector<target_handle> t;
        for (std::uint32_t j = 0; j < 6; ++j) t.push_back({target_kind::bone, 5 - j});
        map.make(*plan, t.data());
        CHECK_FALSE(map.usable);
        CHECK_FALSE(map.identity);
    }
#else
    CHECK(plan->blocks.empty());
#endif
}

TEST_CASE("bone quads: two clips on 1 to 9 bones give the track-by-track results to the bit") {
    for (int n = 1; n <= 9; ++n) {
        CAPTURE(n);
        anim::scene scene;
        anim_test::character c = anim_test::make_character(scene, "Actor", n);
        const auto first = lanes_clip(0, n), second = lanes_clip(1, n);
        anim::animation_controller controller(scene, *c.actor);
        REQUIRE(controller.add_animation(anim::animation_parameters(first)) != anim::npos);
        REQUIRE(controller.add_animation(anim::animation_parameters(second).set_weight(0.5f).set_time(0.75f)) !=
                anim::npos);
        float t0 = 0.0f, t1 = 0.75f;
        for (const float dt : {0.25f, 0.5f, 0.25f}) {
            REQUIRE(controller.update(dt));
            t0 += dt;
            t1 += dt;
            for (int j = 0; j < n; ++j) {
                CAPTURE(j);
                CAPTURE(t0);
                CHECK(lanes_same(c.bones[static_cast<std::size_t>(j)]->local_transform(),
                                 lanes_expected(*first, *second, j, t0, t1, 0.5f)));
            }
        }
    }
}

TEST_CASE("bone quads: tracks of later bones, in and out of the skeleton's order, write those bones only") {
    // Bones 3, 4, 5 of six, in either track order: the slots are not the bones (the resolver's
    // bone list is read), the blocks still feed the quads in lane order.
    for (const bool reversed : {false, true}) {
        CAPTURE(reversed);
        anim::scene scene;
        anim_test::character c = anim_test::make_character(scene, "Actor", 6);
        for (int j = 0; j < 3; ++j) c.bones[static_cast<std::size_t>(j)]->set_position({0, 7, 0});
        auto clip = anim_test::empty_animation("part", 1.0f);
        for (int i = 0; i < 3; ++i) {
            const int j = reversed ? 5 - i : 3 + i;
            auto& track = clip->add_transform_track("bone" + std::to_string(j));
            const float fj = static_cast<float>(j);
            REQUIRE(track.add_key({0.0f, {fj, 0, 0}, glm::quat(1, 0, 0, 0), {1, 1, 1}}));
            REQUIRE(track.add_key({1.0f, {fj + 2.0f, 0, 0}, glm::quat(1, 0, 0, 0), {2, 2, 2}}));
        }
        anim::animation_controller controller(scene, *c.actor);
        REQUIRE(controller.add_animation(anim::animation_parameters(clip)) != anim::npos);
        REQUIRE(controller.update(0.5f));
        for (int j = 0; j < 3; ++j)
            CHECK(c.bones[static_cast<std::size_t>(j)]->local_transform().position == glm::vec3(0, 7, 0));
        for (int j = 3; j < 6; ++j) {
            CAPTURE(j);
            // Half way: j + (j + 2 - j) 0.5 = j + 1, scale 1 + (2 - 1) 0.5 = 1.5.
            const anim::transform& t = c.bones[static_cast<std::size_t>(j)]->local_transform();
            CHECK(t.position == glm::vec3(static_cast<float>(j) + 1.0f, 0, 0));
            CHECK(t.scale == glm::vec3(1.5f, 1.5f, 1.5f));
            CHECK(t.rotation == glm::quat(1, 0, 0, 0));
        }
    }
}

TEST_CASE("bone quads: worked values, first writer and full weight") {
    anim::scene scene;
    anim_test::character c = anim_test::make_character(scene, "Actor", 5);
    auto a = anim_test::empty_animation("a", 1.0f);
    auto b = anim_test::empty_animation("b", 1.0f);
    for (int j = 0; j < 5; ++j) {
        std::string name("bone");
        name.append(std::to_string(j));
        auto& ta = a->add_transform_track(name);
        REQUIRE(ta.add_key({0.0f, {0, 0, 0}, glm::quat(1, 0, 0, 0), {1, 1, 1}}));
        REQUIRE(ta.add_key({1.0f, {4, 0, 0}, glm::quat(1, 0, 0, 0), {3, 3, 3}}));
        auto& tb = b->add_transform_track(name);
        REQUIRE(tb.add_key({0.0f, {10, 0, 0}, glm::quat(1, 0, 0, 0), {4, 4, 4}}));
        REQUIRE(tb.add_key({1.0f, {10, 0, 0}, glm::quat(1, 0, 0, 0), {4, 4, 4}}));
    }
    anim::animation_controller controller(scene, *c.actor);
    // a at weight 0.25 is the first writer: it sets its sample whatever its weight.
    REQUIRE(controller.add_animation(anim::animation_parameters(a).set_weight(0.25f)) != anim::npos);
    REQUIRE(controller.add_animation(anim::animation_parameters(b).set_weight(0.5f)) != anim::npos);
    REQUIRE(controller.update(0.5f));
    for (anim::scene_node* bone : c.bones) {
        // a at 0.5 s: position 0 + (4 - 0) 0.5 = 2, scale 1 + (3 - 1) 0.5 = 2; b blends half way:
        // 2 + (10 - 2) 0.5 = 6 and 2 + (4 - 2) 0.5 = 3; identity rotations stay the identity.
        CHECK(bone->local_transform().position == glm::vec3(6, 0, 0));
        CHECK(bone->local_transform().scale == glm::vec3(3, 3, 3));
        CHECK(bone->local_transform().rotation == glm::quat(1, 0, 0, 0));
    }
    // At weight 1 the later instance replaces the first writer's value: (10, 0, 0), (4, 4, 4).
    auto full = controller.get_animation_parameters(1).value();
    full.set_weight(1.0f);
    REQUIRE(controller.update_animation(1, full));
    REQUIRE(controller.update(0.0f));
    for (anim::scene_node* bone : c.bones) {
        CHECK(bone->local_transform().position == glm::vec3(10, 0, 0));
        CHECK(bone->local_transform().scale == glm::vec3(4, 4, 4));
    }
    // A track changed while playing: bone 2 of a now moves from (0, 0, 0) to (8, 0, 0); with b
    // back at 0.5, bone 2 is 4 + (10 - 4) 0.5 = 7 at a's 0.5 s, the others still 6.
    full.set_weight(0.5f);
    REQUIRE(controller.update_animation(1, full));
    const float times[] = {0.0f, 1.0f};
    const glm::vec3 values[] = {{0, 0, 0}, {8, 0, 0}};
    REQUIRE(a->add_transform_track("bone2").set_position_keys(times, values));  // the existing track
    REQUIRE(controller.update(0.0f));                                           // the stale plan: the per-track path
    CHECK(c.bones[2]->local_transform().position == glm::vec3(7, 0, 0));
    CHECK(c.bones[1]->local_transform().position == glm::vec3(6, 0, 0));
    REQUIRE(controller.update(0.0f));  // the new plan, mapped onto the quads again
    CHECK(c.bones[2]->local_transform().position == glm::vec3(7, 0, 0));
    CHECK(c.bones[1]->local_transform().position == glm::vec3(6, 0, 0));
}

TEST_CASE("bone quads: a steady-state frame allocates nothing") { CHECK(steady_state_allocations(7, 100) == 0); }

// docs/benchmarks.md, "Crowd (2026-12-20, second pass)": the quads are scratch on the stack up
// to 4 * 64 = 256 bones and a per-thread buffer beyond; bones whose channels are all written
// go from the quads straight to the scene, the others through their slot and its checks.
TEST_CASE("bone quads: 260 bones, past the stack quads, give the track-by-track results to the bit") {
    constexpr int n = 260;  // 65 quads: one more than the stack holds
    anim::scene scene;
    anim_test::character c = anim_test::make_character(scene, "Actor", n);
    const auto first = lanes_clip(0, n), second = lanes_clip(1, n);
    anim::animation_controller controller(scene, *c.actor);
    REQUIRE(controller.add_animation(anim::animation_parameters(first)) != anim::npos);
    REQUIRE(controller.add_animation(anim::animation_parameters(second).set_weight(0.5f).set_time(0.75f)) !=
            anim::npos);
    float t0 = 0.0f, t1 = 0.75f;
    for (const float dt : {0.25f, 0.5f}) {
        REQUIRE(controller.update(dt));
        t0 += dt;
        t1 += dt;
        int differing = 0;
        for (int j = 0; j < n; ++j)
            if (!lanes_same(c.bones[static_cast<std::size_t>(j)]->local_transform(),
                            lanes_expected(*first, *second, j, t0, t1, 0.5f)))
                ++differing;
        CHECK(differing == 0);
    }
    // A small skeleton on the same thread afterwards takes the stack quads again.
    anim::scene small_scene;
    anim_test::character small = anim_test::make_character(small_scene, "Small", 3);
    const auto small_first = lanes_clip(0, 3);
    anim::animation_controller small_controller(small_scene, *small.actor);
    REQUIRE(small_controller.add_animation(anim::animation_parameters(small_first).set_time(0.5f)) != anim::npos);
    REQUIRE(small_controller.update(0.0f));
    // Bone 1 of the first clip at 0.5 s: keys (1 - 0, 0, 0) and (1 - 1, 2, 4), half way
    // (0.5, 1, 2); scale (1, 2.5, 1) and (2, 2.5, 1), half way (1.5, 2.5, 1).
    CHECK(small.bones[1]->local_transform().position == glm::vec3(0.5f, 1.0f, 2.0f));
    CHECK(small.bones[1]->local_transform().scale == glm::vec3(1.5f, 2.5f, 1.0f));
}

TEST_CASE("bone quads: tracks without scale keys keep each bone's own scale") {
    anim::scene scene;
    anim_test::character c = anim_test::make_character(scene, "Actor", 5);
    auto clip = anim_test::empty_animation("no_scale", 1.0f);
    const float times[] = {0.0f, 1.0f};
    const glm::quat rotations[] = {glm::quat(1, 0, 0, 0), glm::quat(1, 0, 0, 0)};
    for (int j = 0; j < 5; ++j) {
        std::string name("bone");
        name.append(std::to_string(j));
        const float fj = static_cast<float>(j);
        const glm::vec3 positions[] = {{0, fj, 0}, {4, fj, 0}};
        auto& track = clip->add_transform_track(name);
        REQUIRE(track.set_position_keys(times, positions));
        REQUIRE(track.set_rotation_keys(times, rotations));
        c.bones[static_cast<std::size_t>(j)]->set_scale(glm::vec3(1.0f + fj));
    }
    anim::animation_controller controller(scene, *c.actor);
    REQUIRE(controller.add_animation(anim::animation_parameters(clip)) != anim::npos);
    REQUIRE(controller.update(0.25f));
    for (int j = 0; j < 5; ++j) {
        CAPTURE(j);
        const float fj = static_cast<float>(j);
        const anim::transform& t = c.bones[static_cast<std::size_t>(j)]->local_transform();
        CHECK(t.position == glm::vec3(1.0f, fj, 0.0f));  // 0 + (4 - 0) 0.25 = 1
        CHECK(t.rotation == glm::quat(1, 0, 0, 0));
        CHECK(t.scale == glm::vec3(1.0f + fj));  // not keyed: the bone's own, set above
    }
}

TEST_CASE("bone quads: past the stack quads, a steady-state frame allocates nothing either") {
    // 260 bones: past the stack quads, the per-thread buffer grows in the first frames only.
    CHECK(steady_state_allocations(260, 20) == 0);
}
