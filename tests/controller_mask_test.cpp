// docs/masks.md: per-bone weight masks on instances and layers, resolved at binding time.

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include "allocation_counter.hpp"
#include "test_support.hpp"

#ifdef ANIM_HAVE_ASSIMP
#include <anim/scene/adapters/assimp_adapter.hpp>
#endif
#ifdef ANIM_HAVE_OSG
#include <anim/scene/adapters/osg_adapter.hpp>
#endif

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace {

using anim::channel;

// The skeleton of these tests (all bones of the actor's animated model):
//   Hips
//     LeftUpLeg
//       LeftLeg
//     Spine
//       Spine1
//         LeftArm
//           LeftForeArm
//         RightArm
//         Head
const char* const mask_bones[] = {"Hips",    "LeftUpLeg",   "LeftLeg",  "Spine", "Spine1",
                                  "LeftArm", "LeftForeArm", "RightArm", "Head"};
const int mask_parent[] = {-1, 0, 1, 0, 3, 4, 5, 4, 4};
constexpr int mask_bone_count = 9;

struct mask_rig {
    anim::scene scene;
    anim::scene_node* actor = nullptr;
    std::vector<anim::scene_node*> bones;

    mask_rig() {
        actor = &scene.root().create_child("Actor");
        auto& model = actor->add_animated_model();
        for (int b = 0; b < mask_bone_count; ++b) {
            anim::scene_node& parent = mask_parent[b] < 0 ? *actor : *bones[static_cast<std::size_t>(mask_parent[b])];
            bones.push_back(&parent.create_child(mask_bones[b]));
            model.add_bone(*bones.back());
        }
    }
    anim::scene_node& bone(const char* name) const {
        for (int b = 0; b < mask_bone_count; ++b)
            if (std::string(mask_bones[b]) == name) return *bones[static_cast<std::size_t>(b)];
        FAIL("no bone " << name);
        return *actor;
    }
};

/// Every bone keyed with the same position at 0 s and 1 s (so the sampling plan groups the
/// tracks into 4-wide blocks; the sample is exactly that position at any time).
std::shared_ptr<anim::animation> constant_pose(const char* name, glm::vec3 position) {
    auto a = anim_test::empty_animation(name);
    for (const char* bone : mask_bones) {
        auto& t = a->add_transform_track(bone, channel::position);
        REQUIRE(t.add_key({0.0f, position}));
        REQUIRE(t.add_key({1.0f, position}));
    }
    return a;
}

/// Every bone moving and turning, each differently, on shared key times: a "walk" or "wave".
std::shared_ptr<anim::animation> moving_pose(const char* name, float seed_angle) {
    auto a = anim_test::empty_animation(name);
    int b = 0;
    for (const char* bone : mask_bones) {
        auto& t = a->add_transform_track(bone);
        for (int k = 0; k <= 8; ++k) {
            const float f = static_cast<float>(k) / 8.0f;
            const float angle = seed_angle * static_cast<float>(b + 1) * (1.0f + f);
            REQUIRE(t.add_key({f, glm::vec3(f * static_cast<float>(b), seed_angle, -f),
                               glm::angleAxis(angle, glm::normalize(glm::vec3(1, static_cast<float>(b), 2))),
                               glm::vec3(1.0f + f * seed_angle)}));
        }
        ++b;
    }
    return a;
}

bool same_bits(const anim::scene_node& a, const anim::scene_node& b) {
    const anim::transform x = a.local_transform(), y = b.local_transform();
    return std::memcmp(&x, &y, sizeof x) == 0;
}

bool contains(const std::string& text, const char* part) { return text.find(part) != std::string::npos; }

const anim::bone_mask upper_body = anim::bone_mask(0.0f).set_subtree("Spine1", 1.0f);

}  // namespace

TEST_CASE("mask: an upper-body wave masked onto a walk leaves every leg joint bit-identical to the walk alone") {
    const auto walk = moving_pose("walk", 0.3f);
    const auto wave = moving_pose("wave", 1.1f);
    mask_rig alone, masked, wave_alone;
    anim::animation_controller c_alone(alone.scene, *alone.actor);
    anim::animation_controller c_masked(masked.scene, *masked.actor);
    anim::animation_controller c_wave(wave_alone.scene, *wave_alone.actor);
    REQUIRE(c_alone.add_animation(anim::animation_parameters(walk).set_looped()) == 0);
    REQUIRE(c_masked.add_animation(anim::animation_parameters(walk).set_looped()) == 0);
    REQUIRE(c_masked.add_animation(anim::animation_parameters(wave).set_looped().set_mask(upper_body)) == 1);
    REQUIRE(c_wave.add_animation(anim::animation_parameters(wave).set_looped()) == 0);
    // The clips share key times, so their plans sample in 4-wide blocks: the masked block path is covered.
    REQUIRE(wave->sampling_plan());
    CHECK_FALSE(wave->sampling_plan()->blocks.empty());
    for (int frame = 0; frame < 50; ++frame) {
        REQUIRE(c_alone.update(1.0f / 30.0f));
        REQUIRE(c_masked.update(1.0f / 30.0f));
        REQUIRE(c_wave.update(1.0f / 30.0f));
        // Hips, legs and Spine (mask 0): the walk's pose to the bit. Spine1 and below (mask
        // 1, instance weight 1): the wave overrides, so the wave's pose to the bit.
        for (int b = 0; b < mask_bone_count; ++b) {
            const auto i = static_cast<std::size_t>(b);
            const bool upper = b >= 4;
            CAPTURE(frame);
            CAPTURE(b);
            CHECK(same_bits(*masked.bones[i], upper ? *wave_alone.bones[i] : *alone.bones[i]));
        }
    }
    CHECK(c_masked.binding_errors().empty());
}

