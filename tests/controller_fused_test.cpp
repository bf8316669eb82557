// docs/controller.md, "Applying to the scene": consecutive instances whose plan blocks feed the
// same slots are blended block by block, all of them at once, with the results of blending
// them one after the other.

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

using anim::channel;

std::string fused_name(int j) { return std::string("n").append(std::to_string(j)); }

/// The default policy under another name: the controller then blends instance by instance
/// and track by track (only default_blending takes the four-lane and fused paths), with the
/// same arithmetic; the reference the fused results are compared with.
struct fused_reference_blending : anim::default_blending {};
struct fused_reference_policies : anim::default_policies {
    using blending = fused_reference_blending;
};

/// Clip `c` over nodes n0 .. n(count-1): position and rotation keys at 0, 0.5 and 1 s whose
/// rotations lie up to about 2.4 rad apart between clips (the lerp toward them then takes
/// fast_slerp's corrected path), and a scale track only where `scaled`.
std::shared_ptr<anim::animation> fused_clip(int c, int count, bool scaled = false) {
    auto clip = anim_test::empty_animation(std::string("clip").append(std::to_string(c)), 1.0f);
    for (int j = 0; j < count; ++j) {
        const channel channels = scaled ? channel::all : channel::position | channel::rotation;
        auto& track = clip->add_transform_track(fused_name(j), channels);
        for (int k = 0; k < 3; ++k) {
            const float angle =
                0.8f * static_cast<float>(c) + 0.3f * static_cast<float>(k) + 0.1f * static_cast<float>(j);
            const glm::vec3 axis = glm::normalize(glm::vec3(1.0f, static_cast<float>(j % 3), static_cast<float>(c)));
            const glm::quat q = glm::angleAxis(angle, axis);
            const glm::vec3 p(static_cast<float>(c + j), static_cast<float>(k), 0.5f * static_cast<float>(c * k));
            REQUIRE(
                track.add_key({0.5f * static_cast<float>(k), p, q, glm::vec3(1.0f + 0.25f * static_cast<float>(k))}));
        }
    }
    return clip;
}

bool fused_same(const anim::transform& a, const anim::transform& b) {
    if (std::memcmp(&a, &b, sizeof a) == 0) return true;
    MESSAGE("position " << a.position.x << " " << a.position.y << " " << a.position.z << " against " << b.position.x
                        << " " << b.position.y << " " << b.position.z);
    return false;
}

/// One character with `count` nodes and a controller of policy bundle P.
template <class P>
struct fused_scene {
    anim::scene scene;
    anim::scene_node& actor = scene.root().create_child("Actor");
    std::vector<anim::scene_node*> nodes;
    std::unique_ptr<anim::basic_animation_controller<anim::embedded_adapter, P>> controller;

    explicit fused_scene(int count) {
        for (int j = 0; j < count; ++j) nodes.push_back(&actor.create_child(fused_name(j)));
        controller = std::make_unique<anim::basic_animation_controller<anim::embedded_adapter, P>>(scene, actor);
    }
};

}  // namespace

