// Controllers playing clips with a compact form attached (docs/compact_clips.md, "Playing
// compact clips"): the poses of the float clip within the compact clip's error bound, the
// same blending, attach errors that change nothing, no allocation per frame.

#include "../benchmarks/crowd_data.hpp"

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include "allocation_counter.hpp"
#include "test_support.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace {

using anim::channel;

struct cc_joint {
    std::string name;
    std::size_t parent = anim::npos;
    anim::transform rest;
};

/// 65535 / 16384: the position range of a track from 0 to it has one code step of exactly
/// 2^-14, so every code decodes without rounding (0 and 65535 steps give 0 and X).
constexpr float cc_x = 65535.0f / 16384.0f;

/// "Hips" (root) and "Spine" (its child), keys at 0 and 1 s (frames 0 and 4 at 4 Hz):
/// `moving`: Hips goes from (0, 0, 0) to (X, 0, 0) and holds the half turn about x
///   (w 0, x 1), Spine holds (0, 0.5, 0) and the identity;
/// otherwise: Hips holds (0, 2, 0) and the identity, Spine holds (0, 0.5, 0) and the identity.
/// The identity and the half turn store their zero components as code 0 exactly, and the
/// largest component rebuilds as sqrt(1 - 0) = 1: every key decodes to its float value.
std::shared_ptr<anim::animation> cc_hand_clip(const char* name, bool moving) {
    auto clip = anim_test::empty_animation(name, 1.0f);
    const glm::quat half_turn(0.0f, 1.0f, 0.0f, 0.0f), identity(1.0f, 0.0f, 0.0f, 0.0f);
    auto& hips = clip->add_transform_track("Hips", channel::position | channel::rotation);
    REQUIRE(
        hips.add_key({0.0f, moving ? glm::vec3(0.0f) : glm::vec3(0.0f, 2.0f, 0.0f), moving ? half_turn : identity}));
    REQUIRE(hips.add_key(
        {1.0f, moving ? glm::vec3(cc_x, 0.0f, 0.0f) : glm::vec3(0.0f, 2.0f, 0.0f), moving ? half_turn : identity}));
    auto& spine = clip->add_transform_track("Spine", channel::position | channel::rotation);
    REQUIRE(spine.add_key({0.0f, glm::vec3(0.0f, 0.5f, 0.0f), identity}));
    REQUIRE(spine.add_key({1.0f, glm::vec3(0.0f, 0.5f, 0.0f), identity}));
    return clip;
}

const std::vector<cc_joint>& cc_hand_joints() {
    static const std::vector<cc_joint> j{{"Hips", anim::npos, {}}, {"Spine", 0, {}}};
    return j;
}

anim::compact_animation cc_compact(const anim::animation& clip, const std::vector<cc_joint>& joints, float rate,
                                   float tolerance, float radius, bool share_block_frames = true) {
    anim::compact_settings settings;
    settings.share_block_frames = share_block_frames;
    settings.tolerance = tolerance;
    settings.joint_radius = radius;
    settings.frame_rate = rate;
    auto compact = anim::make_compact_animation(clip, joints, settings);
    REQUIRE(compact);
    return std::move(*compact);
}

/// A copy of `clip` with its compact form attached.
std::shared_ptr<anim::animation> cc_with_compact(const anim::animation& clip, anim::compact_animation compact) {
    auto out = std::make_shared<anim::animation>(clip);
    REQUIRE(anim::attach_compact(*out, std::move(compact)));
    return out;
}

/// A character whose nodes are named and parented as `joints`, under "Actor".
struct cc_scene {
    anim::scene scene;
    anim::scene_node& actor = scene.root().create_child("Actor");
    std::vector<anim::scene_node*> nodes;
    anim::animation_controller controller{scene, actor};

