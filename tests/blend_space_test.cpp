// 1D and 2D blend spaces (docs/blend_spaces.md): the weight maths alone, then the blend spaces
// driving a controller through its public calls, on the embedded scene and the assimp adapter.
// Every expected figure is worked out by hand in the comment next to it.

#include <anim/anim.hpp>
#include <anim/blend/blend_space_1d.hpp>
#include <anim/blend/blend_space_2d.hpp>
#include <anim/blend/blend_weights.hpp>
#include <doctest/doctest.h>

#include "allocation_counter.hpp"
#include "test_support.hpp"

#ifdef ANIM_HAVE_ASSIMP
#include <anim/scene/adapters/assimp_adapter.hpp>
#endif
#ifdef ANIM_HAVE_OSG
#include <anim/scene/adapters/osg_adapter.hpp>
#endif

#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace {

using space_1d = anim::blend_space_1d<anim::animation_controller>;
using space_2d = anim::blend_space_2d<anim::animation_controller>;

constexpr float nan_value = std::numeric_limits<float>::quiet_NaN();

bool mentions(const anim::status& s, const char* part) { return s.message().find(part) != std::string::npos; }

std::array<float, 3> weights_1d(const std::array<float, 3>& positions, float x) {
    std::array<float, 3> out{};
    anim::blend_weights_1d(positions, x, out);
    return out;
}

// The 2D test layout: idle at (0,0), forward at (0,1), right at (1,0), left at (-1,0).
const std::array<glm::vec2, 4> layout{glm::vec2(0, 0), glm::vec2(0, 1), glm::vec2(1, 0), glm::vec2(-1, 0)};

std::array<float, 4> weights_2d(glm::vec2 p) {
    std::array<float, 4> out{};
    anim::gradient_band_weights(layout, p, out);
    return out;
}

glm::vec3 position_of(const anim::scene_node& node) { return node.position(); }

}  // namespace

TEST_CASE("blend_weights_1d: the two neighbours share the weight linearly; the parameter is clamped") {
    const std::array<float, 3> speeds{0.0f, 1.5f, 4.0f};
    // 0.75 lies between 0 and 1.5: f = (0.75 - 0) / (1.5 - 0) = 0.5 -> (1 - 0.5, 0.5, 0).
    CHECK(weights_1d(speeds, 0.75f) == std::array<float, 3>{0.5f, 0.5f, 0.0f});
    // 2.75 lies between 1.5 and 4: f = (2.75 - 1.5) / (4 - 1.5) = 1.25 / 2.5 = 0.5.
    CHECK(weights_1d(speeds, 2.75f) == std::array<float, 3>{0.0f, 0.5f, 0.5f});
    // 3.5: f = (3.5 - 1.5) / 2.5 = 0.8 -> (0, 0.2, 0.8) up to float rounding of 0.8.
    const auto w = weights_1d(speeds, 3.5f);
    CHECK(w[0] == 0.0f);
    CHECK(w[1] == doctest::Approx(0.2f).epsilon(1e-6));
    CHECK(w[2] == doctest::Approx(0.8f).epsilon(1e-6));
    CHECK(w[1] + w[2] == doctest::Approx(1.0f).epsilon(1e-7));
    // Clamped: -1 counts as 0, 9 as 4; exactly on a sample, that sample alone.
    CHECK(weights_1d(speeds, -1.0f) == std::array<float, 3>{1.0f, 0.0f, 0.0f});
    CHECK(weights_1d(speeds, 9.0f) == std::array<float, 3>{0.0f, 0.0f, 1.0f});
    CHECK(weights_1d(speeds, 1.5f) == std::array<float, 3>{0.0f, 1.0f, 0.0f});
    // Any order: the same samples listed as 4, 0, 1.5 give the same weights, listed that way.
    CHECK(weights_1d({4.0f, 0.0f, 1.5f}, 0.75f) == std::array<float, 3>{0.0f, 0.5f, 0.5f});
}

