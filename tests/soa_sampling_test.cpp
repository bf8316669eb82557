// docs/benchmarks.md, "What changed, and why this way", and docs/resource.md, "Revisions and the
// sampling plan": the plan keeps the keys of runs of direct tracks transposed into blocks of
// four, and the controller samples and blends a block in SSE2 lanes. Every lane must give
// exactly what the track-by-track path gives: the expected values here are computed with the
// public scalar functions (anim::fast_slerp, vec3 arithmetic) in the order the controller
// documents (sample, first writer sets, later instances lerp by their weight, renormalise).
// This file is also compiled with ANIM_FAST_SLERP_SSE=0 (tests/CMakeLists.txt), where no
// blocks exist and the same expectations hold.

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include "test_support.hpp"

#include <cmath>
#include <cstring>
#include <iomanip>
#include <sstream>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace {

using anim::channel;

/// Key k (at k seconds) of track j of clip c. Even tracks turn 0.7 rad per key (fast_slerp
/// corrects its factor), odd ones 0.05 rad (plain nlerp); the clips turn about other axes,
/// so blending the two clips corrects too.
anim::transform soa_key(int c, int j, int k) {
    const float fj = static_cast<float>(j), fk = static_cast<float>(k), fc = static_cast<float>(c);
    const float step = j % 2 == 0 ? 0.7f : 0.05f;
    const glm::vec3 axis = glm::normalize(glm::vec3(1.0f + fj, 2.0f - fc, 0.5f * fk + 1.0f));
    return {glm::vec3(fj + fk, 2.0f * fk - fj, 3.0f * fc + 0.5f * fk),
            glm::angleAxis(0.3f * fj + 0.9f * fc + step * fk, axis),
            glm::vec3(1.0f + 0.25f * fk, 1.0f + 0.5f * fj, 2.0f - 0.25f * fk + fc)};
}

/// Track j of `clip` sampled at t in (0, 2) by hand: keys at 0, 1 and 2 s, so the segment
/// is [floor t, floor t + 1] and the factor t - floor t (exact for the times used here).
/// The keys are read back from the track (it stores rotations normalised).
anim::transform soa_sample(const anim::animation& clip, int j, float t) {
    const auto& track = clip.transform_tracks()[static_cast<std::size_t>(j)];
    const std::size_t k = t < 1.0f ? 0 : 1;
    const float f = t - static_cast<float>(k);
    const glm::vec3 p0 = track.positions()[k], p1 = track.positions()[k + 1];
    const glm::vec3 s0 = track.scales()[k], s1 = track.scales()[k + 1];
    return {p0 + (p1 - p0) * f, anim::fast_slerp(track.rotations()[k], track.rotations()[k + 1], f),
            s0 + (s1 - s0) * f};
}

/// What the controller writes for a slot: the rotation renormalised as documented.
anim::transform soa_written(anim::transform v) {
    v.rotation = v.rotation * (1.0f / std::sqrt(glm::dot(v.rotation, v.rotation)));
    return v;
}

/// Clip `first` at full weight (the first writer), `second` at `w` blended onto it.
anim::transform soa_blend(const anim::animation& first, const anim::animation& second, int j, float t0, float t1,
                          float w) {
    const anim::transform a = soa_sample(first, j, t0), b = soa_sample(second, j, t1);
    return soa_written({a.position + (b.position - a.position) * w, anim::fast_slerp(a.rotation, b.rotation, w),
                        a.scale + (b.scale - a.scale) * w});
}

/// "n0", "n1", ... (appended, not `"n" + std::to_string(j)`: GCC 12 at -O3 warns about that
/// one, -Wrestrict, wrongly).
std::string soa_name(int j) {
    std::string name = "n";
    name += std::to_string(j);
    return name;
}

bool soa_same(const anim::transform& a, const anim::transform& b) {
    const bool same = a == b;
    if (!same) {
        float fa[10], fb[10];
        std::memcpy(fa, &a, sizeof fa);
        std::memcpy(fb, &b, sizeof fb);
        std::ostringstream out;
        out << std::setprecision(9);
        for (int i = 0; i < 10; ++i)
            if (fa[i] != fb[i]) out << "float " << i << ": " << fa[i] << " != " << fb[i] << "; ";
        MESSAGE(out.str());
    }
    return same;
}

