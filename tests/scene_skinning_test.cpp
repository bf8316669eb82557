// docs/scene_adapter.md, "Skinning": an animated model's inverse bind matrices and the
// skinning matrices computed from them. Expected matrices are worked out by hand in the
// comments (columns written as vectors; tolerance 1e-5 per element for the float rounding of
// the 90-degree rotations).

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include "../examples/thread_pool.hpp"
#include "allocation_counter.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <functional>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace {

constexpr float skin_tolerance = 1e-5f;
const float half_sqrt2 = std::sqrt(0.5f);
// 90 degrees about z (x -> y, y -> -x) and about x (y -> z, z -> -y).
const glm::quat rot_z90{half_sqrt2, 0.0f, 0.0f, half_sqrt2};
const glm::quat rot_x90{half_sqrt2, half_sqrt2, 0.0f, 0.0f};

/// A matrix from its four columns (the last one the translation).
glm::mat4 columns(glm::vec3 x, glm::vec3 y, glm::vec3 z, glm::vec3 t) {
    return {glm::vec4(x, 0.0f), glm::vec4(y, 0.0f), glm::vec4(z, 0.0f), glm::vec4(t, 1.0f)};
}
glm::mat4 translation(glm::vec3 t) { return columns({1, 0, 0}, {0, 1, 0}, {0, 0, 1}, t); }

bool near_matrix(const glm::mat4& a, const glm::mat4& b, float tolerance = skin_tolerance) {
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
            if (!(std::abs(a[c][r] - b[c][r]) <= tolerance)) return false;
    return true;
}

#define CHECK_MATRIX(actual, expected)                                                                          \
    do {                                                                                                        \
        const glm::mat4 skin_actual_ = (actual), skin_expected_ = (expected);                                   \
        INFO("actual:   " << skin_actual_[0] << skin_actual_[1] << skin_actual_[2] << skin_actual_[3]);         \
        INFO("expected: " << skin_expected_[0] << skin_expected_[1] << skin_expected_[2] << skin_expected_[3]); \
        CHECK(near_matrix(skin_actual_, skin_expected_));                                                       \
    } while (false)

anim::transform make_transform(glm::vec3 p, glm::quat r = anim::identity_rotation(), glm::vec3 s = glm::vec3(1.0f)) {
    return {p, r, s};
}

/// Two bones under the model node, a plain node between them, listed child first:
///   root (moved: cancels out) -> model (at (10,0,0): cancels out)
///     -> A: at (0,1,0), 90 deg about z          bone 1
///       -> P: at (2,0,0)                         not a bone
///         -> B: at (0,0,3), scale 2              bone 0
/// Inverse binds: B: translation (-1,-2,-3); A: translation (0,-1,0).
struct two_bones {
    anim::scene scene;
    anim::scene_node& model_node = scene.root().create_child("model");
    anim::scene_node& a = model_node.create_child("A");
    anim::scene_node& p = a.create_child("P");
    anim::scene_node& b = p.create_child("B");
    anim::animated_model& model = model_node.add_animated_model();

    two_bones() {
        scene.root().set_local_transform(make_transform({5, 6, 7}, rot_x90));
        model_node.set_local_transform(make_transform({10, 0, 0}));
        a.set_local_transform(make_transform({0, 1, 0}, rot_z90));
        p.set_local_transform(make_transform({2, 0, 0}));
        b.set_local_transform(make_transform({0, 0, 3}, anim::identity_rotation(), glm::vec3(2.0f)));
        model.set_bones({&b, &a});
        REQUIRE(model.set_inverse_bind_matrices({translation({-1, -2, -3}), translation({0, -1, 0})}));
    }
};

// A in model space: rotation z90 and translation (0,1,0). Skin A = that x T(0,-1,0): the
// translation becomes (0,1,0) + z90 (0,-1,0) = (0,1,0) + (1,0,0) = (1,1,0).
const glm::mat4 two_bones_skin_a = columns({0, 1, 0}, {-1, 0, 0}, {0, 0, 1}, {1, 1, 0});
// P: z90, translation (0,1,0) + z90 (2,0,0) = (0,3,0). B: linear 2 z90, translation
// (0,3,0) + z90 (0,0,3) = (0,3,3). Skin B = B x T(-1,-2,-3): translation (0,3,3) +
// 2 z90 (-1,-2,-3) = (0,3,3) + (4,-2,-6) = (4,1,-3).
const glm::mat4 two_bones_skin_b = columns({0, 2, 0}, {-2, 0, 0}, {0, 0, 2}, {4, 1, -3});