TEST_CASE("fused instances: three clips over five nodes, worked by hand") {
    // Five tracks: a block of four and a block of one. Clip a moves node j from (0, 0, 0) at
    // 0 s to (4, j, 0) at 1 s; clip b holds (8, 0, 2 j); clip c holds (0, 4, 0). Position only.
    fused_scene<anim::default_policies> s(5);
    auto a = anim_test::empty_animation("a", 1.0f), b = anim_test::empty_animation("b", 1.0f),
         c = anim_test::empty_animation("c", 1.0f);
    for (int j = 0; j < 5; ++j) {
        const float fj = static_cast<float>(j);
        auto& ta = a->add_transform_track(fused_name(j), channel::position);
        REQUIRE(ta.add_key({0.0f, glm::vec3(0.0f)}));
        REQUIRE(ta.add_key({1.0f, glm::vec3(4.0f, fj, 0.0f)}));
        auto& tb = b->add_transform_track(fused_name(j), channel::position);
        REQUIRE(tb.add_key({0.0f, glm::vec3(8.0f, 0.0f, 2.0f * fj)}));
        REQUIRE(tb.add_key({1.0f, glm::vec3(8.0f, 0.0f, 2.0f * fj)}));
        auto& tc = c->add_transform_track(fused_name(j), channel::position);
        REQUIRE(tc.add_key({0.0f, glm::vec3(0.0f, 4.0f, 0.0f)}));
        REQUIRE(tc.add_key({1.0f, glm::vec3(0.0f, 4.0f, 0.0f)}));
    }
    for (anim::scene_node* n : s.nodes) n->set_local_transform({glm::vec3(0.0f), glm::quat(0.0f, 1.0f, 0.0f, 0.0f)});
    REQUIRE(s.controller->add_animation(anim::animation_parameters(a)) != anim::npos);
    REQUIRE(s.controller->add_animation(anim::animation_parameters(b).set_weight(0.5f)) != anim::npos);
    REQUIRE(s.controller->add_animation(anim::animation_parameters(c).set_weight(0.25f)) != anim::npos);
    REQUIRE(s.controller->update(0.5f));
    for (int j = 0; j < 5; ++j) {
        CAPTURE(j);
        const float fj = static_cast<float>(j);
        // a at 0.5 s: (2, j/2, 0). b at 0.5: (2 + (8 - 2) 0.5, j/2 + (0 - j/2) 0.5, 0 + 2j 0.5)
        // = (5, j/4, j). c at 0.25: (5 + (0 - 5) 0.25, j/4 + (4 - j/4) 0.25, j + (0 - j) 0.25)
        // = (3.75, 1 + 3j/16, 3j/4); all exact in binary.
        const anim::transform t = s.nodes[static_cast<std::size_t>(j)]->local_transform();
        CHECK(t.position.x == 3.75f);
        CHECK(t.position.y == 1.0f + 3.0f * fj / 16.0f);
        CHECK(t.position.z == 0.75f * fj);
        // No track keys rotation: the node keeps its own.
        CHECK(t.rotation == glm::quat(0.0f, 1.0f, 0.0f, 0.0f));
    }
}

TEST_CASE("fused instances: the results of blending instance by instance, to the bit") {
    // 4, 9 and 2 nodes (one block; two full blocks and one of one; a block of two), 2 to 6
    // instances, with and without scale tracks, looped, at different times and weights.
    for (const int count : {4, 9, 2})
        for (const int instances : {2, 4, 6})
            for (const bool scaled : {false, true}) {
                CAPTURE(count);
                CAPTURE(instances);
                CAPTURE(scaled);
                fused_scene<anim::default_policies> fused(count);
                fused_scene<fused_reference_policies> reference(count);
                std::vector<std::shared_ptr<anim::animation>> clips;
                for (int c = 0; c < instances; ++c) clips.push_back(fused_clip(c, count, scaled));
                for (int c = 0; c < instances; ++c) {
                    const auto p = anim::animation_parameters(clips[static_cast<std::size_t>(c)])
                                       .set_looped()
                                       .set_time(0.125f * static_cast<float>(c))
                                       .set_weight(c == 0 ? 1.0f : 1.0f / static_cast<float>(c + 1));
                    REQUIRE(fused.controller->add_animation(p) != anim::npos);
                    REQUIRE(reference.controller->add_animation(p) != anim::npos);
                }
                for (const float dt : {0.0f, 0.1f, 0.3f, 0.45f, 0.2f}) {
                    REQUIRE(fused.controller->update(dt));
                    REQUIRE(reference.controller->update(dt));
                    for (int j = 0; j < count; ++j) {
                        CAPTURE(j);
                        CHECK(fused_same(fused.nodes[static_cast<std::size_t>(j)]->local_transform(),
                                         reference.nodes[static_cast<std::size_t>(j)]->local_transform()));
                    }
                }
            }
}