std::shared_ptr<anim::animation> soa_clip(int c, const std::vector<std::string>& names) {
    auto clip = anim_test::empty_animation(c == 0 ? "first" : "second", 2.0f);
    for (std::size_t j = 0; j < names.size(); ++j) {
        auto& track = clip->add_transform_track(names[j]);
        for (int k = 0; k < 3; ++k) {
            const anim::transform key = soa_key(c, static_cast<int>(j), k);
            REQUIRE(track.add_key({static_cast<float>(k), key.position, key.rotation, key.scale}));
        }
    }
    return clip;
}

/// Counts the blend calls of a policy that otherwise is the default one.
struct counting_blending : anim::default_blending {
    static inline int lerps = 0;
    template <class T, class Channel>
    static void lerp(T& current, const T& sample, float weight, bool step, Channel c) {
        ++lerps;
        anim::default_blending::lerp(current, sample, weight, step, c);
    }
};
struct counting_policies : anim::default_policies {
    using blending = counting_blending;
};

}  // namespace

TEST_CASE("plan blocks: runs of 1 to 9 tracks give the track-by-track results to the bit") {
    for (int n = 1; n <= 9; ++n) {
        CAPTURE(n);
        anim::scene scene;
        anim::scene_node& actor = scene.root().create_child("Actor");
        std::vector<std::string> names;
        std::vector<anim::scene_node*> nodes;
        for (int j = 0; j < n; ++j) {
            names.push_back(soa_name(j));
            nodes.push_back(&actor.create_child(names.back()));
        }
        const auto first = soa_clip(0, names), second = soa_clip(1, names);
        const auto plan = first->sampling_plan();
#if ANIM_FAST_SLERP_SSE
        // ceil(n / 4) blocks; the last holds what is left.
        REQUIRE(plan->blocks.size() == static_cast<std::size_t>((n + 3) / 4));
        CHECK(plan->blocks.back().lanes == static_cast<std::uint32_t>(n - 4 * ((n - 1) / 4)));
        CHECK(plan->tracks[static_cast<std::size_t>(4 * ((n - 1) / 4))].block == plan->blocks.size() - 1);
#else
        CHECK(plan->blocks.empty());
#endif
        anim::animation_controller controller(scene, actor);
        REQUIRE(controller.add_animation(anim::animation_parameters(first)) != anim::npos);
        REQUIRE(controller.add_animation(anim::animation_parameters(second).set_weight(0.5f).set_time(0.5f)) !=
                anim::npos);
        // (first's time, second's time) after each update: 0.25 s steps, then one of 0.5 s.
        const float steps[] = {0.25f, 0.25f, 0.5f, 0.25f};
        float t0 = 0.0f, t1 = 0.5f;
        for (const float dt : steps) {
            REQUIRE(controller.update(dt));
            t0 += dt;
            t1 += dt;
            for (int j = 0; j < n; ++j) {
                CAPTURE(j);
                CAPTURE(t0);
                CHECK(soa_same(nodes[static_cast<std::size_t>(j)]->local_transform(),
                               soa_blend(*first, *second, j, t0, t1, 0.5f)));
            }
        }
    }
}

TEST_CASE("plan blocks: lanes whose target is of the other kind or not bound are left to their pass") {
    anim::scene scene;
    anim_test::character c = anim_test::make_character(scene, "Actor", 3);
    anim::scene_node& plain = c.actor->create_child("plain");
    // One block: a bone, a plain node, a name that resolves to nothing, a bone; then a block
    // of one bone.
    const std::vector<std::string> names = {"bone0", "plain", "missing", "bone1", "bone2"};
    const auto first = soa_clip(0, names), second = soa_clip(1, names);
    anim::animation_controller controller(scene, *c.actor);
    REQUIRE(controller.add_animation(anim::animation_parameters(first)) != anim::npos);
    REQUIRE(controller.add_animation(anim::animation_parameters(second).set_weight(0.25f).set_time(1.0f)) !=
            anim::npos);
    REQUIRE(controller.update(0.25f));
    CHECK(soa_same(c.bones[0]->local_transform(), soa_blend(*first, *second, 0, 0.25f, 1.25f, 0.25f)));
    CHECK(soa_same(plain.local_transform(), soa_blend(*first, *second, 1, 0.25f, 1.25f, 0.25f)));
    CHECK(soa_same(c.bones[1]->local_transform(), soa_blend(*first, *second, 3, 0.25f, 1.25f, 0.25f)));
    CHECK(soa_same(c.bones[2]->local_transform(), soa_blend(*first, *second, 4, 0.25f, 1.25f, 0.25f)));
}