    template <class Joints>
    explicit cc_scene(const Joints& joints) {
        for (const auto& j : joints) {
            const std::size_t parent = j.parent;
            anim::scene_node& under = parent == anim::npos ? actor : *nodes[parent];
            nodes.push_back(&under.create_child(j.name));
        }
    }
    /// Every node's model-space position (relative to the actor).
    template <class Joints>
    std::vector<glm::vec3> model_positions(const Joints& joints) const {
        std::vector<anim::transform> model(nodes.size());
        std::vector<glm::vec3> out(nodes.size());
        for (std::size_t j = 0; j < nodes.size(); ++j) {
            const anim::transform local = nodes[j]->local_transform();
            const std::size_t p = joints[j].parent;
            if (p == anim::npos) {
                model[j] = local;
            } else {
                model[j].position = model[p].position + model[p].rotation * (model[p].scale * local.position);
                model[j].rotation = model[p].rotation * local.rotation;
                model[j].scale = model[p].scale * local.scale;
            }
            out[j] = model[j].position;
        }
        return out;
    }
};

std::vector<cc_joint> cc_crowd_joints() {
    std::vector<cc_joint> out;
    for (const auto& j : crowd_data::joints())
        out.push_back({j.name, j.parent < 0 ? anim::npos : static_cast<std::size_t>(j.parent), {}});
    return out;
}

float cc_largest_distance(const std::vector<glm::vec3>& a, const std::vector<glm::vec3>& b) {
    float d = 0.0f;
    for (std::size_t j = 0; j < a.size(); ++j) d = std::max(d, glm::length(a[j] - b[j]));
    return d;
}

}  // namespace

TEST_CASE("compact playback: a hand-built clip whose keys decode exactly gives the float clip's pose") {
    const auto clip = cc_hand_clip("line", true);
    anim::compact_animation compact = cc_compact(*clip, cc_hand_joints(), 4.0f, 0.01f, 0.1f);
    REQUIRE(compact.quantisation_error() == 0.0f);  // the premise: every key decodes to its value
    const auto attached = cc_with_compact(*clip, std::move(compact));
    REQUIRE(attached->compact_form() != nullptr);

    cc_scene with_float(cc_hand_joints()), with_compact(cc_hand_joints());
    REQUIRE(with_float.controller.play_new(anim::animation_parameters(clip).set_looped(), 0.0f) == 0);
    REQUIRE(with_compact.controller.play_new(anim::animation_parameters(attached).set_looped(), 0.0f) == 0);
    REQUIRE(with_float.controller.update(0.25f));
    REQUIRE(with_compact.controller.update(0.25f));
    const anim::transform hips = with_compact.nodes[0]->local_transform();
    // At 0.25 s: factor 0.25 (float: 0.25 / 1; compact: frame 1 of 0..4, 1 * (1 / 4)), so
    // x = 0 + (X - 0) 0.25 = 65535 / 65536 = 1 - 2^-16, exact; y and z stay 0.
    CHECK(hips.position.x == 65535.0f / 65536.0f);
    CHECK(hips.position.y == 0.0f);
    CHECK(hips.position.z == 0.0f);
    // The held half turn: both keys are (w 0, x 1), so the sample is that key.
    CHECK(hips.rotation == glm::quat(0.0f, 1.0f, 0.0f, 0.0f));
    CHECK(with_compact.nodes[1]->local_transform().position == glm::vec3(0.0f, 0.5f, 0.0f));
    for (std::size_t j = 0; j < 2; ++j) {
        CAPTURE(j);
        CHECK(with_compact.nodes[j]->local_transform().position == with_float.nodes[j]->local_transform().position);
        CHECK(with_compact.nodes[j]->local_transform().rotation == with_float.nodes[j]->local_transform().rotation);
    }
    // Looping through the end: 0.25 + 1.0 = 1.25 s wraps to 0.25 s, the same pose.
    REQUIRE(with_compact.controller.update(1.0f));
    CHECK(with_compact.nodes[0]->local_transform().position.x == 65535.0f / 65536.0f);
}