TEST_CASE("mask: a 0.5 arm weight gives exactly half the lerp; bones not named keep the default") {
    mask_rig rig;
    anim::animation_controller controller(rig.scene, *rig.actor);
    REQUIRE(controller.add_animation(anim::animation_parameters(constant_pose("walk", {0, 0, 0}))) == 0);
    REQUIRE(controller.add_animation(anim::animation_parameters(constant_pose("wave", {2, 4, 6}))
                                         .set_mask(anim::bone_mask(0.0f).set("LeftArm", 0.5f))) == 1);
    REQUIRE(controller.update(0.25f));
    // LeftArm: lerp((0,0,0), (2,4,6), 1 * 0.5) = (0 + 2*0.5, 0 + 4*0.5, 0 + 6*0.5) = (1, 2, 3).
    CHECK(rig.bone("LeftArm").position() == glm::vec3(1, 2, 3));
    // set() names one bone only: LeftForeArm has the default 0, the walk's (0, 0, 0).
    CHECK(rig.bone("LeftForeArm").position() == glm::vec3(0, 0, 0));
    CHECK(rig.bone("Hips").position() == glm::vec3(0, 0, 0));

    // Instance weight 0.5 times mask 0.5: lerp by 0.25, (2*0.25, 4*0.25, 6*0.25) = (0.5, 1, 1.5).
    auto p = *controller.get_animation_parameters(1);
    p.set_weight(0.5f);
    REQUIRE(controller.update_animation(1, p));
    REQUIRE(controller.update(0.0f));
    CHECK(rig.bone("LeftArm").position() == glm::vec3(0.5f, 1.0f, 1.5f));
    // A mask weight of 1 is exactly the unmasked blend: default 1 leaves Head at lerp by 0.5
    // = (1, 2, 3) once the mask is changed to default 1 (a mask change rebinds).
    p.set_mask(anim::bone_mask(1.0f).set("LeftArm", 0.5f));
    REQUIRE(controller.update_animation(1, p));
    REQUIRE(controller.update(0.0f));
    CHECK(rig.bone("Head").position() == glm::vec3(1, 2, 3));
    CHECK(rig.bone("LeftArm").position() == glm::vec3(0.5f, 1.0f, 1.5f));
}

TEST_CASE("mask: tracks changed while playing count at the next update, masked or not, then through a new plan") {
    // docs/resource.md, "Revisions and the sampling plan": the frame after a change samples
    // every track of the changed animation by itself, the following ones go through its new
    // plan (the 9 tracks with equal key times fill blocks of four), with the same values.
    mask_rig rig;
    anim::animation_controller controller(rig.scene, *rig.actor);
    const auto walk = constant_pose("walk", {0, 0, 0});
    const auto wave = constant_pose("wave", {2, 4, 6});
    REQUIRE(controller.add_animation(anim::animation_parameters(walk)) == 0);
    REQUIRE(controller.add_animation(
                anim::animation_parameters(wave).set_mask(anim::bone_mask(0.0f).set("LeftArm", 0.5f))) == 1);
    REQUIRE(controller.update(0.25f));
    CHECK(rig.bone("LeftArm").position() == glm::vec3(1, 2, 3));  // (2, 4, 6) * 0.5
    const float times[] = {0.0f, 1.0f};
    // The masked instance's LeftArm track moves to (4, 8, 12) at both keys.
    const glm::vec3 wave_keys[] = {{4, 8, 12}, {4, 8, 12}};
    REQUIRE(wave->add_transform_track("LeftArm", channel::position).set_position_keys(times, wave_keys));
    REQUIRE(controller.update(0.0f));
    // lerp((0, 0, 0), (4, 8, 12), 0.5) = (2, 4, 6); Hips (mask 0) keeps the walk's (0, 0, 0).
    CHECK(rig.bone("LeftArm").position() == glm::vec3(2, 4, 6));
    CHECK(rig.bone("Hips").position() == glm::vec3(0, 0, 0));
    REQUIRE(controller.update(0.0f));  // through the new plan
    CHECK(rig.bone("LeftArm").position() == glm::vec3(2, 4, 6));
    // The unmasked instance's Hips track moves to (8, 0, 0): Hips is the walk's alone (the
    // wave's mask is 0 there), LeftArm = lerp((0, 0, 0), (4, 8, 12), 0.5) as before.
    const glm::vec3 walk_keys[] = {{8, 0, 0}, {8, 0, 0}};
    REQUIRE(walk->add_transform_track("Hips", channel::position).set_position_keys(times, walk_keys));
    REQUIRE(controller.update(0.0f));
    CHECK(rig.bone("Hips").position() == glm::vec3(8, 0, 0));
    CHECK(rig.bone("LeftArm").position() == glm::vec3(2, 4, 6));
    CHECK(rig.bone("Head").position() == glm::vec3(0, 0, 0));
    REQUIRE(controller.update(0.0f));
    CHECK(rig.bone("Hips").position() == glm::vec3(8, 0, 0));
    CHECK(rig.bone("LeftArm").position() == glm::vec3(2, 4, 6));
}