TEST_CASE("plan blocks: a track changed while playing is sampled anew from the next update on") {
    anim::scene scene;
    anim::scene_node& actor = scene.root().create_child("Actor");
    std::vector<anim::scene_node*> nodes;
    auto clip = anim_test::empty_animation("clip", 2.0f);
    for (int j = 0; j < 4; ++j) {
        const std::string name = soa_name(j);
        nodes.push_back(&actor.create_child(name));
        auto& track = clip->add_transform_track(name, channel::position);
        REQUIRE(track.add_key({0.0f, {0, 0, 0}}));
        REQUIRE(track.add_key({1.0f, {4.0f * static_cast<float>(j + 1), 0, 0}}));
    }
    anim::animation_controller controller(scene, actor);
    REQUIRE(controller.add_animation(anim::animation_parameters(clip)) != anim::npos);
    REQUIRE(controller.update(0.25f));
    for (int j = 0; j < 4; ++j)
        CHECK(nodes[static_cast<std::size_t>(j)]->local_transform().position.x == 1.0f + static_cast<float>(j));
    // Track 2 (a lane in the middle of the block) gets new keys.
    const float times[] = {0.0f, 1.0f};
    const glm::vec3 values[] = {{8, 0, 0}, {16, 0, 0}};
    REQUIRE(clip->add_transform_track("n2").set_position_keys(times, values));  // the existing track
    REQUIRE(controller.update(0.25f));                       // the stale plan: the block goes track by track
    CHECK(nodes[0]->local_transform().position.x == 2.0f);   // 4 * 0.5
    CHECK(nodes[1]->local_transform().position.x == 4.0f);   // 8 * 0.5
    CHECK(nodes[2]->local_transform().position.x == 12.0f);  // 8 + (16 - 8) * 0.5
    CHECK(nodes[3]->local_transform().position.x == 8.0f);   // 16 * 0.5
    REQUIRE(controller.update(0.25f));                       // the new plan, in blocks again
    CHECK(nodes[0]->local_transform().position.x == 3.0f);
    CHECK(nodes[2]->local_transform().position.x == 14.0f);  // 8 + 8 * 0.75
    CHECK(nodes[3]->local_transform().position.x == 12.0f);
#if ANIM_FAST_SLERP_SSE
    CHECK(clip->sampling_plan()->blocks.size() == 1);
#endif
}

TEST_CASE("plan blocks: a blending policy of the user's gets its lerp call for every blended channel") {
    anim::scene scene;
    anim::scene_node& actor = scene.root().create_child("Actor");
    std::vector<std::string> names;
    std::vector<anim::scene_node*> nodes;
    for (int j = 0; j < 5; ++j) {
        names.push_back(soa_name(j));
        nodes.push_back(&actor.create_child(names.back()));
    }
    const auto first = soa_clip(0, names), second = soa_clip(1, names);
    anim::basic_embedded_controller<anim::default_value_types, counting_policies> controller(scene, actor);
    REQUIRE(controller.add_animation(anim::animation_parameters(first)) != anim::npos);
    REQUIRE(controller.add_animation(anim::animation_parameters(second).set_weight(0.5f)) != anim::npos);
    counting_blending::lerps = 0;
    REQUIRE(controller.update(0.75f));
    // The first instance only sets; the second blends three channels of five tracks.
    CHECK(counting_blending::lerps == 15);
    for (int j = 0; j < 5; ++j)
        CHECK(soa_same(nodes[static_cast<std::size_t>(j)]->local_transform(),
                       soa_blend(*first, *second, j, 0.75f, 0.75f, 0.5f)));
}