TEST_CASE("compact playback: two compact clips blended 50/50, worked by hand") {
    const auto a = cc_hand_clip("a", true), b = cc_hand_clip("b", false);
    const auto ca = cc_with_compact(*a, cc_compact(*a, cc_hand_joints(), 4.0f, 0.01f, 0.1f));
    const auto cb = cc_with_compact(*b, cc_compact(*b, cc_hand_joints(), 4.0f, 0.01f, 0.1f));
    REQUIRE(ca->compact_form()->quantisation_error() == 0.0f);
    REQUIRE(cb->compact_form()->quantisation_error() == 0.0f);
    cc_scene s(cc_hand_joints());
    REQUIRE(s.controller.play_new(anim::animation_parameters(ca), 0.0f) == 0);
    REQUIRE(s.controller.play_new(anim::animation_parameters(cb).set_weight(0.5f), 0.0f) == 1);
    REQUIRE(s.controller.update(0.25f));
    const anim::transform hips = s.nodes[0]->local_transform();
    // a at 0.25 s: (X / 4, 0, 0), the half turn about x; b: (0, 2, 0), the identity.
    // Position: (X/4 + (0 - X/4) 0.5, 0 + (2 - 0) 0.5, 0) = (X / 8, 1, 0); X / 8 = 65535 / 131072,
    // exact in binary.
    CHECK(hips.position.x == 65535.0f / 131072.0f);
    CHECK(hips.position.y == 1.0f);
    CHECK(hips.position.z == 0.0f);
    // Rotation: half-way from the half turn about x to the identity is the quarter turn
    // about x, (w, x) = (cos 45 deg, sin 45 deg) = (0.70710678, 0.70710678): at factor 0.5
    // the normalised lerp of (0, 1) and (1, 0) is (0.5, 0.5) / 0.70710678.
    CHECK(hips.rotation.w == doctest::Approx(0.70710678).epsilon(1e-6));
    CHECK(hips.rotation.x == doctest::Approx(0.70710678).epsilon(1e-6));
    CHECK(std::abs(hips.rotation.y) < 1e-7f);
    CHECK(std::abs(hips.rotation.z) < 1e-7f);
    // Spine: both hold (0, 0.5, 0): 0.5 + (0.5 - 0.5) 0.5 = 0.5.
    CHECK(s.nodes[1]->local_transform().position == glm::vec3(0.0f, 0.5f, 0.0f));
}