/// Three bones that are not below the model node, listed [head, hip, spine]:
///   root -> mesh (model): at (0,0,5), scale 2
///        -> armature: at (1,0,0)                    not a bone
///             -> hip: at (0,1,0)                    bone 1
///                  -> spine: at (0,2,0)             bone 2
///                       -> neck: 90 deg about x     not a bone
///                            -> head: at (0,1,0)    bone 0
/// Inverse binds: head identity, hip T(-1,-1,0), spine T(0,-3,0).
struct three_bones {
    anim::scene scene;
    anim::scene_node& mesh = scene.root().create_child("mesh");
    anim::scene_node& armature = scene.root().create_child("armature");
    anim::scene_node& hip = armature.create_child("hip");
    anim::scene_node& spine = hip.create_child("spine");
    anim::scene_node& neck = spine.create_child("neck");
    anim::scene_node& head = neck.create_child("head");
    anim::animated_model& model = mesh.add_animated_model();

    three_bones() {
        mesh.set_local_transform(make_transform({0, 0, 5}, anim::identity_rotation(), glm::vec3(2.0f)));
        armature.set_local_transform(make_transform({1, 0, 0}));
        hip.set_local_transform(make_transform({0, 1, 0}));
        spine.set_local_transform(make_transform({0, 2, 0}));
        neck.set_local_transform(make_transform({0, 0, 0}, rot_x90));
        head.set_local_transform(make_transform({0, 1, 0}));
        model.set_bones({&head, &hip, &spine});
        REQUIRE(model.set_inverse_bind_matrices({glm::mat4(1.0f), translation({-1, -1, 0}), translation({0, -3, 0})}));
    }
};

// In mesh space a world point q is 0.5 (q - (0,0,5)). hip world: T(1,1,0) -> linear 0.5,
// translation (0.5,0.5,-2.5); skin hip = that x T(-1,-1,0): translation (0.5,0.5,-2.5) +
// 0.5 (-1,-1,0) = (0,0,-2.5).
const glm::mat4 three_bones_skin_hip = columns({0.5f, 0, 0}, {0, 0.5f, 0}, {0, 0, 0.5f}, {0, 0, -2.5f});
// spine world T(1,3,0) -> translation (0.5,1.5,-2.5); x T(0,-3,0): (0.5,0,-2.5).
const glm::mat4 three_bones_skin_spine = columns({0.5f, 0, 0}, {0, 0.5f, 0}, {0, 0, 0.5f}, {0.5f, 0, -2.5f});
// head world: linear x90, translation (1,3,0) + x90 (0,1,0) = (1,3,1) -> in mesh space
// linear 0.5 x90 (columns (0.5,0,0), (0,0,0.5), (0,-0.5,0)), translation 0.5 (1,3,-4).
const glm::mat4 three_bones_skin_head = columns({0.5f, 0, 0}, {0, 0, 0.5f}, {0, -0.5f, 0}, {0.5f, 1.5f, -2});

}  // namespace