TEST_CASE("plan blocks: the first writer of each channel sets it, later instances blend toward theirs") {
    anim::scene scene;
    anim::scene_node& actor = scene.root().create_child("Actor");
    std::vector<anim::scene_node*> nodes;
    // Four nodes. Clip a keys the positions of n0 and n2; clip b (one block) positions and
    // scales of all four, so b is the first writer of the scales everywhere and of the
    // positions of n1 and n3: lanes of one block that set and lanes that blend.
    auto a = anim_test::empty_animation("a", 2.0f);
    auto b = anim_test::empty_animation("b", 2.0f);
    for (int j = 0; j < 4; ++j) {
        const std::string name = soa_name(j);
        nodes.push_back(&actor.create_child(name));
        if (j % 2 == 0) {
            auto& ta = a->add_transform_track(name, channel::position);
            REQUIRE(ta.add_key({0.0f, {0, 0, 0}}));
            REQUIRE(ta.add_key({1.0f, {8, 0, 0}}));
        }
        auto& tb = b->add_transform_track(name, channel::position | channel::scale);
        REQUIRE(tb.add_key({0.0f, {4, 4, 4}, glm::quat(1, 0, 0, 0), {2, 2, 2}}));
        REQUIRE(tb.add_key({1.0f, {4, 4, 4}, glm::quat(1, 0, 0, 0), {2, 2, 2}}));
    }
    anim::animation_controller controller(scene, actor);
    REQUIRE(controller.add_animation(anim::animation_parameters(a).set_weight(0.25f)) != anim::npos);
    REQUIRE(controller.add_animation(anim::animation_parameters(b).set_weight(0.5f)) != anim::npos);
    REQUIRE(controller.update(0.5f));
    for (std::size_t j = 0; j < 4; ++j) {
        CAPTURE(j);
        // n0, n2: a's sample (4, 0, 0) is set at its weight 0.25 (first writer); b blends
        // half way to (4, 4, 4). n1, n3: b writes first, (4, 4, 4) despite its weight 0.5.
        CHECK(nodes[j]->local_transform().position == (j % 2 == 0 ? glm::vec3(4, 2, 2) : glm::vec3(4, 4, 4)));
        // b is the first to write scales: (2, 2, 2).
        CHECK(nodes[j]->local_transform().scale == glm::vec3(2, 2, 2));
    }
    // At weight 1 a later instance replaces what the first wrote.
    auto full = controller.get_animation_parameters(1).value();
    full.set_weight(1.0f);
    REQUIRE(controller.update_animation(1, full));
    REQUIRE(controller.update(0.0f));
    for (anim::scene_node* node : nodes) CHECK(node->local_transform().position == glm::vec3(4, 4, 4));
}

TEST_CASE("plan blocks: an additive instance is blended track by track onto the lanes' results") {
    anim::scene scene;
    anim::scene_node& actor = scene.root().create_child("Actor");
    std::vector<anim::scene_node*> nodes;
    auto base = anim_test::empty_animation("base", 2.0f);
    auto add = anim_test::empty_animation("add", 2.0f);
    for (int j = 0; j < 4; ++j) {
        const std::string name = soa_name(j);
        nodes.push_back(&actor.create_child(name));
        auto& tb = base->add_transform_track(name, channel::position);
        REQUIRE(tb.add_key({0.0f, {1, 0, 0}}));
        REQUIRE(tb.add_key({1.0f, {1, 0, 0}}));
        auto& ta = add->add_transform_track(name, channel::position);
        REQUIRE(ta.add_key({0.0f, {0, 0, 0}}));
        REQUIRE(ta.add_key({1.0f, {2, 0, static_cast<float>(j)}}));
    }
    anim::animation_controller controller(scene, actor);
    REQUIRE(controller.add_animation(anim::animation_parameters(base)) != anim::npos);
    REQUIRE(controller.add_animation(anim::animation_parameters(add).set_additive().set_weight(0.5f)) != anim::npos);
    REQUIRE(controller.update(0.5f));
    // base (1, 0, 0) + (sample - first key) * 0.5 = (1, 0, 0) + (1, 0, j / 2) * 0.5.
    for (int j = 0; j < 4; ++j)
        CHECK(nodes[static_cast<std::size_t>(j)]->local_transform().position ==
              glm::vec3(1.5f, 0, 0.25f * static_cast<float>(j)));
}