TEST_CASE("compact playback: attach errors name the difference and leave the animation unchanged") {
    const auto clip = cc_hand_clip("line", true);
    const anim::compact_animation good = cc_compact(*clip, cc_hand_joints(), 4.0f, 0.01f, 0.1f);

    SUBCASE("a track count mismatch") {
        auto one = anim_test::empty_animation("one", 1.0f);
        auto& hips = one->add_transform_track("Hips", channel::position | channel::rotation);
        REQUIRE(hips.add_key({0.0f, glm::vec3(0.0f), glm::quat(1.0f, 0.0f, 0.0f, 0.0f)}));
        const anim::status s = anim::attach_compact(*one, good);
        CHECK(s.code() == anim::errc::invalid_argument);
        CHECK(s.message().find("has 1 transform tracks") != std::string::npos);
        CHECK(s.message().find("'line' 2") != std::string::npos);
        CHECK(one->compact_form() == nullptr);
    }
    SUBCASE("a name mismatch, with a form attached before: that form stays") {
        auto other = cc_hand_clip("other", true);
        REQUIRE(anim::attach_compact(*other, cc_compact(*other, cc_hand_joints(), 4.0f, 0.01f, 0.1f)));
        const auto before = other->compact_form();
        // The same layout, but track 1 named "Chest".
        auto renamed = anim_test::empty_animation("line", 1.0f);
        for (const char* name : {"Hips", "Chest"}) {
            auto& t = renamed->add_transform_track(name, channel::position | channel::rotation);
            REQUIRE(t.add_key({0.0f, glm::vec3(0.0f), glm::quat(1.0f, 0.0f, 0.0f, 0.0f)}));
            REQUIRE(t.add_key({1.0f, glm::vec3(1.0f), glm::quat(1.0f, 0.0f, 0.0f, 0.0f)}));
        }
        const std::vector<cc_joint> joints{{"Hips", anim::npos, {}}, {"Chest", 0, {}}};
        const anim::status s = anim::attach_compact(*other, cc_compact(*renamed, joints, 4.0f, 0.01f, 0.1f));
        CHECK(s.code() == anim::errc::invalid_argument);
        CHECK(s.message().find("transform track 1 is 'Spine', in the compact clip 'Chest'") != std::string::npos);
        CHECK(other->compact_form() == before);
    }
    SUBCASE("other keyed channels") {
        auto scaled = cc_hand_clip("line", true);
        REQUIRE(anim::attach_compact(*scaled, good));
        const auto before = scaled->compact_form();
        auto with_scale = anim_test::empty_animation("line", 1.0f);
        for (const char* name : {"Hips", "Spine"}) {
            auto& t = with_scale->add_transform_track(name);
            REQUIRE(t.add_key({0.0f, glm::vec3(0.0f), glm::quat(1.0f, 0.0f, 0.0f, 0.0f), glm::vec3(1.0f)}));
        }
        const anim::status s =
            anim::attach_compact(*scaled, cc_compact(*with_scale, cc_hand_joints(), 4.0f, 0.01f, 0.1f));
        CHECK(s.code() == anim::errc::invalid_argument);
        CHECK(s.message().find("transform track 0 ('Hips') has other keyed channels") != std::string::npos);
        CHECK(scaled->compact_form() == before);
    }
    SUBCASE("another length") {
        auto longer = cc_hand_clip("longer", true);
        REQUIRE(longer->set_length(2.0f));
        const anim::status s = anim::attach_compact(*longer, good);
        CHECK(s.code() == anim::errc::invalid_argument);
        CHECK(s.message().find("is 2.000000 s long") != std::string::npos);
        CHECK(longer->compact_form() == nullptr);
    }
    SUBCASE("no form") {
        const anim::status s = anim::attach_compact(*clip, std::shared_ptr<const anim::compact_animation>());
        CHECK(s.code() == anim::errc::invalid_argument);
        CHECK(clip->compact_form() == nullptr);
    }
}

TEST_CASE("compact playback: the crowd's walk and jog within the compact clips' error bound, root motion too") {
    const std::vector<cc_joint> joints = cc_crowd_joints();
    const auto& clips = crowd_data::clips();
    // As benchmarks/compact_bench.cpp: 1 cm, a radius of 10 cm, the keys' own 30 Hz.
    const auto walk = cc_with_compact(*clips[0], cc_compact(*clips[0], joints, crowd_data::key_rate, 0.01f, 0.1f));
    const auto jog = cc_with_compact(*clips[1], cc_compact(*clips[1], joints, crowd_data::key_rate, 0.01f, 0.1f));
    const float bound = std::max(walk->compact_form()->error_bound(), jog->compact_form()->error_bound());
    REQUIRE(bound <= 0.01f);
    for (const bool blended : {false, true}) {
        CAPTURE(blended);
        cc_scene with_float(joints), with_compact(joints);
        anim::root_motion_settings root;
        root.bone = "Hips";
        root.mode = anim::root_motion_mode::full_translation | anim::root_motion_mode::yaw;
        REQUIRE(with_float.controller.set_root_motion(root));
        REQUIRE(with_compact.controller.set_root_motion(root));
        REQUIRE(with_float.controller.play_new(anim::animation_parameters(clips[0]).set_looped(), 0.0f) == 0);
        REQUIRE(with_compact.controller.play_new(anim::animation_parameters(walk).set_looped(), 0.0f) == 0);
        if (blended) {
            const auto p = [](std::shared_ptr<anim::animation> c) {
                return anim::animation_parameters(std::move(c)).set_looped().set_weight(0.5f).set_time(0.3f);
            };
            REQUIRE(with_float.controller.play_new(p(clips[1]), 0.0f) == 1);
            REQUIRE(with_compact.controller.play_new(p(jog), 0.0f) == 1);
        }
        float largest = 0.0f, root_largest = 0.0f;
        for (int frame = 0; frame < 150; ++frame) {  // 2.5 s at 60 Hz: both clips loop
            REQUIRE(with_float.controller.update(crowd_data::dt));
            REQUIRE(with_compact.controller.update(crowd_data::dt));
            largest = std::max(
                largest, cc_largest_distance(with_float.model_positions(joints), with_compact.model_positions(joints)));
            root_largest = std::max(root_largest, glm::length(with_float.controller.root_motion().translation -
                                                              with_compact.controller.root_motion().translation));
        }
        MESSAGE("largest joint distance " << largest << ", root motion " << root_largest << ", bound " << bound);
        // The bound is of every joint's model-space position against the float clip; a 50/50
        // blend of two poses each within it stays within it at the joints.
        CHECK(largest <= bound);
        CHECK(largest > 0.0f);  // the compact form was played, not the floats
        // Root motion: the motion of the root between two samples, each within the bound.
        CHECK(root_largest <= 2.0f * bound);
    }
}