TEST_CASE("mask: additive instances add only where the mask lets them, scaled by the mask") {
    mask_rig rig;
    anim::animation_controller controller(rig.scene, *rig.actor);
    REQUIRE(controller.add_animation(anim::animation_parameters(constant_pose("base", {1, 1, 1}))) == 0);
    auto lean = anim_test::empty_animation("lean");
    for (const char* bone : mask_bones) {
        auto& t = lean->add_transform_track(bone, channel::position);
        REQUIRE(t.add_key({0.0f, {0, 0, 0}}));
        REQUIRE(t.add_key({1.0f, {4, 8, 12}}));
    }
    REQUIRE(controller.add_animation(
                anim::animation_parameters(lean).set_additive().set_keep_on_completion().set_time(1.0f).set_mask(
                    anim::bone_mask(0.0f).set("LeftArm", 0.5f).set("Head", 1.0f))) == 1);
    REQUIRE(controller.update(0.0f));
    // LeftArm: (1,1,1) + ((4,8,12) - (0,0,0)) * 0.5 = (1+2, 1+4, 1+6) = (3, 5, 7).
    CHECK(rig.bone("LeftArm").position() == glm::vec3(3, 5, 7));
    // Head: mask 1, (1,1,1) + (4,8,12) = (5, 9, 13).
    CHECK(rig.bone("Head").position() == glm::vec3(5, 9, 13));
    // Everything else: mask 0, the base alone.
    CHECK(rig.bone("LeftForeArm").position() == glm::vec3(1, 1, 1));
    CHECK(rig.bone("Hips").position() == glm::vec3(1, 1, 1));
}

TEST_CASE("mask: entries apply in order, a later one overriding an earlier one on the bones both cover") {
    mask_rig rig;
    anim::animation_controller controller(rig.scene, *rig.actor);
    REQUIRE(controller.add_animation(anim::animation_parameters(constant_pose("walk", {0, 0, 0}))) == 0);
    const auto wave = constant_pose("wave", {2, 4, 6});
    REQUIRE(controller.add_animation(anim::animation_parameters(wave).set_mask(anim::bone_mask(0.0f)
                                                                                   .set_subtree("Spine1", 1.0f)
                                                                                   .set_subtree("LeftArm", 0.5f)
                                                                                   .set("LeftForeArm", 0.25f))) == 1);
    REQUIRE(controller.update(0.0f));
    // Spine1, RightArm, Head: 1 -> (2, 4, 6). LeftArm: 0.5 -> (1, 2, 3). LeftForeArm: the
    // subtree's 0.5, then its own 0.25 -> (2*0.25, 4*0.25, 6*0.25) = (0.5, 1, 1.5).
    // Hips, Spine, legs: the default 0 -> (0, 0, 0).
    CHECK(rig.bone("Spine1").position() == glm::vec3(2, 4, 6));
    CHECK(rig.bone("RightArm").position() == glm::vec3(2, 4, 6));
    CHECK(rig.bone("Head").position() == glm::vec3(2, 4, 6));
    CHECK(rig.bone("LeftArm").position() == glm::vec3(1, 2, 3));
    CHECK(rig.bone("LeftForeArm").position() == glm::vec3(0.5f, 1.0f, 1.5f));
    CHECK(rig.bone("Spine").position() == glm::vec3(0, 0, 0));
    CHECK(rig.bone("LeftLeg").position() == glm::vec3(0, 0, 0));

    // The other order: the Spine1 subtree comes last and covers LeftArm again -> 1 everywhere below.
    auto p = *controller.get_animation_parameters(1);
    p.set_mask(anim::bone_mask(0.0f).set_subtree("LeftArm", 0.5f).set_subtree("Spine1", 1.0f));
    REQUIRE(controller.update_animation(1, p));
    REQUIRE(controller.update(0.0f));
    CHECK(rig.bone("LeftArm").position() == glm::vec3(2, 4, 6));
    CHECK(rig.bone("LeftForeArm").position() == glm::vec3(2, 4, 6));
    CHECK(rig.bone("Spine").position() == glm::vec3(0, 0, 0));
}