TEST_CASE("gradient_band_weights: hand-worked points of the idle/forward/right/left layout") {
    // h_ij = 1 - dot(p - p_i, p_j - p_i) / |p_j - p_i|^2, influence_i = min_j clamp(h_ij, 0, 1).
    // p = (0.5, 0.5):
    //   idle  (0,0):  p-pi=(.5,.5)   fwd d=(0,1): 1-.5=.5; right d=(1,0): .5; left d=(-1,0): 1+.5 -> 1. min .5
    //   fwd   (0,1):  p-pi=(.5,-.5)  idle d=(0,-1): .5; right d=(1,-1): 1-1/2=.5; left d=(-1,-1): 1-0 = 1. min .5
    //   right (1,0):  p-pi=(-.5,.5)  idle d=(-1,0): .5; fwd d=(-1,1): 1-1/2=.5; left d=(-2,0): 1-1/4=.75. min .5
    //   left  (-1,0): p-pi=(1.5,.5)  idle d=(1,0): 1-1.5 -> 0.
    //   sum 1.5 -> (1/3, 1/3, 1/3, 0).
    auto w = weights_2d({0.5f, 0.5f});
    CHECK(w[0] == doctest::Approx(1.0f / 3.0f).epsilon(1e-6));
    CHECK(w[1] == doctest::Approx(1.0f / 3.0f).epsilon(1e-6));
    CHECK(w[2] == doctest::Approx(1.0f / 3.0f).epsilon(1e-6));
    CHECK(w[3] == 0.0f);
    // p = (0.25, 0.25):
    //   idle:  p-pi=(.25,.25)   fwd: 1-.25=.75; right: .75; left: 1+.25 -> 1. min .75
    //   fwd:   p-pi=(.25,-.75)  idle d=(0,-1): 1-.75=.25; right d=(1,-1): 1-1/2=.5; left d=(-1,-1): 1-.5/2=.75. min .25
    //   right: p-pi=(-.75,.25)  idle d=(-1,0): .25; fwd d=(-1,1): 1-1/2=.5; left d=(-2,0): 1-1.5/4=.625. min .25
    //   left:  p-pi=(1.25,.25)  idle d=(1,0): 1-1.25 -> 0.
    //   sum 1.25 -> (.6, .2, .2, 0).
    w = weights_2d({0.25f, 0.25f});
    CHECK(w[0] == doctest::Approx(0.6f).epsilon(1e-6));
    CHECK(w[1] == doctest::Approx(0.2f).epsilon(1e-6));
    CHECK(w[2] == doctest::Approx(0.2f).epsilon(1e-6));
    CHECK(w[3] == 0.0f);
    // p = (0, 0.5), halfway to forward:
    //   idle: fwd 1-.5=.5; right 1-0=1; left 1. min .5
    //   fwd:  p-pi=(0,-.5) idle .5; right d=(1,-1): 1-.5/2=.75; left d=(-1,-1): .75. min .5
    //   right: p-pi=(-1,.5) idle d=(-1,0): 1-1=0.  left likewise 0.  sum 1 -> (.5, .5, 0, 0), exact.
    CHECK(weights_2d({0.0f, 0.5f}) == std::array<float, 4>{0.5f, 0.5f, 0.0f, 0.0f});
    // On a sample: that sample alone (every other sample has h = 1 - |d|^2/|d|^2 = 0 toward it).
    CHECK(weights_2d({1.0f, 0.0f}) == std::array<float, 4>{0.0f, 0.0f, 1.0f, 0.0f});
    CHECK(weights_2d({0.0f, 0.0f}) == std::array<float, 4>{1.0f, 0.0f, 0.0f, 0.0f});
    // Outside the samples, (2, 0): right's h toward idle is 1-(1*-1)/1 = 2 -> 1, toward fwd
    // 1-(-1)/2 -> 1, toward left 1-(-2)/4 -> 1; idle's toward right is 1-2 -> 0, fwd's toward
    // right 1-(2*1+(-1)*(-1))/2 -> 0, left's toward right 1-(3*2)/4 -> 0. Right alone.
    CHECK(weights_2d({2.0f, 0.0f}) == std::array<float, 4>{0.0f, 0.0f, 1.0f, 0.0f});
    // Behind idle, (0, -1): idle's h toward fwd 1-(-1)/1 -> 1, right 1-0 = 1, left 1 -> 1;
    // fwd toward idle 1-(0*0+(-2)(-1))/1 -> 0; right toward idle 1-((-1)(-1)+(-1)*0)/1 = 0;
    // left likewise 0. Idle alone.
    CHECK(weights_2d({0.0f, -1.0f}) == std::array<float, 4>{1.0f, 0.0f, 0.0f, 0.0f});
}