TEST_CASE("skinning: two bones listed child first with a plain node between them") {
    two_bones s;
    REQUIRE(s.model.skinning_matrices().size() == 2);
    CHECK_MATRIX(s.model.skinning_matrices()[0], two_bones_skin_b);
    CHECK_MATRIX(s.model.skinning_matrices()[1], two_bones_skin_a);

    SUBCASE("the plain node between the bones counts, read again on every update") {
        // P at (0,0,0): B's translation (0,1,0) + z90 (0,0,3) = (0,1,3); + (4,-2,-6) = (4,-1,-3).
        s.p.set_position({0, 0, 0});
        s.model.update_skinning_matrices();
        CHECK_MATRIX(s.model.skinning_matrices()[0], columns({0, 2, 0}, {-2, 0, 0}, {0, 0, 2}, {4, -1, -3}));
        CHECK_MATRIX(s.model.skinning_matrices()[1], two_bones_skin_a);
    }
    SUBCASE("what lies above the model node does not matter") {
        s.scene.root().set_local_transform(make_transform({-3, 2, 1}, rot_z90, glm::vec3(4.0f)));
        s.model_node.set_local_transform(make_transform({0, 0, -8}, rot_x90));
        s.model.update_skinning_matrices();
        CHECK_MATRIX(s.model.skinning_matrices()[0], two_bones_skin_b);
        CHECK_MATRIX(s.model.skinning_matrices()[1], two_bones_skin_a);
    }
    SUBCASE("the matrices are a snapshot: without an update they keep the last pose") {
        s.a.set_position({100, 0, 0});
        CHECK_MATRIX(s.model.skinning_matrices()[1], two_bones_skin_a);
    }
}

TEST_CASE("skinning: three bones outside the model node's subtree, listed out of order") {
    three_bones s;
    REQUIRE(s.model.skinning_matrices().size() == 3);
    CHECK_MATRIX(s.model.skinning_matrices()[0], three_bones_skin_head);
    CHECK_MATRIX(s.model.skinning_matrices()[1], three_bones_skin_hip);
    CHECK_MATRIX(s.model.skinning_matrices()[2], three_bones_skin_spine);

    // neck straightened: head world T(1,4,0) -> translation 0.5 (1,4,-5) = (0.5,2,-2.5).
    s.neck.set_rotation(anim::identity_rotation());
    s.model.update_skinning_matrices();
    CHECK_MATRIX(s.model.skinning_matrices()[0], columns({0.5f, 0, 0}, {0, 0.5f, 0}, {0, 0, 0.5f}, {0.5f, 2, -2.5f}));
    CHECK_MATRIX(s.model.skinning_matrices()[1], three_bones_skin_hip);
    // The mesh node moved to (0,0,1) with scale 1: hip world T(1,1,0) -> (1,1,-1); x T(-1,-1,0): (0,0,-1).
    s.mesh.set_local_transform(make_transform({0, 0, 1}));
    s.model.update_skinning_matrices();
    CHECK_MATRIX(s.model.skinning_matrices()[1], translation({0, 0, -1}));
}

TEST_CASE("skinning: a bone above the model node and the model node as a bone") {
    // root -> top (bone 0, at (0,0,2)) -> mesh (model and bone 1, at (3,0,0), 90 deg about z).
    // mesh space of top = inverse(mesh local): a world point q maps to z90^-1 (q - (3,0,0))
    // inside top, so top's origin (0,0,0) in top space lands at z90^-1 (-3,0,0) = (0,3,0),
    // and top's axes at z90^-1: x -> (0,-1,0), y -> (1,0,0), z -> z.
    anim::scene scene;
    auto& top = scene.root().create_child("top");
    auto& mesh = top.create_child("mesh");
    top.set_position({0, 0, 2});
    mesh.set_local_transform(make_transform({3, 0, 0}, rot_z90));
    auto& model = mesh.add_animated_model();
    model.set_bones({&top, &mesh});
    REQUIRE(model.set_inverse_bind_matrices({glm::mat4(1.0f), glm::mat4(1.0f)}));
    CHECK_MATRIX(model.skinning_matrices()[0], columns({0, -1, 0}, {1, 0, 0}, {0, 0, 1}, {0, 3, 0}));
    CHECK_MATRIX(model.skinning_matrices()[1], glm::mat4(1.0f));
}