TEST_CASE("mask: a layer mask multiplies the masks of the layer's instances") {
    mask_rig rig;
    anim::animation_controller controller(rig.scene, *rig.actor);
    REQUIRE(controller.add_animation(anim::animation_parameters(constant_pose("walk", {0, 0, 0}))) == 0);
    REQUIRE(controller.add_animation(anim::animation_parameters(constant_pose("wave", {2, 4, 6}))
                                         .set_layer(1)
                                         .set_mask(anim::bone_mask(1.0f).set("LeftArm", 0.5f))) == 1);
    REQUIRE(controller.set_layer_mask(1, anim::bone_mask(0.0f).set_subtree("Spine1", 0.5f)));
    REQUIRE(controller.layer_mask(1) != nullptr);
    CHECK(controller.layer_mask(0) == nullptr);
    REQUIRE(controller.update(0.0f));
    // LeftArm: 0.5 (instance) * 0.5 (layer) = 0.25 -> (0.5, 1, 1.5). RightArm: 1 * 0.5 ->
    // (1, 2, 3). Hips: 1 * 0 -> the walk's (0, 0, 0).
    CHECK(rig.bone("LeftArm").position() == glm::vec3(0.5f, 1.0f, 1.5f));
    CHECK(rig.bone("RightArm").position() == glm::vec3(1, 2, 3));
    CHECK(rig.bone("Hips").position() == glm::vec3(0, 0, 0));

    // Without the layer mask only the instance's remains: LeftArm 0.5 -> (1, 2, 3), Hips 1 -> (2, 4, 6).
    controller.clear_layer_mask(1);
    CHECK(controller.layer_mask(1) == nullptr);
    REQUIRE(controller.update(0.0f));
    CHECK(rig.bone("LeftArm").position() == glm::vec3(1, 2, 3));
    CHECK(rig.bone("Hips").position() == glm::vec3(2, 4, 6));

    // Moving the instance into a masked layer rebinds it: layer 2 masks everything to 0.
    REQUIRE(controller.set_layer_mask(2, anim::bone_mask(0.0f)));
    auto p = *controller.get_animation_parameters(1);
    p.set_layer(2);
    REQUIRE(controller.update_animation(1, p));
    REQUIRE(controller.update(0.0f));
    CHECK(rig.bone("RightArm").position() == glm::vec3(0, 0, 0));
    CHECK(rig.bone("LeftArm").position() == glm::vec3(0, 0, 0));
}

TEST_CASE("mask: an unknown bone name is reported once and its entry ignored; the others still apply") {
    mask_rig rig;
    anim::animation_controller controller(rig.scene, *rig.actor);
    std::vector<std::string> reported;
    controller.set_error_callback([&](const anim::status& s) { reported.push_back(s.message()); });
    REQUIRE(controller.add_animation(anim::animation_parameters(constant_pose("walk", {0, 0, 0}))) == 0);
    REQUIRE(controller.add_animation(anim::animation_parameters(constant_pose("wave", {2, 4, 6}))
                                         .set_mask(anim::bone_mask(0.0f).set("Tail", 1.0f).set("Head", 0.5f))) == 1);
    REQUIRE(controller.update(0.0f));
    REQUIRE(controller.update(0.0f));
    REQUIRE(controller.binding_errors().size() == 1);
    CHECK(controller.binding_errors()[0].code() == anim::errc::unresolved_binding);
    CHECK(controller.binding_errors()[0].message() ==
          "animation 'wave': mask bone 'Tail' not found; that entry of the mask is ignored");
    REQUIRE(reported.size() == 1);
    CHECK(reported[0] == controller.binding_errors()[0].message());
    CHECK(rig.bone("Head").position() == glm::vec3(1, 2, 3));  // 0 + 2*0.5, 4*0.5, 6*0.5
    CHECK(rig.bone("Hips").position() == glm::vec3(0, 0, 0));

    // A layer mask's unknown bone names the layer.
    REQUIRE(controller.set_layer_mask(0, anim::bone_mask().set("Wing", 0.5f)));
    REQUIRE(controller.update(0.0f));
    REQUIRE(controller.binding_errors().size() >= 2);
    CHECK(controller.binding_errors()[1].message() ==
          "layer 0 mask: mask bone 'Wing' not found; that entry of the mask is ignored");
}