TEST_CASE("gradient_band_weights: weights are never negative and sum to 1 across the plane") {
    for (int ix = -8; ix <= 8; ++ix)
        for (int iy = -8; iy <= 8; ++iy) {
            const glm::vec2 p(static_cast<float>(ix) * 0.25f, static_cast<float>(iy) * 0.25f);
            const auto w = weights_2d(p);
            float sum = 0.0f;
            for (float v : w) {
                CHECK(v >= 0.0f);
                sum += v;
            }
            CHECK(sum == doctest::Approx(1.0f).epsilon(1e-6));
        }
}

TEST_CASE("sequential_lerp_weights: instance weights whose one-after-another blend is the weighted sum") {
    // (1/3, 1/3, 1/3): 1/3 / 1/3 = 1, 1/3 / 2/3 = 1/2, 1/3 / 1 = 1/3. Blending values a, b, c in
    // that order: a, then a + (b - a)/2 = (a + b)/2, then (a + b)/2 * 2/3 + c/3 = (a + b + c)/3.
    std::array<float, 3> out{};
    anim::sequential_lerp_weights(std::array<float, 3>{1.0f / 3, 1.0f / 3, 1.0f / 3}, out);
    CHECK(out[0] == 1.0f);
    CHECK(out[1] == doctest::Approx(0.5f).epsilon(1e-6));
    CHECK(out[2] == doctest::Approx(1.0f / 3).epsilon(1e-6));
    // (0, 0.5, 0.5): 0 while the sum is 0, then .5/.5 = 1, then .5/1 = .5.
    anim::sequential_lerp_weights(std::array<float, 3>{0.0f, 0.5f, 0.5f}, out);
    CHECK(out == std::array<float, 3>{0.0f, 1.0f, 0.5f});
}

TEST_CASE("blend space positions are checked: too few, duplicates, not finite") {
    const std::string who = "here";
    auto s = anim::check_blend_positions_1d(std::array<float, 1>{1.0f}, who);
    CHECK(s.code() == anim::errc::invalid_argument);
    CHECK(s.message() == "here: a 1D blend space needs at least 2 samples, it has 1");
    s = anim::check_blend_positions_1d(std::array<float, 3>{0.0f, 1.5f, 0.0f}, who);
    CHECK(s.message() == "here: samples 0 and 2 have the same position 0.000000");
    s = anim::check_blend_positions_1d(std::array<float, 2>{0.0f, nan_value}, who);
    CHECK(s.code() == anim::errc::non_finite);
    CHECK(s.message() == "here: the position of sample 1 is not finite");
    CHECK(anim::check_blend_positions_1d(std::array<float, 2>{1.0f, 0.0f}, who));

    s = anim::check_blend_positions_2d(std::array<glm::vec2, 2>{glm::vec2(0, 0), glm::vec2(1, 0)}, who);
    CHECK(s.message() == "here: a 2D blend space needs at least 3 samples, it has 2");
    s = anim::check_blend_positions_2d(std::array<glm::vec2, 3>{glm::vec2(0, 0), glm::vec2(1, 0), glm::vec2(1, 0)},
                                       who);
    CHECK(s.message() == "here: samples 1 and 2 have the same position (1.000000, 0.000000)");
    s = anim::check_blend_positions_2d(
        std::array<glm::vec2, 3>{glm::vec2(0, 0), glm::vec2(1, 0), glm::vec2(0, INFINITY)}, who);
    CHECK(s.code() == anim::errc::non_finite);
    // Three points on one line are fine: gradient bands need no triangle.
    CHECK(anim::check_blend_positions_2d(std::array<glm::vec2, 3>{glm::vec2(0, 0), glm::vec2(1, 0), glm::vec2(2, 0)},
                                         who));
}