TEST_CASE("fused instances: runs broken by a weight of 0, a mask, another layout or two tracks on one node") {
    // Six instances: 0 and 1 fuse; 2 has weight 0 (skipped); 3 is masked (its own pass);
    // 4 has one track fewer (another layout); 5 joins nothing after it. Every node must still
    // get the instance-by-instance result.
    const int count = 6;
    fused_scene<anim::default_policies> fused(count);
    fused_scene<fused_reference_policies> reference(count);
    std::vector<std::shared_ptr<anim::animation>> clips;
    for (int c = 0; c < 6; ++c) clips.push_back(fused_clip(c, c == 4 ? count - 1 : count));
    anim::bone_mask mask;
    mask.set("n1", 0.5f);
    for (int c = 0; c < 6; ++c) {
        auto p = anim::animation_parameters(clips[static_cast<std::size_t>(c)])
                     .set_looped()
                     .set_time(0.1f * static_cast<float>(c))
                     .set_weight(c == 2 ? 0.0f : 0.6f);
        if (c == 3) p.set_mask(mask);
        REQUIRE(fused.controller->add_animation(p) != anim::npos);
        REQUIRE(reference.controller->add_animation(p) != anim::npos);
    }
    for (const float dt : {0.0f, 0.2f, 0.35f}) {
        REQUIRE(fused.controller->update(dt));
        REQUIRE(reference.controller->update(dt));
        for (int j = 0; j < count; ++j) {
            CAPTURE(j);
            CHECK(fused_same(fused.nodes[static_cast<std::size_t>(j)]->local_transform(),
                             reference.nodes[static_cast<std::size_t>(j)]->local_transform()));
        }
    }
    // A track changed while playing: the next update samples it by itself (its plan is no
    // longer current) and still matches.
    auto& changed = clips[1]->add_transform_track("n0", channel::position | channel::rotation);  // the existing one
    REQUIRE(changed.positions().size() == 3);
    REQUIRE(changed.add_key({0.75f, glm::vec3(9.0f, 9.0f, 9.0f), glm::quat(1.0f, 0.0f, 0.0f, 0.0f)}));
    for (const float dt : {0.1f, 0.1f}) {
        REQUIRE(fused.controller->update(dt));
        REQUIRE(reference.controller->update(dt));
        for (int j = 0; j < count; ++j) {
            CAPTURE(j);
            CHECK(fused_same(fused.nodes[static_cast<std::size_t>(j)]->local_transform(),
                             reference.nodes[static_cast<std::size_t>(j)]->local_transform()));
        }
    }
}

TEST_CASE("fused instances: runs that change length, lead or layout between frames") {
    // Four instances over nine nodes. Frame by frame: all four fuse; the second drops to
    // weight 0 (runs of one and two); it comes back; a new node changes the scene's structure
    // (everything is bound again); the order changes (another layer). The per-block
    // decisions each run keeps are made again every time, and every node still gets the
    // instance-by-instance result to the bit.
    const int count = 9;
    fused_scene<anim::default_policies> fused(count);
    fused_scene<fused_reference_policies> reference(count);
    std::vector<std::shared_ptr<anim::animation>> clips;
    for (int c = 0; c < 4; ++c) clips.push_back(fused_clip(c, count));
    for (int c = 0; c < 4; ++c) {
        const auto p = anim::animation_parameters(clips[static_cast<std::size_t>(c)])
                           .set_looped()
                           .set_time(0.2f * static_cast<float>(c))
                           .set_weight(c == 0 ? 1.0f : 0.4f)
                           .set_keep_on_zero_weight();  // weight 0 keeps the instance
        REQUIRE(fused.controller->add_animation(p) != anim::npos);
        REQUIRE(reference.controller->add_animation(p) != anim::npos);
    }
    const auto compare = [&] {
        for (int j = 0; j < count; ++j) {
            CAPTURE(j);
            CHECK(fused_same(fused.nodes[static_cast<std::size_t>(j)]->local_transform(),
                             reference.nodes[static_cast<std::size_t>(j)]->local_transform()));
        }
    };
    // Instance i's parameters changed by `change`, in both controllers.
    const auto both = [&](std::size_t i, auto&& change) {
        auto p = *fused.controller->peek_animation_parameters(i);
        change(p);
        REQUIRE(fused.controller->update_animation(i, p));
        REQUIRE(reference.controller->update_animation(i, p));
    };
    for (int frame = 0; frame < 8; ++frame) {
        CAPTURE(frame);
        if (frame == 2) both(1, [](anim::animation_parameters& p) { p.set_weight(0.0f); });
        if (frame == 4) both(1, [](anim::animation_parameters& p) { p.set_weight(0.4f); });
        if (frame == 5) {
            fused.actor.create_child("extra");
            reference.actor.create_child("extra");
        }
        if (frame == 6) both(0, [](anim::animation_parameters& p) { p.set_layer(3); });
        REQUIRE(fused.controller->update(0.05f));
        REQUIRE(reference.controller->update(0.05f));
        compare();
    }
}