TEST_CASE("mask: NaN, out-of-range weights and empty names are rejected and change nothing") {
    mask_rig rig;
    anim::animation_controller controller(rig.scene, *rig.actor);
    const auto walk = constant_pose("walk", {0, 0, 0});
    const float nan = std::numeric_limits<float>::quiet_NaN();

    CHECK(controller.add_animation(anim::animation_parameters(walk).set_mask(anim::bone_mask().set("LeftArm", 1.5f))) ==
          anim::npos);
    CHECK(controller.get_num_animations() == 0);
    CHECK(controller.last_error().code() == anim::errc::out_of_range);
    CHECK(controller.last_error().message() ==
          "add_animation: animation parameters of 'walk': bone mask: entry #0 "
          "('LeftArm'): weight 1.500000 is not a number in [0, 1]");

    CHECK(controller.add_animation(anim::animation_parameters(walk).set_mask(anim::bone_mask(nan))) == anim::npos);
    CHECK(controller.last_error().code() == anim::errc::non_finite);
    CHECK(contains(controller.last_error().message(), "bone mask: default weight"));
    CHECK(controller.add_animation(anim::animation_parameters(walk).set_mask(anim::bone_mask().set_subtree("", 1))) ==
          anim::npos);
    CHECK(controller.last_error().message() ==
          "add_animation: animation parameters of 'walk': bone mask: entry #0 has an empty bone name");
    CHECK(controller.get_num_animations() == 0);

    // update_animation with a bad mask keeps the old parameters.
    const anim::bone_mask good = anim::bone_mask(0.0f).set("Head", 0.5f);
    REQUIRE(controller.add_animation(anim::animation_parameters(walk).set_mask(good)) == 0);
    auto p = *controller.get_animation_parameters(0);
    p.set_mask(anim::bone_mask().set("Head", -0.25f));
    CHECK_FALSE(controller.update_animation(0, p));
    CHECK(controller.last_error().code() == anim::errc::out_of_range);
    REQUIRE(controller.get_animation_parameters(0)->mask);
    CHECK(*controller.get_animation_parameters(0)->mask == good);

    // set_layer_mask: rejected, the layer's mask stays as it was.
    REQUIRE(controller.set_layer_mask(3, good));
    const anim::status s = controller.set_layer_mask(3, anim::bone_mask().set("Head", nan));
    CHECK(s.code() == anim::errc::non_finite);
    CHECK(s.message() == "set_layer_mask: layer 3: bone mask: entry #0 ('Head'): weight nan is not a number in [0, 1]");
    REQUIRE(controller.layer_mask(3) != nullptr);
    CHECK(*controller.layer_mask(3) == good);
    CHECK_FALSE(controller.set_layer_mask(4, anim::bone_mask_ref{}));
    CHECK(controller.layer_mask(4) == nullptr);
}

TEST_CASE("mask: parameters compare, print and replicate the mask by content") {
    const auto walk = constant_pose("walk", {0, 0, 0});
    const auto a = anim::animation_parameters(walk).set_mask(anim::bone_mask(0.0f).set_subtree("Spine1", 0.5f));
    const auto b = anim::animation_parameters(walk).set_mask(anim::bone_mask(0.0f).set_subtree("Spine1", 0.5f));
    CHECK(a.mask.get() != b.mask.get());  // two masks ...
    CHECK(a == b);                        // ... equal by content
    CHECK(anim::identical(a, b));
    const auto c = anim::animation_parameters(walk).set_mask(anim::bone_mask(0.0f).set("Spine1", 0.5f));
    CHECK_FALSE(a == c);  // set is not set_subtree
    CHECK_FALSE(anim::identical(a, c));
    CHECK_FALSE(a == anim::animation_parameters(walk));
    std::ostringstream text;
    text << a;
    CHECK(contains(text.str(), "mask={default=0 subtree 'Spine1'=0.5}"));

    // replace_animations carries it and rebinds: the new mask takes effect at once.
    mask_rig rig;
    anim::animation_controller controller(rig.scene, *rig.actor);
    REQUIRE(controller.add_animation(anim::animation_parameters(constant_pose("base", {0, 0, 0}))) == 0);
    const auto wave = constant_pose("wave", {2, 4, 6});
    REQUIRE(controller.add_animation(anim::animation_parameters(wave)) == 1);
    REQUIRE(controller.update(0.0f));
    CHECK(rig.bone("Head").position() == glm::vec3(2, 4, 6));
    auto list = controller.get_all_animation_parameters();
    list[1].set_mask(anim::bone_mask(0.0f).set("Head", 0.5f));
    REQUIRE(controller.replace_animations(list, 0.0f, 0.0f));
    REQUIRE(controller.update(0.0f));
    CHECK(rig.bone("Head").position() == glm::vec3(1, 2, 3));
    CHECK(rig.bone("RightArm").position() == glm::vec3(0, 0, 0));
}

TEST_CASE("mask: update() allocates nothing in steady state with instance and layer masks") {
    mask_rig rig;
    anim::animation_controller controller(rig.scene, *rig.actor);
    REQUIRE(controller.add_animation(anim::animation_parameters(moving_pose("walk", 0.3f)).set_looped()) == 0);
    REQUIRE(controller.add_animation(
                anim::animation_parameters(moving_pose("wave", 1.1f)).set_looped().set_layer(1).set_mask(upper_body)) ==
            1);
    REQUIRE(controller.add_animation(anim::animation_parameters(moving_pose("lean", 0.7f))
                                         .set_looped()
                                         .set_additive()
                                         .set_layer(2)
                                         .set_mask(anim::bone_mask(0.0f).set("Spine", 0.5f))) == 2);
    REQUIRE(controller.set_layer_mask(1, anim::bone_mask().set_subtree("LeftArm", 0.5f)));
    for (int i = 0; i < 30; ++i) REQUIRE(controller.update(1.0f / 30.0f));  // warm-up

    anim_test::allocation_count() = 0;
    anim_test::counting_allocations() = true;
    bool ok = true;
    for (int i = 0; i < 300; ++i) ok = controller.update(1.0f / 30.0f).ok() && ok;
    anim_test::counting_allocations() = false;
    CHECK(ok);
    CHECK(anim_test::allocation_count().load() == 0);
}