TEST_CASE("blend_space_1d on a controller: the pose is the hand blend of the two neighbouring clips") {
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    // Each clip holds the actor at one x: idle 0, walk 2, run 6.
    auto idle = anim_test::constant_position("idle", {0, 0, 0});
    auto walk = anim_test::constant_position("walk", {2, 0, 0}, 2.0f);
    auto run = anim_test::constant_position("run", {6, 0, 0}, 0.5f);
    anim::animation_controller controller(scene, actor);
    space_1d locomotion("locomotion");
    REQUIRE(locomotion.set_samples({{idle, 0.0f}, {walk, 1.5f}, {run, 4.0f}}));
    REQUIRE(locomotion.start(controller, 0.75f));
    REQUIRE(controller.get_num_animations() == 3);
    for (std::size_t i = 0; i < 3; ++i) {
        const auto p = controller.get_animation_parameters(i);
        CHECK(p.looped);
        CHECK(!p.remove_on_zero_weight);
        CHECK(p.animation() == locomotion.clip(i));
    }
    CHECK(std::vector<float>(locomotion.weights().begin(), locomotion.weights().end()) ==
          std::vector<float>{0.5f, 0.5f, 0.0f});
    REQUIRE(controller.update(0.0f));
    // 0.5 * 0 + 0.5 * 2 = 1.
    CHECK(position_of(actor) == glm::vec3(1, 0, 0));

    // 2.75 -> (0, .5, .5): 0.5 * 2 + 0.5 * 6 = 4. The instance weights are (0, 1, .5):
    // walk sets x = 2, run moves it halfway to 6.
    REQUIRE(locomotion.set_parameter(controller, 2.75f));
    CHECK(controller.get_animation_parameters(0).weight == 0.0f);
    CHECK(controller.get_animation_parameters(1).weight == 1.0f);
    CHECK(controller.get_animation_parameters(2).weight == 0.5f);
    REQUIRE(controller.update(0.1f));
    CHECK(position_of(actor) == glm::vec3(4, 0, 0));
    CHECK(locomotion.parameter() == 2.75f);

    // Clamped: 9 -> run alone (x = 6); -1 -> idle alone (x = 0).
    REQUIRE(locomotion.set_parameter(controller, 9.0f));
    REQUIRE(controller.update(0.1f));
    CHECK(position_of(actor) == glm::vec3(6, 0, 0));
    REQUIRE(locomotion.set_parameter(controller, -1.0f));
    REQUIRE(controller.update(0.1f));
    CHECK(position_of(actor) == glm::vec3(0, 0, 0));
    CHECK(controller.get_num_animations() == 3);  // zero-weight clips stay, ready to come back

    REQUIRE(locomotion.stop(controller));
    REQUIRE(controller.update(0.0f));
    CHECK(controller.get_num_animations() == 0);
    CHECK(!locomotion.started());
}

TEST_CASE("blend_space_1d: a fade-in keeps its end while the parameter moves; set_parameter can smooth") {
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    auto idle = anim_test::constant_position("idle", {0, 0, 0});
    auto walk = anim_test::constant_position("walk", {2, 0, 0});
    anim::animation_controller controller(scene, actor);
    space_1d s;
    REQUIRE(s.set_samples({{idle, 0.0f}, {walk, 1.0f}}));
    // Parameter 1 -> (0, 1); instance weights (0, 1) reached over 1 s from 0.
    REQUIRE(s.start(controller, 1.0f, 0, 1.0f));
    CHECK(controller.get_animation_parameters(1).weight == 0.0f);
    CHECK(controller.get_animation_parameters(1).target_weight == 1.0f);
    CHECK(controller.get_animation_parameters(1).target_weight_delay == 1.0f);
    REQUIRE(controller.update(0.25f));
    // 0.25 s of 1 s: walk's weight 0 + (1 - 0) * 0.25 = 0.25, 0.75 s left.
    CHECK(controller.get_animation_parameters(1).weight == 0.25f);
    // Parameter 0.5 -> (.5, .5) -> instance weights (1, .5); the running fade keeps its 0.75 s.
    REQUIRE(s.set_parameter(controller, 0.5f));
    CHECK(controller.get_animation_parameters(1).target_weight == 0.5f);
    CHECK(controller.get_animation_parameters(1).target_weight_delay == 0.75f);
    CHECK(controller.get_animation_parameters(0).target_weight_delay == 0.75f);
    REQUIRE(controller.update(0.75f));
    CHECK(controller.get_animation_parameters(1).weight == 0.5f);
    CHECK(controller.get_animation_parameters(0).weight == 1.0f);
    // With a smoothing time: the targets move over 0.5 s.
    REQUIRE(s.set_parameter(controller, 1.0f, 0.5f));
    CHECK(controller.get_animation_parameters(1).target_weight == 1.0f);
    CHECK(controller.get_animation_parameters(1).target_weight_delay == 0.5f);
}