TEST_CASE("skinning: set_inverse_bind_matrices rejects bad input and changes nothing") {
    two_bones s;
    const auto before = s.model.inverse_bind_matrices();

    SUBCASE("a count other than the bone count") {
        const anim::status st = s.model.set_inverse_bind_matrices({glm::mat4(1.0f)});
        CHECK(st.code() == anim::errc::invalid_argument);
        CHECK(st.message() == "animated model of node 'model': 1 inverse bind matrices for 2 bones");
    }
    SUBCASE("a non-finite matrix names the bone") {
        glm::mat4 bad(1.0f);
        bad[3][1] = std::numeric_limits<float>::quiet_NaN();
        const anim::status st = s.model.set_inverse_bind_matrices({glm::mat4(1.0f), bad});
        CHECK(st.code() == anim::errc::non_finite);
        CHECK(st.message() ==
              "animated model of node 'model': the inverse bind matrix of bone 1 ('A') is not finite (column 3)");
    }
    REQUIRE(s.model.inverse_bind_matrices().size() == 2);
    CHECK(s.model.inverse_bind_matrices()[0] == before[0]);
    CHECK(s.model.inverse_bind_matrices()[1] == before[1]);
    CHECK_MATRIX(s.model.skinning_matrices()[0], two_bones_skin_b);

    SUBCASE("an empty list switches skinning off") {
        REQUIRE(s.model.set_inverse_bind_matrices({}));
        CHECK(s.model.inverse_bind_matrices().empty());
        s.model.update_skinning_matrices();
        CHECK(s.model.skinning_matrices().empty());
    }
}

TEST_CASE("skinning: inverse binds stay paired with their bones when the bone list changes") {
    two_bones s;
    SUBCASE("a removed bone takes its inverse bind with it") {
        // B dies with P; A keeps its own inverse bind.
        REQUIRE(s.a.remove_child(s.p));
        REQUIRE(s.model.bone_count() == 1);
        REQUIRE(s.model.inverse_bind_matrices().size() == 1);
        CHECK(s.model.inverse_bind_matrices()[0] == translation({0, -1, 0}));
        s.model.update_skinning_matrices();
        REQUIRE(s.model.skinning_matrices().size() == 1);
        CHECK_MATRIX(s.model.skinning_matrices()[0], two_bones_skin_a);
    }
    SUBCASE("add_bone appends an identity inverse bind") {
        auto& c = s.model_node.create_child("C");
        c.set_position({0, 0, 1});
        CHECK(s.model.add_bone(c) == 2);
        REQUIRE(s.model.inverse_bind_matrices().size() == 3);
        CHECK(s.model.inverse_bind_matrices()[2] == glm::mat4(1.0f));
        s.model.update_skinning_matrices();
        CHECK_MATRIX(s.model.skinning_matrices()[2], translation({0, 0, 1}));
        CHECK_MATRIX(s.model.skinning_matrices()[0], two_bones_skin_b);
    }
    SUBCASE("set_bones clears them") {
        s.model.set_bones({&s.a});
        CHECK(s.model.inverse_bind_matrices().empty());
        CHECK(s.model.skinning_matrices().empty());
    }
}

namespace {

struct skin_deferred : anim::default_policies {
    static constexpr bool defer_bone_evaluation = true;
};
using skin_deferred_controller = anim::basic_embedded_controller<anim::default_value_types, skin_deferred>;

/// A clip for two_bones: bone A at (0,1,0) with 90 deg about z at every time, P (a plain
/// node) from (2,0,0) at 0 s to (0,0,0) at 1 s.
std::shared_ptr<anim::animation> two_bones_clip() {
    auto clip = std::make_shared<anim::animation>("pose");
    REQUIRE(clip->set_length(1.0f));
    REQUIRE(clip->add_transform_track("A", anim::channel::position | anim::channel::rotation)
                .add_key({0.0f, {0, 1, 0}, rot_z90}));
    auto& p = clip->add_transform_track("P", anim::channel::position);
    REQUIRE(p.add_key({0.0f, {2, 0, 0}}));
    REQUIRE(p.add_key({1.0f, {0, 0, 0}}));
    return clip;
}

}  // namespace