TEST_CASE("mask: a snapshot round trip keeps the mask, in both forms, and the pose plays on the same") {
    const auto walk = moving_pose("walk", 0.3f);
    const auto wave = moving_pose("wave", 1.1f);
    const auto find = [&](const std::string& name) -> std::shared_ptr<const anim::animation> {
        if (name == "walk") return walk;
        if (name == "wave") return wave;
        return nullptr;
    };
    mask_rig source_rig;
    anim::animation_controller source(source_rig.scene, *source_rig.actor);
    REQUIRE(source.add_animation(anim::animation_parameters(walk).set_looped()) == 0);
    // Weights whose decimal forms are long (0.1f is 0.100000001490116...): the text form
    // must still restore their bits.
    const anim::bone_mask mask =
        anim::bone_mask(0.1f).set_subtree("Spine1", 0.7f).set("Left \"Arm\"; x", 0.3f).set("LeftArm", 1.0f / 3.0f);
    REQUIRE(source.add_animation(anim::animation_parameters(wave).set_looped().set_weight(0.75f).set_mask(mask)) == 1);
    REQUIRE(source.update(0.1f));

    for (const auto format : {anim::snapshot_format::binary, anim::snapshot_format::text}) {
        CAPTURE(static_cast<int>(format));
        const auto saved = anim::save_snapshot(source, format);
        REQUIRE_MESSAGE(saved, saved.error().message());
        mask_rig rig;
        anim::animation_controller restored(rig.scene, *rig.actor);
        REQUIRE(anim::load_snapshot(restored, *saved, find));
        const auto p = restored.get_animation_parameters(1);
        REQUIRE(p->mask);
        CHECK(*p->mask == mask);
        CHECK(p->mask->entries()[1].bone == "Left \"Arm\"; x");
        CHECK(anim::identical(*p, *source.get_animation_parameters(1)));
        CHECK_FALSE(restored.get_animation_parameters(0)->mask);
        // The unmasked instance stays unmasked; and both play on to the same bits.
        mask_rig copy_rig;
        anim::animation_controller copy(copy_rig.scene, *copy_rig.actor);
        REQUIRE(copy.replace_animations(source.get_all_animation_parameters(), 0.0f, 0.0f));
        for (int frame = 0; frame < 10; ++frame) {
            REQUIRE(copy.update(1.0f / 30.0f));
            REQUIRE(restored.update(1.0f / 30.0f));
            for (std::size_t b = 0; b < rig.bones.size(); ++b) CHECK(same_bits(*rig.bones[b], *copy_rig.bones[b]));
        }
    }
}