TEST_CASE("blend_space_2d on a controller: three clips blended as the weighted sum, by hand") {
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    auto idle = anim_test::constant_position("idle", {0, 0, 0});
    auto forward = anim_test::constant_position("forward", {0, 0, 3});
    auto right = anim_test::constant_position("right", {3, 0, 0});
    auto left = anim_test::constant_position("left", {-3, 0, 0});
    anim::animation_controller controller(scene, actor);
    space_2d strafe("strafe");
    REQUIRE(strafe.set_samples({{idle, {0, 0}}, {forward, {0, 1}}, {right, {1, 0}}, {left, {-1, 0}}}));
    // (0.5, 0.5) -> (1/3, 1/3, 1/3, 0) (see the weights test): (0 + 0 + 3)/3 = 1 in x,
    // (0 + 3 + 0)/3 = 1 in z.
    REQUIRE(strafe.start(controller, {0.5f, 0.5f}));
    REQUIRE(controller.update(0.0f));
    CHECK(position_of(actor).x == doctest::Approx(1.0f).epsilon(1e-6));
    CHECK(position_of(actor).y == 0.0f);
    CHECK(position_of(actor).z == doctest::Approx(1.0f).epsilon(1e-6));
    float sum = 0.0f;
    for (float w : strafe.weights()) sum += w;
    CHECK(sum == doctest::Approx(1.0f).epsilon(1e-6));
    // (0.25, 0.25) -> (.6, .2, .2, 0): x = .2 * 3 = .6, z = .2 * 3 = .6.
    REQUIRE(strafe.set_parameter(controller, {0.25f, 0.25f}));
    REQUIRE(controller.update(0.0f));
    CHECK(position_of(actor).x == doctest::Approx(0.6f).epsilon(1e-6));
    CHECK(position_of(actor).z == doctest::Approx(0.6f).epsilon(1e-6));
    // (0, 0.5) -> (.5, .5, 0, 0): z = 1.5, exactly (instance weights 1, .5).
    REQUIRE(strafe.set_parameter(controller, {0.0f, 0.5f}));
    REQUIRE(controller.update(0.0f));
    CHECK(position_of(actor) == glm::vec3(0, 0, 1.5f));
    // Outside the samples, (-4, 0) -> left alone.
    REQUIRE(strafe.set_parameter(controller, {-4.0f, 0.0f}));
    REQUIRE(controller.update(0.0f));
    CHECK(position_of(actor) == glm::vec3(-3, 0, 0));
}

TEST_CASE("blend_space_2d over a lower layer: the blend space as a whole overrides it") {
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    auto base = anim_test::constant_position("base", {10, 10, 10});
    auto a = anim_test::constant_position("a", {0, 0, 0});
    auto b = anim_test::constant_position("b", {4, 0, 0});
    auto c = anim_test::constant_position("c", {0, 4, 0});
    anim::animation_controller controller(scene, actor);
    REQUIRE(controller.play_new(anim::animation_parameters(base).set_looped()) == 0);
    space_2d s;
    REQUIRE(s.set_samples({{a, {0, 0}}, {b, {1, 0}}, {c, {0, 1}}}));
    // (0.5, 0): a: toward b 1-.5 = .5, toward c 1; b: toward a 1-.5=.5, toward c d=(-1,1),
    // p-pb=(-.5,0): 1-.5/2=.75; c: toward a p-pc=(.5,-1), d=(0,-1): 1-1 = 0. -> (.5, .5, 0).
    // Layer 1 over base: a's instance weight is 1 (sets x = 0, hiding base), b's .5 -> x = 2.
    REQUIRE(s.start(controller, {0.5f, 0.0f}, 1));
    REQUIRE(controller.update(0.0f));
    CHECK(position_of(actor) == glm::vec3(2, 0, 0));
}