TEST_CASE("skinning: bone evaluation updates the skinning matrices") {
    two_bones s;
    s.a.set_local_transform(make_transform({7, 7, 7}));  // the clip puts A back
    s.model.update_skinning_matrices();
    // B at 0.5 s: P at (1,0,0), in model space (0,1,0) + z90 (1,0,0) + z90 (0,0,3) = (0,2,3);
    // + 2 z90 (-1,-2,-3) = (4,-2,-6): (4,0,-3).
    const glm::mat4 skin_b_half = columns({0, 2, 0}, {-2, 0, 0}, {0, 0, 2}, {4, 0, -3});

    SUBCASE("update() evaluates the bones and then the skinning matrices") {
        anim::animation_controller ctrl(s.scene, s.model_node);
        REQUIRE(ctrl.play_new(anim::animation_parameters(two_bones_clip())) == 0);
        REQUIRE(ctrl.update(0.5f));
        CHECK_MATRIX(s.model.skinning_matrices()[1], two_bones_skin_a);
        CHECK_MATRIX(s.model.skinning_matrices()[0], skin_b_half);
    }
    SUBCASE("deferred: evaluate_bones() brings them up to date, update() alone does not") {
        skin_deferred_controller ctrl(s.scene, s.model_node);
        REQUIRE(ctrl.play_new(anim::animation_parameters(two_bones_clip())) == 0);
        REQUIRE(ctrl.update(0.5f));
        CHECK(s.model.skinning_matrices()[1][3] == glm::vec4(7, 7, 7, 1) + glm::vec4(0, -1, 0, 0));
        ctrl.evaluate_bones();
        CHECK_MATRIX(s.model.skinning_matrices()[1], two_bones_skin_a);
        CHECK_MATRIX(s.model.skinning_matrices()[0], skin_b_half);
    }
    SUBCASE("with nothing playing the controller still refreshes them after an update") {
        anim::animation_controller ctrl(s.scene, s.model_node);
        s.a.set_local_transform(make_transform({0, 1, 0}, rot_z90));
        REQUIRE(ctrl.update(0.5f));
        CHECK_MATRIX(s.model.skinning_matrices()[1], two_bones_skin_a);
        CHECK_MATRIX(s.model.skinning_matrices()[0], two_bones_skin_b);
    }
}

namespace {

/// `count` copies of three_bones' skeleton, each with a deferred controller playing a clip
/// that turns the hip and moves the neck (a plain node).
struct skinned_crowd {
    anim::scene scene;
    std::vector<anim::animated_model*> models;
    std::vector<std::unique_ptr<skin_deferred_controller>> controllers;
    std::shared_ptr<anim::animation> clip = std::make_shared<anim::animation>("sway");

