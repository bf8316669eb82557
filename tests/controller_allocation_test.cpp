// The steady-state per-frame path (update + apply) must not touch the heap. Global operator
// new is replaced for this test executable to count allocations while a flag is set.

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include "allocation_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>
#include <string>

// The replacements pair malloc with free on purpose; g++ cannot see that across inlining.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

namespace {
std::atomic<bool> counting{false};
std::atomic<std::size_t> allocations{0};
std::atomic<std::size_t> bytes_requested{0};
}  // namespace

// Shared with the other allocation tests (one executable, one operator new).
std::atomic<bool>& anim_test::counting_allocations() noexcept { return counting; }
std::atomic<std::size_t>& anim_test::allocation_count() noexcept { return allocations; }
std::atomic<std::size_t>& anim_test::allocation_bytes() noexcept { return bytes_requested; }
std::atomic<std::size_t>& anim_test::allocated_bytes() noexcept { return bytes_requested; }

void* operator new(std::size_t size) {
    if (counting.load(std::memory_order_relaxed)) {
        allocations.fetch_add(1, std::memory_order_relaxed);
        bytes_requested.fetch_add(size, std::memory_order_relaxed);
        // ANIM_TRAP_ALLOC=1 stops at the offending allocation, so a debugger shows who made it.
        if (std::getenv("ANIM_TRAP_ALLOC")) __builtin_trap();
    }
    if (void* p = std::malloc(size ? size : 1)) return p;
    throw std::bad_alloc();
}
// The nothrow form too (std::stable_sort's temporary buffer uses it): every form whose
// memory reaches the deletes above must come from malloc, or sanitizers report a mismatch.
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
    if (counting.load(std::memory_order_relaxed)) {
        allocations.fetch_add(1, std::memory_order_relaxed);
        bytes_requested.fetch_add(size, std::memory_order_relaxed);
    }
    return std::malloc(size ? size : 1);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }

TEST_CASE("update() allocates nothing in steady state: transforms, bones, variants, strings, triggers") {
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    auto& hips = actor.create_child("Hips");
    auto& spine = hips.create_child("Spine");
    actor.add_animated_model().set_bones({&hips, &spine});
    actor.create_child("Prop");

    auto make = [](const char* name) {
        auto a = std::make_shared<anim::animation>(name);
        REQUIRE(a->set_length(1.0f));
        for (const char* track : {"", "Hips", "Spine", "Prop"}) {
            auto& t = a->add_transform_track(track);
            for (int k = 0; k < 10; ++k)
                REQUIRE(t.add_key(
                    {k * 0.1f, glm::vec3(static_cast<float>(k)), glm::angleAxis(k * 0.1f, glm::vec3(0, 1, 0))}));
        }
        auto f = a->add_variant_track<float>("@/Variables/F");
        auto s = a->add_variant_track<std::string>("@/Variables/S");
        for (int k = 0; k < 10; ++k) {
            REQUIRE(f->add_key(k * 0.1f, static_cast<float>(k)));
            REQUIRE(s->add_key(k * 0.1f, std::string("a fairly long string value number ") + std::to_string(k)));
        }
        REQUIRE(a->add_trigger(0.5f, std::string("step")));
        return a;
    };
    auto walk = make("walk");
    auto run = make("run");
    anim::animation_controller controller(scene, actor);
    std::size_t triggers = 0;
    controller.set_trigger_callback([&](auto&, const auto&) { ++triggers; });
    REQUIRE(controller.play_new(anim::animation_parameters(walk).set_looped(), 0.0f) == 0);
    REQUIRE(controller.play_new(anim::animation_parameters(run).set_looped().set_weight(0.5f), 0.0f) == 1);
    REQUIRE(controller.play_new(anim::animation_parameters(run).set_looped().set_additive().set_layer(1), 0.0f) == 2);
    SUBCASE("without root motion") {}
    SUBCASE("with root motion, kept in place (docs/root_motion.md)") {
        anim::root_motion_settings root;
        root.bone = "Hips";
        root.mode = anim::root_motion_mode::full_translation | anim::root_motion_mode::yaw;
        REQUIRE(controller.set_root_motion(root));
    }
    for (int i = 0; i < 30; ++i) REQUIRE(controller.update(1.0f / 30.0f));  // warm-up: capacities settle

    allocations = 0;
    counting = true;
    bool ok = true;
    float travelled = 0.0f;
    for (int i = 0; i < 300; ++i) {
        ok = controller.update(1.0f / 30.0f).ok() && ok;
        travelled += controller.root_motion().translation.x;
    }
    counting = false;
    CHECK(ok);
    CHECK(allocations.load() == 0);
    CHECK(triggers >= 3 * 10);  // 10 s of looping at 1 s per loop, 3 instances
    if (controller.has_root_motion()) CHECK(travelled != 0.0f);
}

TEST_CASE("update() allocates nothing in steady state: sync groups, markers, ping-pong, root motion, a blend space") {
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    auto& hips = actor.create_child("Hips");
    auto make = [](const char* name, float length) {
        auto a = std::make_shared<anim::animation>(name);
        REQUIRE(a->set_length(length));
        auto& t = a->add_transform_track("Hips");
        for (int k = 0; k < 10; ++k)
            REQUIRE(t.add_key({static_cast<float>(k) * length / 9.0f, glm::vec3(static_cast<float>(k), 0, 0),
                               glm::angleAxis(static_cast<float>(k) * 0.1f, glm::vec3(0, 1, 0))}));
        REQUIRE(a->add_sync_marker("left", 0.1f * length));
        REQUIRE(a->add_sync_marker("right", 0.6f * length));
        return a;
    };
    auto walk = make("walk", 1.2f), run = make("run", 0.8f), idle = make("idle", 1.0f), sway = make("sway", 2.0f);
    anim::animation_controller controller(scene, actor);
    (void)hips;
    anim::root_motion_settings root;
    root.bone = "Hips";
    REQUIRE(controller.set_root_motion(root));
    // A sync group of two ping-pong instances on layer 1, and a blend space (its own group).
    using params = anim::animation_parameters;
    REQUIRE(controller.play_new(params(idle).set_looped().set_ping_pong().set_sync_group("upper").set_layer(1), 0.0f) !=
            anim::npos);
    REQUIRE(controller.play_new(
                params(sway).set_looped().set_ping_pong().set_sync_group("upper").set_layer(1).set_weight(0.5f),
                0.0f) != anim::npos);
    anim::blend_space_1d<anim::animation_controller> locomotion("locomotion");
    REQUIRE(locomotion.set_samples({{walk, 0.0f}, {run, 1.0f}}));
    REQUIRE(locomotion.start(controller, 0.0f));
    for (int i = 0; i < 30; ++i) {  // warm-up: capacities settle, both leaders pinned once
        REQUIRE(locomotion.set_parameter(controller, static_cast<float>(i % 2)));
        REQUIRE(controller.update(1.0f / 30.0f));
    }
    allocations = 0;
    counting = true;
    bool ok = true;
    float travelled = 0.0f;
    for (int i = 0; i < 300; ++i) {
        ok = locomotion.set_parameter(controller, static_cast<float>(i % 13) / 12.0f).ok() && ok;
        ok = controller.update(1.0f / 30.0f).ok() && ok;
        travelled += controller.root_motion().translation.x;
    }
    counting = false;
    CHECK(ok);
    CHECK(allocations.load() == 0);
    CHECK(travelled != 0.0f);
}