TEST_CASE("blend spaces reject bad input with an error naming the call, and change nothing") {
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    auto idle = anim_test::constant_position("idle", {0, 0, 0});
    auto walk = anim_test::constant_position("walk", {2, 0, 0});
    anim::animation_controller controller(scene, actor);
    std::vector<std::string> reported;
    controller.set_error_callback([&](const anim::status& s) { reported.push_back(s.message()); });
    space_1d s("loco");

    // Before samples: nothing to start.
    auto st = s.start(controller, 0.0f);
    CHECK(st.code() == anim::errc::invalid_state);
    CHECK(st.message() == "blend_space_1d 'loco': start: has no samples (set_samples first)");
    CHECK(s.set_samples({{idle, 0.0f}}).message() ==
          "blend_space_1d 'loco': set_samples: a 1D blend space needs at least 2 samples, it has 1");
    CHECK(s.set_samples({{idle, 0.0f}, {nullptr, 1.0f}}).message() ==
          "blend_space_1d 'loco': set_samples: the clip of sample 1 is null");
    CHECK(s.set_samples({{idle, 0.0f}, {idle, 1.0f}}).message() ==
          "blend_space_1d 'loco': set_samples: samples 0 and 1 play the same clip 'idle' (each clip can hold one "
          "place only)");
    CHECK(s.set_samples({{idle, 1.0f}, {walk, 1.0f}}).message() ==
          "blend_space_1d 'loco': set_samples: samples 0 and 1 have the same position 1.000000");
    CHECK(s.size() == 0);  // none of those changed anything

    REQUIRE(s.set_samples({{idle, 0.0f}, {walk, 1.0f}}));
    st = s.set_parameter(controller, 0.5f);
    CHECK(st.message() == "blend_space_1d 'loco': set_parameter: not started (start first)");
    st = s.start(controller, nan_value);
    CHECK(st.code() == anim::errc::non_finite);
    CHECK(st.message() == "blend_space_1d 'loco': start: parameter is not finite");
    CHECK(s.start(controller, 0.0f, 0, -1.0f).message() ==
          "blend_space_1d 'loco': start: fade time -1.000000 is negative");
    CHECK(controller.get_num_animations() == 0);

    REQUIRE(s.start(controller, 0.25f));
    CHECK(s.start(controller, 0.25f).message() == "blend_space_1d 'loco': start: already started (stop first)");
    CHECK(s.set_samples({{idle, 0.0f}, {walk, 2.0f}}).code() == anim::errc::invalid_state);
    const auto before = controller.get_all_animation_parameters();
    st = s.set_parameter(controller, nan_value);
    CHECK(st.message() == "blend_space_1d 'loco': set_parameter: parameter is not finite");
    CHECK(s.set_parameter(controller, 0.5f, INFINITY).message() ==
          "blend_space_1d 'loco': set_parameter: fade time is not finite");
    CHECK(controller.get_all_animation_parameters() == before);
    CHECK(s.parameter() == 0.25f);

    // Another instance of one of its clips played later: the blend space no longer owns the
    // last instance of that clip, so it refuses rather than drive someone else's instance.
    REQUIRE(controller.play_new(anim::animation_parameters(walk).set_layer(3)) == 2);
    const auto with_other = controller.get_all_animation_parameters();
    st = s.set_parameter(controller, 0.5f);
    CHECK(st.code() == anim::errc::invalid_state);
    CHECK(mentions(st, "another instance of clip 'walk' was added after the blend space started"));
    CHECK(controller.get_all_animation_parameters() == with_other);
    REQUIRE(controller.remove_animation(2));
    // Removed behind its back: reported, nothing changed.
    REQUIRE(controller.remove_animation(0));
    const auto without_idle = controller.get_all_animation_parameters();
    st = s.set_parameter(controller, 0.5f);
    CHECK(st.message() == "blend_space_1d 'loco': set_parameter: clip 'idle' no longer plays (stopped or removed)");
    CHECK(controller.get_all_animation_parameters() == without_idle);
    CHECK(controller.last_error().message() == st.message());  // reported like the controller's own errors
    CHECK(!reported.empty());
    CHECK(reported.back() == st.message());

    space_2d flat("flat");
    CHECK(flat.set_samples({{idle, {0, 0}}, {walk, {1, 0}}}).message() ==
          "blend_space_2d 'flat': set_samples: a 2D blend space needs at least 3 samples, it has 2");
    auto run = anim_test::constant_position("run", {6, 0, 0});
    REQUIRE(flat.set_samples({{idle, {0, 0}}, {walk, {1, 0}}, {run, {0, 1}}}));
    CHECK(flat.start(controller, {0.0f, nan_value}).message() ==
          "blend_space_2d 'flat': start: parameter is not finite");
}