TEST_CASE("plan blocks: two tracks of one block feeding one target keep their order") {
    // "" and "Actor" both resolve to the controller's node: the block falls back to track
    // order, so the first sets and the second blends toward its sample by its weight.
    anim::scene scene;
    anim::scene_node& actor = scene.root().create_child("Actor");
    anim::scene_node& n1 = actor.create_child("n1");
    auto clip = anim_test::empty_animation("clip", 2.0f);
    const std::pair<const char*, float> tracks[] = {{"", 4.0f}, {"Actor", 12.0f}, {"n1", 8.0f}, {"n2", 1.0f}};
    for (const auto& [name, x] : tracks) {
        auto& t = clip->add_transform_track(name, channel::position);
        REQUIRE(t.add_key({0.0f, {0, 0, 0}}));
        REQUIRE(t.add_key({1.0f, {x, 0, 0}}));
    }
    anim::animation_controller controller(scene, actor);
    REQUIRE(controller.add_animation(anim::animation_parameters(clip).set_weight(0.5f)) != anim::npos);
    REQUIRE(controller.update(0.5f));
    CHECK(actor.local_transform().position == glm::vec3(4, 0, 0));  // 2 + (6 - 2) * 0.5
    CHECK(n1.local_transform().position == glm::vec3(4, 0, 0));     // first writer: 8 * 0.5
}

#if ANIM_FAST_SLERP_SSE
TEST_CASE("fast_slerp4: every lane equals fast_slerp to the bit") {
    std::mt19937 rng(20261215);
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f), factor(0.0f, 1.0f);
    const auto random_rotation = [&] { return glm::normalize(glm::quat(unit(rng), unit(rng), unit(rng), unit(rng))); };
    int mixed = 0;  // blocks with close and distant pairs side by side
    for (int round = 0; round < 4000; ++round) {
        glm::quat a[4], b[4];
        float t[4];
        int close = 0;
        for (int l = 0; l < 4; ++l) {
            a[l] = random_rotation();
            // Every other pair close together (no correction), some in opposite hemispheres.
            b[l] = (round + l) % 2 == 0 ? glm::normalize(a[l] * glm::angleAxis(0.05f * factor(rng), glm::vec3(0, 0, 1)))
                                        : random_rotation();
            if ((round + l) % 2 == 0) ++close;
            if (round % 3 == 0) b[l] = -b[l];
            t[l] = round % 17 == 0 ? static_cast<float>(l) / 3.0f : factor(rng);  // 0 and 1 too
        }
        if (close > 0 && close < 4) ++mixed;
        anim::detail::quat4 qa, qb;
        for (int c = 0; c < 4; ++c) {
            float la[4], lb[4];
            for (int l = 0; l < 4; ++l) {
                la[l] = reinterpret_cast<const float*>(&a[l])[c];
                lb[l] = reinterpret_cast<const float*>(&b[l])[c];
            }
            qa.c[c] = _mm_loadu_ps(la);
            qb.c[c] = _mm_loadu_ps(lb);
        }
        const anim::detail::quat4 r = anim::detail::fast_slerp4(qa, qb, _mm_loadu_ps(t));
        for (int l = 0; l < 4; ++l) {
            float lanes[4];
            for (int c = 0; c < 4; ++c) {
                float row[4];
                _mm_storeu_ps(row, r.c[c]);
                lanes[c] = row[l];
            }
            const glm::quat expected = anim::fast_slerp(a[l], b[l], t[l]);
            CHECK(std::memcmp(lanes, &expected, sizeof lanes) == 0);
        }
    }
    CHECK(mixed > 0);
}
#endif