TEST_CASE("mask: snapshot text and binary masks are read exactly as written; broken masks are rejected") {
    const auto walk = constant_pose("walk", {0, 0, 0});
    const auto find = [&](const std::string& name) -> std::shared_ptr<const anim::animation> {
        return name == "walk" ? walk : nullptr;
    };
    // Version 2's sixteen keys; version 3 adds the sync keys (docs/sync.md) and the mask.
    const std::string v2_line =
        "animation=\"walk\" instance_index=0 layer=0 blend_mode=lerp start_bone=\"\" looped=false "
        "remove_on_completion=true remove_on_zero_weight=true time=0 time_min=0 time_max=1 speed=1 weight=1 "
        "target_weight=1 target_weight_delay=0 auto_fade_out_time=0 ";
    const std::string sync_keys = "ping_pong=false ping_pong_reversed=false sync_group=\"\"";
    const std::string line = v2_line + sync_keys + " ";
    const auto text = [&](const std::string& mask) {
        return "anim-snapshot 3 instances=1\n" + line + mask + "\nend\n";
    };
    {
        const auto read = anim::read_snapshot_text(text("mask=0;S\"Spine1\"=1;B\"LeftArm\"=0.5"), find);
        REQUIRE_MESSAGE(read, read.error().message());
        REQUIRE((*read)[0].mask);
        CHECK(*(*read)[0].mask == anim::bone_mask(0.0f).set_subtree("Spine1", 1.0f).set("LeftArm", 0.5f));
        // Written back: the same line.
        const auto again = anim::write_snapshot_text(*read);
        REQUIRE(again);
        // Written back: the keys in the writer's order (mask before the sync keys).
        CHECK(*again == "anim-snapshot 4 instances=1\n" + v2_line + "mask=0;S\"Spine1\"=1;B\"LeftArm\"=0.5 " +
                            sync_keys + "\nend\n");
    }
    const auto rejected = [&](const std::string& data) {
        const auto read = anim::read_snapshot_text(data, find);
        REQUIRE_FALSE(read);
        return read.error().message();
    };
    CHECK(rejected(text("mask=1.5")) ==
          "text snapshot: line 2: instance 0: animation parameters of 'walk': bone "
          "mask: default weight 1.500000 is not a number in [0, 1]");
    // `line` is 243 + 54 + 1 = 298 characters, so "mask=" starts in column 299: the X of
    // "mask=1;X" is in column 299 + 7 = 306 and the x of mask=1;B"Head"=x in 299 + 15 = 314.
    REQUIRE(v2_line.size() == 243);
    REQUIRE(line.size() == 298);
    CHECK(rejected(text("mask=1;X\"Head\"=1")) ==
          "text snapshot: line 2, column 306: expected S (subtree) or B (bone) in a mask entry");
    CHECK(rejected(text("mask=1;B\"Head\"=x")) ==
          "text snapshot: line 2, column 314: expected a mask weight, found 'x'");
    CHECK(rejected(text("")) == "text snapshot: line 2, column 299: missing key 'mask'");
    // Version 2 lines have no mask key, and may not have one.
    const std::string v2 = "anim-snapshot 2 instances=1\n" + v2_line + "\nend\n";
    const auto old = anim::read_snapshot_text(v2, find);
    REQUIRE_MESSAGE(old, old.error().message());
    CHECK_FALSE((*old)[0].mask);
    CHECK(rejected("anim-snapshot 2 instances=1\n" + v2_line + "mask=none\nend\n") ==
          "text snapshot: line 2, column 244: unknown key 'mask'");

    // Binary: the record of `walk` ends at byte 80 with the mask flag (76 in version 2, plus
    // the empty sync group's 4-byte length); then default weight, entry count, and per entry
    // name, weight, subtree flag.
    auto p = anim::animation_parameters(walk).set_mask(anim::bone_mask(0.5f).set_subtree("Hips", 0.25f));
    const auto binary = anim::write_snapshot_binary(std::vector<anim::animation_parameters>{p});
    REQUIRE(binary);
    // 0.5f = 0x3F000000, 0.25f = 0x3E800000, little-endian.
    const std::string mask_block = std::string("\x01", 1) + std::string("\x00\x00\x00\x3F", 4) +
                                   std::string("\x01\x00\x00\x00", 4) + std::string("\x04\x00\x00\x00", 4) + "Hips" +
                                   std::string("\x00\x00\x80\x3E", 4) + std::string("\x01", 1);
    // The instance list alone: the controller state flag 0 (version 4) ends the snapshot.
    REQUIRE(binary->size() == 80 + mask_block.size() + 1);
    CHECK(binary->substr(80) == mask_block + std::string("\x00", 1));
    const auto back = anim::read_snapshot_binary(*binary, find);
    REQUIRE_MESSAGE(back, back.error().message());
    CHECK(anim::identical((*back)[0], p));
    std::string broken = *binary;
    broken[80] = 2;
    const auto bad_flag = anim::read_snapshot_binary(broken, find);
    REQUIRE_FALSE(bad_flag);
    CHECK(bad_flag.error().message() == "binary snapshot: byte 80: instance 0: mask flag 2 is not 0 or 1");
    broken = *binary;
    broken[binary->size() - 3] = 0x7F;  // weight 0.25 -> 0x7F800000, infinity (before subtree and state flags)
    broken[binary->size() - 4] = static_cast<char>(0x80);
    const auto infinite = anim::read_snapshot_binary(broken, find);
    REQUIRE_FALSE(infinite);
    CHECK(infinite.error().message() ==
          "binary snapshot: byte 14: instance 0: animation parameters of 'walk': bone mask: entry #0 ('Hips'): weight "
          "inf is not a number in [0, 1]");
}

#ifdef ANIM_HAVE_ASSIMP

namespace {

// Model (one mesh whose bones are Hips and Spine)
//   Hips
//     Spine
//   Prop
struct mask_assimp_model {
    std::unique_ptr<aiScene> scene = std::make_unique<aiScene>();
    aiNode* model = new aiNode("Model");
    aiNode* hips = new aiNode("Hips");
    aiNode* spine = new aiNode("Spine");
    aiNode* prop = new aiNode("Prop");
    aiMesh* mesh = new aiMesh;

    mask_assimp_model() {
        scene->mRootNode = model;
        aiNode* top[2] = {hips, prop};
        model->addChildren(2, top);
        hips->addChildren(1, &spine);
        scene->mNumMeshes = 1;
        scene->mMeshes = new aiMesh* [1] { mesh };
        model->mNumMeshes = 1;
        model->mMeshes = new unsigned[1]{0};
        mesh->mNumBones = 2;
        mesh->mBones = new aiBone* [2] { new aiBone, new aiBone };
        mesh->mBones[0]->mName = aiString("Hips");
        mesh->mBones[1]->mName = aiString("Spine");
    }
};

aiVector3D translation_of(const aiNode* n) {
    return {n->mTransformation.a4, n->mTransformation.b4, n->mTransformation.c4};
}

struct deferred_mask_bones : anim::default_policies {
    static constexpr bool defer_bone_evaluation = true;
};

}  // namespace