TEST_CASE("blend spaces: start on a detached controller fails and adds nothing") {
    anim::scene scene;
    auto idle = anim_test::constant_position("idle", {0, 0, 0});
    auto walk = anim_test::constant_position("walk", {2, 0, 0});
    anim::animation_controller controller(anim::embedded_adapter(scene), nullptr);
    space_1d s("loco");
    REQUIRE(s.set_samples({{idle, 0.0f}, {walk, 1.0f}}));
    const auto st = s.start(controller, 0.5f);
    CHECK(!st);
    CHECK(mentions(st, "blend_space_1d 'loco': start: clip 'idle': "));
    CHECK(controller.get_num_animations() == 0);
    CHECK(!s.started());
}

TEST_CASE("blend spaces: set_parameter and update allocate nothing per frame") {
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    auto idle = anim_test::line_animation("idle", 1.0f, {0, 1, 0});
    auto walk = anim_test::line_animation("walk", 1.2f, {2, 0, 0});
    auto run = anim_test::line_animation("run", 0.8f, {6, 0, 0});
    auto left = anim_test::line_animation("left", 1.0f, {-3, 0, 0});
    anim::animation_controller controller(scene, actor);
    space_1d line;
    REQUIRE(line.set_samples({{idle, 0.0f}, {walk, 1.5f}, {run, 4.0f}}));
    space_2d plane;
    REQUIRE(plane.set_samples({{idle, {0, 0}}, {walk, {0, 1}}, {run, {1, 0}}, {left, {-1, 0}}}));
    REQUIRE(line.start(controller, 0.0f));
    for (int i = 0; i < 10; ++i) {  // warm-up: capacities settle
        REQUIRE(line.set_parameter(controller, static_cast<float>(i) * 0.4f));
        REQUIRE(controller.update(1.0f / 30.0f));
    }
    anim_test::allocation_count() = 0;
    anim_test::counting_allocations() = true;
    bool ok = true;
    for (int i = 0; i < 300; ++i) {
        ok = line.set_parameter(controller, static_cast<float>(i % 50) * 0.1f - 0.5f, i % 2 ? 0.1f : 0.0f).ok() && ok;
        ok = controller.update(1.0f / 30.0f).ok() && ok;
    }
    anim_test::counting_allocations() = false;
    CHECK(ok);
    CHECK(anim_test::allocation_count().load() == 0);

    REQUIRE(line.stop(controller));
    REQUIRE(controller.update(0.0f));
    REQUIRE(plane.start(controller, {0.0f, 0.0f}));
    for (int i = 0; i < 10; ++i) {
        REQUIRE(plane.set_parameter(controller, {0.1f * static_cast<float>(i), 0.5f}));
        REQUIRE(controller.update(1.0f / 30.0f));
    }
    anim_test::allocation_count() = 0;
    anim_test::counting_allocations() = true;
    for (int i = 0; i < 300; ++i) {
        const float t = static_cast<float>(i) * 0.05f;
        ok = plane.set_parameter(controller, {std::sin(t) * 1.5f, std::cos(t) * 1.5f}).ok() && ok;
        ok = controller.update(1.0f / 30.0f).ok() && ok;
    }
    anim_test::counting_allocations() = false;
    CHECK(ok);
    CHECK(anim_test::allocation_count().load() == 0);
}

#ifdef ANIM_HAVE_ASSIMP
TEST_CASE("blend_space_1d through the assimp adapter: the same hand blend on an aiScene") {
    aiScene scene;
    scene.mRootNode = new aiNode("Model");
    aiNode* prop = new aiNode("Prop");
    scene.mRootNode->addChildren(1, &prop);
    auto clip = [](const char* name, float x) {
        auto a = anim_test::empty_animation(name);
        REQUIRE(a->add_transform_track("Prop", anim::channel::position).add_key({0.0f, {x, 0, 0}}));
        return a;
    };
    auto idle = clip("idle", 0.0f);
    auto walk = clip("walk", 2.0f);
    auto run = clip("run", 6.0f);
    using controller_type = anim::basic_animation_controller<anim::assimp_adapter>;
    controller_type controller(scene, *scene.mRootNode);
    anim::blend_space_1d<controller_type> locomotion("locomotion");
    REQUIRE(locomotion.set_samples({{idle, 0.0f}, {walk, 1.5f}, {run, 4.0f}}));
    // 2.75 -> (0, .5, .5): .5 * 2 + .5 * 6 = 4.
    REQUIRE(locomotion.start(controller, 2.75f));
    REQUIRE(controller.update(0.0f));
    CHECK(prop->mTransformation.a4 == 4.0f);
    // 0.75 -> (.5, .5, 0): .5 * 0 + .5 * 2 = 1.
    REQUIRE(locomotion.set_parameter(controller, 0.75f));
    REQUIRE(controller.update(0.0f));
    CHECK(prop->mTransformation.a4 == 1.0f);
    CHECK(controller.binding_errors().empty());
}
#endif