TEST_CASE("compact playback: a mask weight of 0 keeps the target, additive adds onto the compact pose") {
    const auto a = cc_hand_clip("a", true), b = cc_hand_clip("b", false);
    const auto ca = cc_with_compact(*a, cc_compact(*a, cc_hand_joints(), 4.0f, 0.01f, 0.1f));
    const auto cb = cc_with_compact(*b, cc_compact(*b, cc_hand_joints(), 4.0f, 0.01f, 0.1f));
    cc_scene s(cc_hand_joints());
    s.nodes[0]->set_local_transform({glm::vec3(7.0f, 0.0f, 0.0f), glm::quat(1.0f, 0.0f, 0.0f, 0.0f)});
    REQUIRE(s.controller.play_new(anim::animation_parameters(ca).set_mask(anim::bone_mask().set("Hips", 0.0f)), 0.0f) ==
            0);
    REQUIRE(s.controller.update(0.5f));
    // Hips is masked out: it keeps (7, 0, 0); Spine takes its held (0, 0.5, 0).
    CHECK(s.nodes[0]->local_transform().position == glm::vec3(7.0f, 0.0f, 0.0f));
    CHECK(s.nodes[1]->local_transform().position == glm::vec3(0.0f, 0.5f, 0.0f));

    cc_scene t(cc_hand_joints());
    REQUIRE(t.controller.play_new(anim::animation_parameters(cb), 0.0f) == 0);
    REQUIRE(t.controller.play_new(anim::animation_parameters(ca).set_additive().set_layer(1), 0.0f) == 1);
    REQUIRE(t.controller.update(0.5f));
    // b holds Hips at (0, 2, 0); a adds its sample at 0.5 s minus its first key:
    // (X/2, 0, 0) - (0, 0, 0) = (X/2, 0, 0), so (X/2, 2, 0), X/2 = 65535/32768 exactly.
    CHECK(t.nodes[0]->local_transform().position == glm::vec3(65535.0f / 32768.0f, 2.0f, 0.0f));
}

TEST_CASE("compact playback: update() allocates nothing in steady state, bones and nodes, root motion") {
    const std::vector<cc_joint> joints = cc_crowd_joints();
    const auto& clips = crowd_data::clips();
    const auto walk = cc_with_compact(*clips[0], cc_compact(*clips[0], joints, crowd_data::key_rate, 0.01f, 0.1f));
    const auto jog = cc_with_compact(*clips[1], cc_compact(*clips[1], joints, crowd_data::key_rate, 0.01f, 0.1f));
    for (const bool bones : {false, true}) {
        CAPTURE(bones);
        cc_scene s(joints);
        if (bones) s.actor.add_animated_model().set_bones(s.nodes);
        anim::root_motion_settings root;
        root.bone = "Hips";
        REQUIRE(s.controller.set_root_motion(root));
        REQUIRE(s.controller.play_new(anim::animation_parameters(walk).set_looped(), 0.0f) == 0);
        REQUIRE(s.controller.play_new(anim::animation_parameters(jog).set_looped().set_weight(0.5f), 0.0f) == 1);
        for (int i = 0; i < 30; ++i) REQUIRE(s.controller.update(crowd_data::dt));  // capacities settle
        anim_test::allocation_count() = 0;
        anim_test::counting_allocations() = true;
        bool ok = true;
        for (int i = 0; i < 300; ++i) ok = s.controller.update(crowd_data::dt).ok() && ok;
        anim_test::counting_allocations() = false;
        CHECK(ok);
        CHECK(anim_test::allocation_count() == 0);
    }
}

