// docs/scene_adapter.md, "The embedded scene graph", and docs/controller.md, "Binding": scene
// operations do not recurse, a removal does not walk the whole scene, and binding n tracks
// costs O(n), not O(n^2).

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include "test_support.hpp"
#include "timing.hpp"

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace {
namespace scale_test {

/// "n<i>", built by appending: g++ 12 reports a false -Wrestrict on "n" + std::to_string(i).
std::string joint_name(std::size_t i) {
    std::string name = "n";
    name += std::to_string(i);
    return name;
}

/// A chain of `depth` nodes below `top`, named "n0", "n1", ...; returns them in order.
std::vector<anim::scene_node*> make_chain(anim::scene_node& top, std::size_t depth) {
    std::vector<anim::scene_node*> chain;
    chain.reserve(depth);
    anim::scene_node* parent = &top;
    for (std::size_t i = 0; i < depth; ++i) {
        parent = &parent->create_child(joint_name(i));
        chain.push_back(parent);
    }
    return chain;
}

constexpr std::size_t deep = 300'000;

TEST_CASE("scene: a chain of 300,000 nested nodes is searched, removed and destroyed without recursion") {
    auto scene = std::make_unique<anim::scene>("root");
    const auto chain = make_chain(scene->root(), deep);
    CHECK(scene->root().find_descendant("n299999") == chain.back());
    CHECK(scene->root().find_descendant("missing") == nullptr);

    // Removing the middle of the chain destroys 150,000 nested nodes.
    const auto before = scene->structure_version();
    REQUIRE(chain[149'999]->remove_child(*chain[150'000]));
    CHECK(chain[149'999]->child_count() == 0);
    CHECK(scene->structure_version() == before + 1);
    CHECK(scene->node_id(chain[150'000]) == 0);
    CHECK(scene->node_id(chain.back()) == 0);
    CHECK(scene->node_id(chain[149'999]) != 0);
    CHECK(scene->root().find_descendant("n150000") == nullptr);

    scene.reset();  // destroys the remaining 150,000 nested nodes
}

TEST_CASE("controller: a controller above a 300,000-deep chain binds, re-binds and is torn down") {
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    const auto chain = make_chain(actor, deep);
    auto clip = anim_test::empty_animation("Deep");
    REQUIRE(clip->add_transform_track("n299999", anim::channel::position).add_key({0.0f, {1, 2, 3}}));
    anim::animation_controller controller(scene, actor);
    REQUIRE(controller.add_animation(anim::animation_parameters(clip)) == 0);
    REQUIRE(controller.update(0.1f));
    CHECK(chain.back()->position() == glm::vec3(1, 2, 3));
    CHECK(controller.binding_errors().empty());
    REQUIRE(chain[9]->remove_child(*chain[10]));  // a structure change: re-binds, then the node is gone
    REQUIRE(controller.update(0.1f));
    REQUIRE(controller.binding_errors().size() == 1);
    CHECK(controller.binding_errors()[0].message() ==
          "transform track 'n299999': no node or bone of that name under 'Actor'");
}

TEST_CASE("scene: removing a leaf costs the same in a scene of n and of 4n nodes") {
    // A removal used to walk the whole tree to find skeletons; it touches only its subtree
    // (and the scene's models when the subtree holds a bone).
    const auto removal_time = [](std::size_t other_nodes) {
        anim::scene scene;
        const auto filler = make_chain(scene.root(), other_nodes);
        auto& model_node = scene.root().create_child("Model");
        auto& model = model_node.add_animated_model();
        model.add_bone(*filler.back());
        auto& parent = scene.root().create_child("Leaves");
        constexpr std::size_t leaves = 2'000;
        std::vector<anim::scene_node*> nodes;
        return anim_test::fastest_seconds([&] {
            nodes.clear();
            for (std::size_t i = 0; i < leaves; ++i) nodes.push_back(&parent.create_child("leaf"));
            for (std::size_t i = leaves; i-- > 0;) REQUIRE(parent.remove_child(*nodes[i]));
        });
    };
    double small = 0, large = 0;
    const bool flat = anim_test::holds_on_some_try([&] {
        small = removal_time(25'000);
        large = removal_time(100'000);
        return large < 2.5 * small + 1e-3;
    });
    CAPTURE(small);
    CAPTURE(large);
    CHECK(flat);
}

TEST_CASE("scene: a removed subtree's bones leave other models; a removed model leaves the scene's list") {
    anim::scene scene;
    auto& a = scene.root().create_child("A");
    auto& b = scene.root().create_child("B");
    auto& bone1 = b.create_child("Bone1");
    auto& bone2 = b.create_child("Bone2");
    auto& model = a.add_animated_model();
    model.add_bone(bone1);
    model.add_bone(bone2);
    REQUIRE(b.remove_child(bone1));
    REQUIRE(model.bone_count() == 1);
    CHECK(&model.bone_node(0) == &bone2);
    // The model's node dies first; removing its former bone later must not reach it.
    REQUIRE(scene.root().remove_child(a));
    REQUIRE(b.remove_child(bone2));
    CHECK(b.child_count() == 0);
}

/// A chain of n joints "n0" ... below the actor (with `skeleton`, also the bones of the
/// actor's animated model) and a clip with one position track per joint: how long a new
/// controller's first update, which binds every track, takes. The scene is built once, so
/// only binding is timed.
double bind_time(std::size_t n, bool skeleton) {
    auto clip = anim_test::empty_animation("Joints");
    for (std::size_t i = 0; i < n; ++i)
        REQUIRE(clip->add_transform_track(joint_name(i), anim::channel::position)
                    .add_key({0.0f, {static_cast<float>(i), 0, 0}}));
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    const auto chain = make_chain(actor, n);
    if (skeleton) {
        auto& model = actor.add_animated_model();
        for (auto* joint : chain) model.add_bone(*joint);
    }
    return anim_test::fastest_seconds([&] {
        anim::animation_controller controller(scene, actor);
        REQUIRE(controller.add_animation(anim::animation_parameters(clip)) == 0);
        REQUIRE(controller.update(0.1f));
        REQUIRE(controller.binding_errors().empty());
        REQUIRE(chain.back()->position().x == static_cast<float>(n - 1));
    });
}

TEST_CASE("controller: binding n tracks to n bones or nodes is linear (n against 4n)") {
    for (const bool skeleton : {true, false}) {
        CAPTURE(skeleton);
        double small = 0, large = 0;
        // Linear work grows 4 times, quadratic 16 times; the margin is for cache effects of
        // the larger tables (the exact count is the test below).
        const bool linear = anim_test::holds_on_some_try([&] {
            small = bind_time(10'000, skeleton);
            large = bind_time(40'000, skeleton);
            return large < 12.0 * small;
        });
        CAPTURE(small);
        CAPTURE(large);
        CHECK(linear);
    }
}

/// The embedded adapter, counting the calls through which binding reads the scene's names
/// and hierarchy: a count that does not depend on the machine.
struct counting_adapter : anim::embedded_adapter {
    using anim::embedded_adapter::embedded_adapter;
    static inline std::size_t reads = 0;
    std::string_view name(node_handle n) const noexcept {
        ++reads;
        return anim::embedded_adapter::name(n);
    }
    node_handle child(node_handle n, std::size_t i) const noexcept {
        ++reads;
        return anim::embedded_adapter::child(n, i);
    }
    node_handle bone_node(skeleton_handle s, std::size_t i) const noexcept {
        ++reads;
        return anim::embedded_adapter::bone_node(s, i);
    }
};
static_assert(anim::scene_adapter<counting_adapter>);

std::size_t bind_reads(std::size_t n, bool skeleton) {
    auto clip = anim_test::empty_animation("Joints");
    for (std::size_t i = 0; i < n; ++i)
        REQUIRE(clip->add_transform_track(joint_name(i), anim::channel::position).add_key({0.0f, {1, 0, 0}}));
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    const auto chain = make_chain(actor, n);
    if (skeleton) {
        auto& model = actor.add_animated_model();
        for (auto* joint : chain) model.add_bone(*joint);
    }
    anim::basic_animation_controller<counting_adapter> controller(scene, actor);
    REQUIRE(controller.add_animation(anim::animation_parameters(clip)) == 0);
    counting_adapter::reads = 0;
    REQUIRE(controller.update(0.1f));
    REQUIRE(controller.binding_errors().empty());
    return counting_adapter::reads;
}

TEST_CASE("controller: binding reads each name a bounded number of times (n against 4n)") {
    for (const bool skeleton : {true, false}) {
        CAPTURE(skeleton);
        const std::size_t small = bind_reads(2'000, skeleton);
        const std::size_t large = bind_reads(8'000, skeleton);
        CAPTURE(small);
        CAPTURE(large);
        // One pass over the chain and the bones, then O(1) per track: at most 4 reads per
        // joint, so four times the joints is four times the reads (a search per track
        // would read n^2 / 2 names: 2,000,000 and 32,000,000).
        CHECK(small <= 4 * 2'000 + 16);
        CHECK(large <= 4 * small);
    }
}

TEST_CASE("controller: with duplicate names the indexed search keeps depth-first pre-order first match") {
    // Parent / Child A / Parent / Child B is met before Parent / Child B (docs/scene_adapter.md).
    anim::scene scene;
    auto& parent = scene.root().create_child("Parent");
    auto& child_a = parent.create_child("Child A");
    auto& inner = child_a.create_child("Parent");
    auto& inner_a = inner.create_child("Child A");
    auto& inner_b = inner.create_child("Child B");
    auto& outer_b = parent.create_child("Child B");
    auto clip = anim_test::empty_animation("Dup");
    REQUIRE(clip->add_transform_track("Child B", anim::channel::position).add_key({0.0f, {1, 0, 0}}));
    REQUIRE(clip->add_transform_track("Child A", anim::channel::position).add_key({0.0f, {2, 0, 0}}));
    anim::animation_controller controller(scene, parent);
    REQUIRE(controller.add_animation(anim::animation_parameters(clip)) == 0);
    REQUIRE(controller.update(0.1f));
    CHECK(inner_b.position() == glm::vec3(1, 0, 0));
    CHECK(outer_b.position() == glm::vec3(0, 0, 0));
    CHECK(child_a.position() == glm::vec3(2, 0, 0));
    CHECK(inner_a.position() == glm::vec3(0, 0, 0));
}

}  // namespace scale_test
}  // namespace