    explicit skinned_crowd(int count) {
        REQUIRE(clip->set_length(1.0f));
        auto& hip = clip->add_transform_track("hip", anim::channel::rotation);
        REQUIRE(hip.add_key({0.0f, {}, anim::identity_rotation()}));
        REQUIRE(hip.add_key({0.5f, {}, rot_z90}));
        auto& neck = clip->add_transform_track("neck", anim::channel::position);
        REQUIRE(neck.add_key({0.0f, {0, 0, 0}}));
        REQUIRE(neck.add_key({1.0f, {0, 1, 0}}));
        for (int c = 0; c < count; ++c) {
            auto& mesh = scene.root().create_child(std::string("mesh").append(std::to_string(c)));
            auto& hip_node = mesh.create_child("armature").create_child("hip");
            auto& spine = hip_node.create_child("spine");
            auto& head = spine.create_child("neck").create_child("head");
            mesh.set_position({static_cast<float>(c), 0, 0});
            spine.set_position({0, 2, 0});
            head.set_position({0, 1, 0});
            auto& model = mesh.add_animated_model();
            model.set_bones({&head, &hip_node, &spine});
            REQUIRE(
                model.set_inverse_bind_matrices({translation({0, -3, 0}), glm::mat4(1.0f), translation({0, -2, 0})}));
            models.push_back(&model);
            auto& ctrl = *controllers.emplace_back(std::make_unique<skin_deferred_controller>(scene, mesh));
            REQUIRE(ctrl.play_new(
                        anim::animation_parameters(clip).set_looped().set_time(0.03f * static_cast<float>(c))) == 0);
        }
    }
    bool step() {
        bool ok = true;
        for (auto& c : controllers) ok = c->update(0.05f).ok() && ok;
        return ok;
    }
    std::vector<glm::mat4> matrices() const {
        std::vector<glm::mat4> out;
        for (const auto* m : models)
            out.insert(out.end(), m->skinning_matrices().begin(), m->skinning_matrices().end());
        return out;
    }
};

template <class F>
double skin_best_time(F&& f) {
    double best = 1e30;
    for (int run = 0; run < 5; ++run) {
        const auto start = std::chrono::steady_clock::now();
        f();
        best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    return best;
}

std::size_t skin_allocations_during(const std::function<void()>& work) {
    anim_test::allocation_count() = 0;
    anim_test::counting_allocations() = true;
    work();
    anim_test::counting_allocations() = false;
    return anim_test::allocation_count().load();
}

}  // namespace

TEST_CASE("skinning: a thread pool gives the same matrices as serial evaluation") {
    skinned_crowd serial(24), threaded(24);
    example::thread_pool pool(2);
    const example::thread_pool_executor executor{pool};
    for (int frame = 0; frame < 30; ++frame) {
        REQUIRE(serial.step());
        REQUIRE(threaded.step());
        anim::evaluate_bones(serial.controllers);
        anim::evaluate_bones(threaded.controllers, executor);
        const auto a = serial.matrices(), b = threaded.matrices();
        REQUIRE(a.size() == 72);
        bool same = true;
        for (std::size_t i = 0; i < a.size(); ++i) same = same && a[i] == b[i];
        CHECK(same);
    }
    // And the matrices are the pose's: the head of character 0 at its time t, with the
    // plan not bypassed (one independent matrix product per node of the chain).
    const auto& model = *serial.models[0];
    const glm::mat4 mesh_world = model.node().world_matrix();
    const glm::mat4 head_world = model.bone_node(0).world_matrix();
    CHECK_MATRIX(model.skinning_matrices()[0], glm::inverse(mesh_world) * head_world * translation({0, -3, 0}));
}

TEST_CASE("skinning: no allocation per frame, and the work grows linearly with the bones") {
    skinned_crowd crowd(16);
    example::thread_pool pool(2);
    const example::thread_pool_executor executor{pool};
    const auto frame = [&] {
        REQUIRE(crowd.step());
        anim::evaluate_bones(crowd.controllers, executor);
    };
    for (int i = 0; i < 10; ++i) frame();  // warm-up: bindings and plans built
    CHECK(skin_allocations_during([&] {
              for (int i = 0; i < 20; ++i) frame();
          }) == 0);

    // A chain of n bones listed children first (a walk from each bone to the model node
    // would be quadratic): building the plan and each update take linear time. 4x the bones
    // must cost well under the 16x of quadratic work (8x leaves room for noise).
    double build_time[2] = {}, update_time[2] = {};
    for (const int size : {0, 1}) {
        const int n = size == 0 ? 1000 : 4000;
        anim::scene scene;
        auto& mesh = scene.root().create_child("mesh");
        auto& model = mesh.add_animated_model();
        std::vector<anim::scene_node*> bones;
        anim::scene_node* parent = &mesh;
        for (int b = 0; b < n; ++b) {
            parent = &parent->create_child(std::string("b").append(std::to_string(b)));
            parent->set_position({0, 1, 0});
            bones.push_back(parent);
        }
        const std::vector<anim::scene_node*> reversed(bones.rbegin(), bones.rend());
        const std::vector<glm::mat4> binds(static_cast<std::size_t>(n), glm::mat4(1.0f));
        build_time[size] = skin_best_time([&] {
            model.set_bones(reversed);  // clears the inverse binds: the next call builds anew
            REQUIRE(model.set_inverse_bind_matrices(binds));
        });
        update_time[size] = skin_best_time([&] { model.update_skinning_matrices(); });
        // Bone listed at i is b(n-1-i), at (0, n-i, 0).
        CHECK_MATRIX(model.skinning_matrices()[0], translation({0, static_cast<float>(n), 0}));
        CHECK_MATRIX(model.skinning_matrices()[static_cast<std::size_t>(n - 1)], translation({0, 1, 0}));
        CHECK(skin_allocations_during([&] { model.update_skinning_matrices(); }) == 0);
    }
    INFO("build: " << build_time[0] << " s for N, " << build_time[1] << " s for 4N");
    CHECK(build_time[1] < 8.0 * build_time[0] + 0.005);
    INFO("update: " << update_time[0] << " s for N, " << update_time[1] << " s for 4N");
    CHECK(update_time[1] < 8.0 * update_time[0] + 0.002);
}