// docs/compact_clips.md, "Playing compact clips": on the four-wide bone pass a compact
// instance is decoded into lanes of its plan's blocks and interpolated four at a time. Each
// lane is the same lerp and fast_slerp (fast_slerp4 is fast_slerp per lane) of the same
// decoded keys, so the pose must be what compact_animation::sample gives, blended by the
// track-by-track rules (first writer sets, the second blends by its weight, the rotation is
// renormalised) to the bit: no tolerance.
TEST_CASE("compact playback: the four-wide bone pass gives compact_animation::sample's pose to the bit") {
    const std::vector<cc_joint> joints = cc_crowd_joints();
    const auto& clips = crowd_data::clips();
    // With block frames (one cursor per block, docs/compact_clips.md, "Block frames") and without.
    for (const bool share : {true, false}) {
        CAPTURE(share);
        const auto walk =
            cc_with_compact(*clips[0], cc_compact(*clips[0], joints, crowd_data::key_rate, 0.01f, 0.1f, share));
        const auto jog =
            cc_with_compact(*clips[1], cc_compact(*clips[1], joints, crowd_data::key_rate, 0.01f, 0.1f, share));
        cc_scene s(joints);
        s.actor.add_animated_model().set_bones(s.nodes);
        REQUIRE(s.controller.play_new(anim::animation_parameters(walk).set_looped(), 0.0f) == 0);
        REQUIRE(s.controller.play_new(anim::animation_parameters(jog).set_looped().set_weight(0.5f).set_time(0.3f),
                                      0.0f) == 1);
        const anim::compact_animation& wf = *walk->compact_form();
        const anim::compact_animation& jf = *jog->compact_form();
        anim::compact_context wc = wf.make_context(), jc = jf.make_context();
        std::vector<anim::transform> a(wf.track_count()), b(jf.track_count());
        REQUIRE(a.size() == joints.size());
        std::size_t compared = 0;
        // 200 frames at 1/60 s: many segments of every group, and both clips past their loop.
        for (int frame = 0; frame < 200; ++frame) {
            std::vector<anim::transform> before(joints.size());
            for (std::size_t j = 0; j < joints.size(); ++j) before[j] = s.nodes[j]->local_transform();
            REQUIRE(s.controller.update(1.0f / 60.0f));
            const float t0 = s.controller.peek_animation_parameters(0)->get_time();
            const float t1 = s.controller.peek_animation_parameters(1)->get_time();
            REQUIRE(wf.sample(t0, wc, a, true));
            REQUIRE(jf.sample(t1, jc, b, true));
            for (std::size_t j = 0; j < joints.size(); ++j) {
                CAPTURE(frame);
                CAPTURE(j);
                const channel keyed = walk->transform_tracks()[j].keyed_channels();
                REQUIRE(keyed == jog->transform_tracks()[j].keyed_channels());
                anim::transform v = before[j];
                if (anim::has_channel(keyed, channel::position))
                    v.position = a[j].position + (b[j].position - a[j].position) * 0.5f;
                if (anim::has_channel(keyed, channel::rotation))
                    v.rotation = anim::fast_slerp(a[j].rotation, b[j].rotation, 0.5f);
                if (anim::has_channel(keyed, channel::scale)) v.scale = a[j].scale + (b[j].scale - a[j].scale) * 0.5f;
                v.rotation = v.rotation * (1.0f / std::sqrt(glm::dot(v.rotation, v.rotation)));
                const anim::transform got = s.nodes[j]->local_transform();
                CHECK(std::memcmp(&got, &v, sizeof v) == 0);
                ++compared;
            }
        }
        CHECK(compared == 200 * joints.size());
    }
}