TEST_CASE("peek_animation_parameters: the parameters at an index without a copy, null out of range") {
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    auto idle = anim_test::constant_position("idle", {0, 0, 0});
    anim::animation_controller controller(scene, actor);
    REQUIRE(controller.play_new(anim::animation_parameters(idle).set_weight(0.25f)) == 0);
    const auto* p = controller.peek_animation_parameters(0);
    REQUIRE(p != nullptr);
    CHECK(*p == controller.get_animation_parameters(0).value());
    CHECK(p->weight == 0.25f);
    CHECK(controller.peek_animation_parameters(1) == nullptr);
}

TEST_CASE("blend weights stay finite for samples near the float range's ends") {
    // 1D at -3e38 and 3e38: the span 6e38 overflows float; in double x = 0 is halfway.
    std::array<float, 2> w1{};
    anim::blend_weights_1d(std::array<float, 2>{-3e38f, 3e38f}, 0.0f, w1);
    CHECK(w1 == std::array<float, 2>{0.5f, 0.5f});
    // 2D: a triangle (-3e38, 0), (3e38, 0), (0, 3e38); at the origin: the bottom samples'
    // bands toward each other give 1 - (3e38 * 6e38) / 3.6e77 = 0.5, toward the top one
    // 1 - (3e38 * 3e38) / (2 * 9e76) = 0.5; the top one toward either bottom one:
    // 1 - (-3e38 * -3e38 ... ) -> p - p_top = (0, -3e38), edge (-+3e38, -3e38): 1 - 9e76 / 1.8e77 = 0.5.
    // All 0.5 -> (1/3, 1/3, 1/3).
    std::array<float, 3> w2{};
    anim::gradient_band_weights(
        std::array<glm::vec2, 3>{glm::vec2(-3e38f, 0), glm::vec2(3e38f, 0), glm::vec2(0, 3e38f)}, {0.0f, 0.0f}, w2);
    for (float w : w2) CHECK(w == doctest::Approx(1.0f / 3).epsilon(1e-6));
}

#ifdef ANIM_HAVE_OSG
TEST_CASE("blend_space_2d through the OpenSceneGraph adapter: the same hand blend on a PositionAttitudeTransform") {
    osg::ref_ptr<osg::Group> world = new osg::Group;
    osg::ref_ptr<osg::PositionAttitudeTransform> actor = new osg::PositionAttitudeTransform;
    world->addChild(actor);
    auto a = anim_test::constant_position("a", {0, 0, 0});
    auto b = anim_test::constant_position("b", {4, 0, 0});
    auto c = anim_test::constant_position("c", {0, 4, 0});
    using controller_type = anim::basic_animation_controller<anim::osg_adapter>;
    controller_type controller(*world, actor.get());
    anim::blend_space_2d<controller_type> s("osg");
    REQUIRE(s.set_samples({{a, {0, 0}}, {b, {1, 0}}, {c, {0, 1}}}));
    // (0.5, 0) -> (.5, .5, 0) (worked in "blend_space_2d over a lower layer"): x = .5 * 4 = 2.
    REQUIRE(s.start(controller, {0.5f, 0.0f}));
    REQUIRE(controller.update(0.0f));
    CHECK(actor->getPosition() == osg::Vec3d(2, 0, 0));
    // (0, 0.5) -> by symmetry (.5, 0, .5): y = 2.
    REQUIRE(s.set_parameter(controller, {0.0f, 0.5f}));
    REQUIRE(controller.update(0.0f));
    CHECK(actor->getPosition() == osg::Vec3d(0, 2, 0));
    CHECK(controller.binding_errors().empty());
}
#endif