TEST_CASE("fused instances: long runs of usual blocks, eight-wide and four-wide, to the bit") {
    // Usual blocks (position and rotation at lane weight 1, nothing written before) are
    // blended several at a time: up to eight with AVX, two blocks per eight-wide step, four at
    // a time without (docs/benchmarks.md, "Node scenario (2026-12-25, second pass)"). 37 and 30
    // nodes give runs of ten and eight blocks with a last one of one or two lanes; node n5 is
    // missing from the scene (an unused lane in the second block); where `broken`, clip 2's
    // n13 has rotation weight 0.5, so the fourth block is not usual and splits the run.
#if ANIM_FAST_SLERP_AVX
    const bool had_avx = anim::detail::use_avx;
    for (const bool avx : {had_avx, false}) {
        anim::detail::use_avx = avx;
        CAPTURE(avx);
#endif
        for (const int count : {37, 30})
            for (const bool broken : {false, true}) {
                CAPTURE(count);
                CAPTURE(broken);
                fused_scene<anim::default_policies> fused(0);
                fused_scene<fused_reference_policies> reference(0);
                std::vector<anim::scene_node*> fused_nodes, reference_nodes;
                for (int j = 0; j < count; ++j) {
                    if (j == 5) continue;
                    fused_nodes.push_back(&fused.actor.create_child(fused_name(j)));
                    reference_nodes.push_back(&reference.actor.create_child(fused_name(j)));
                }
                std::vector<std::shared_ptr<anim::animation>> clips;
                for (int c = 0; c < 4; ++c) clips.push_back(fused_clip(c, count));
                if (broken)
                    REQUIRE(clips[2]
                                ->add_transform_track("n13", channel::position | channel::rotation)
                                .set_weight(channel::rotation, 0.5f));
                const float weights[4] = {1.0f, 0.5f, 0.33f, 0.25f};
                for (int c = 0; c < 4; ++c) {
                    const auto p = anim::animation_parameters(clips[static_cast<std::size_t>(c)])
                                       .set_looped()
                                       .set_time(0.125f * static_cast<float>(c))
                                       .set_weight(weights[c]);
                    REQUIRE(fused.controller->add_animation(p) != anim::npos);
                    REQUIRE(reference.controller->add_animation(p) != anim::npos);
                }
                for (const float dt : {0.0f, 0.1f, 0.3f, 0.45f, 0.2f}) {
                    REQUIRE(fused.controller->update(dt));
                    REQUIRE(reference.controller->update(dt));
                    for (std::size_t j = 0; j < fused_nodes.size(); ++j) {
                        CAPTURE(j);
                        CHECK(fused_same(fused_nodes[j]->local_transform(), reference_nodes[j]->local_transform()));
                    }
                }
            }
#if ANIM_FAST_SLERP_AVX
    }
    anim::detail::use_avx = had_avx;
#endif
}

TEST_CASE("fused instances: update() allocates nothing in steady state") {
    fused_scene<anim::default_policies> s(9);
    std::vector<std::shared_ptr<anim::animation>> clips;
    for (int c = 0; c < 4; ++c) clips.push_back(fused_clip(c, 9));
    for (int c = 0; c < 4; ++c)
        REQUIRE(s.controller->add_animation(
                    anim::animation_parameters(clips[static_cast<std::size_t>(c)]).set_looped().set_weight(0.5f)) !=
                anim::npos);
    for (int i = 0; i < 5; ++i) REQUIRE(s.controller->update(1.0f / 60.0f));  // warm-up: capacities settle
    anim_test::allocation_count() = 0;
    anim_test::counting_allocations() = true;
    bool ok = true;
    for (int i = 0; i < 30; ++i) ok = s.controller->update(1.0f / 60.0f).ok() && ok;
    anim_test::counting_allocations() = false;
    CHECK(ok);
    CHECK(anim_test::allocation_count().load() == 0);
}