TEST_CASE("mask: through the assimp adapter, on bones (evaluate_bones) and plain nodes (update)") {
    mask_assimp_model m;
    anim::assimp_adapter adapter(*m.scene);
    const auto pose = [](const char* name, glm::vec3 p) {
        auto a = anim_test::empty_animation(name);
        for (const char* track : {"Hips", "Spine", "Prop"})
            REQUIRE(a->add_transform_track(track, channel::position).add_key({0.0f, p}));
        return a;
    };
    anim::basic_animation_controller<anim::assimp_adapter, deferred_mask_bones> controller(adapter, m.model);
    REQUIRE(controller.add_animation(anim::animation_parameters(pose("base", {0, 0, 0}))) == 0);
    REQUIRE(controller.add_animation(anim::animation_parameters(pose("wave", {2, 4, 6}))
                                         .set_mask(anim::bone_mask(0.0f).set_subtree("Spine", 0.5f))) == 1);
    REQUIRE(controller.set_layer_mask(0, anim::bone_mask().set("Prop", 0.25f)));
    REQUIRE(controller.update(0.0f));
    controller.evaluate_bones();
    // Spine: 0.5 (instance) * 1 (layer default) -> (2*0.5, 4*0.5, 6*0.5) = (1, 2, 3).
    CHECK(translation_of(m.spine) == aiVector3D(1, 2, 3));
    // Hips: instance default 0 -> the base's (0, 0, 0).
    CHECK(translation_of(m.hips) == aiVector3D(0, 0, 0));
    // Prop, a plain node: instance default 0 times the layer's 0.25 = 0 -> (0, 0, 0).
    CHECK(translation_of(m.prop) == aiVector3D(0, 0, 0));
    // Without the instance mask the layer's 0.25 is left on Prop: (0.5, 1, 1.5); bones at 1.
    auto p = *controller.get_animation_parameters(1);
    REQUIRE(controller.update_animation(1, p.clear_mask()));
    REQUIRE(controller.update(0.0f));
    controller.evaluate_bones();
    CHECK(translation_of(m.prop) == aiVector3D(0.5f, 1.0f, 1.5f));
    CHECK(translation_of(m.spine) == aiVector3D(2, 4, 6));
    CHECK(controller.binding_errors().empty());
}

#endif  // ANIM_HAVE_ASSIMP

#ifdef ANIM_HAVE_OSG

TEST_CASE("mask: through the OpenSceneGraph adapter, on transform nodes") {
    // World
    //   Actor (PositionAttitudeTransform)
    //     Spine (PositionAttitudeTransform)
    //       Arm (MatrixTransform)
    //     Leg (PositionAttitudeTransform)
    osg::ref_ptr<osg::Group> world = new osg::Group;
    osg::ref_ptr<osg::PositionAttitudeTransform> actor = new osg::PositionAttitudeTransform;
    osg::ref_ptr<osg::PositionAttitudeTransform> spine = new osg::PositionAttitudeTransform;
    osg::ref_ptr<osg::MatrixTransform> arm = new osg::MatrixTransform;
    osg::ref_ptr<osg::PositionAttitudeTransform> leg = new osg::PositionAttitudeTransform;
    world->setName("World");
    actor->setName("Actor");
    spine->setName("Spine");
    arm->setName("Arm");
    leg->setName("Leg");
    world->addChild(actor);
    actor->addChild(spine);
    spine->addChild(arm);
    actor->addChild(leg);

    const auto pose = [](const char* name, glm::vec3 p) {
        auto a = anim_test::empty_animation(name);
        for (const char* track : {"Spine", "Arm", "Leg"})
            REQUIRE(a->add_transform_track(track, channel::position).add_key({0.0f, p}));
        return a;
    };
    anim::osg_adapter adapter(*world);
    anim::basic_animation_controller<anim::osg_adapter> controller(adapter, actor.get());
    REQUIRE(controller.add_animation(anim::animation_parameters(pose("base", {0, 0, 0}))) == 0);
    REQUIRE(controller.add_animation(
                anim::animation_parameters(pose("wave", {2, 4, 6}))
                    .set_mask(anim::bone_mask(0.0f).set_subtree("Spine", 1.0f).set("Arm", 0.5f))) == 1);
    REQUIRE(controller.update(0.0f));
    CHECK(spine->getPosition() == osg::Vec3d(2, 4, 6));         // subtree weight 1
    CHECK(arm->getMatrix().getTrans() == osg::Vec3d(1, 2, 3));  // its own 0.5: (2, 4, 6) * 0.5
    CHECK(leg->getPosition() == osg::Vec3d(0, 0, 0));           // default 0: the base
    CHECK(controller.binding_errors().empty());
}

#endif  // ANIM_HAVE_OSG
