// One behavioural test for every scene adapter: the embedded scene graph, assimp's aiNode
// tree (ANIM_HAVE_ASSIMP) and OpenSceneGraph (ANIM_HAVE_OSG) must animate the same
// hierarchy to the same values. Adapters whose transforms live in matrices round-trip
// through float/double products, hence a small tolerance instead of exact equality.

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include "test_support.hpp"

#ifdef ANIM_HAVE_ASSIMP
#include <anim/scene/adapters/assimp_adapter.hpp>
#endif
#ifdef ANIM_HAVE_OSG
#include <anim/scene/adapters/osg_adapter.hpp>
#endif

#include <cmath>
#include <memory>
#include <string>

namespace {

using anim::channel;
constexpr float pi = 3.14159265358979f;

glm::quat about(float degrees, glm::vec3 axis) { return glm::angleAxis(degrees * pi / 180.0f, axis); }

// The hierarchy every fixture builds (local transforms):
//   Root   position (10, 0, 0), rotation 30 deg about y, scale 1
//     A    position (0, 1, 0), rotation 90 deg about z, scale 2
//       B  position (0, 0, 1), identity, scale 1
const anim::transform root_start{{10, 0, 0}, about(30, {0, 1, 0}), {1, 1, 1}};
const anim::transform a_start{{0, 1, 0}, about(90, {0, 0, 1}), {2, 2, 2}};
const anim::transform b_start{{0, 0, 1}, glm::quat(1, 0, 0, 0), {1, 1, 1}};

struct embedded_fixture {
    using adapter = anim::embedded_adapter;
    static constexpr const char* name = "embedded";
    anim::scene scene;
    anim::scene_node* nodes[3] = {};

    embedded_fixture() {
        nodes[0] = &scene.root().create_child("Root");
        nodes[1] = &nodes[0]->create_child("A");
        nodes[2] = &nodes[1]->create_child("B");
        nodes[0]->set_local_transform(root_start);
        nodes[1]->set_local_transform(a_start);
        nodes[2]->set_local_transform(b_start);
    }
    adapter make_adapter() { return adapter(scene); }
    adapter::node_handle node(int i) const { return nodes[i]; }
    glm::vec3 world_origin(int i) const { return glm::vec3(nodes[i]->world_matrix()[3]); }
};

#ifdef ANIM_HAVE_ASSIMP
struct assimp_fixture {
    using adapter = anim::assimp_adapter;
    static constexpr const char* name = "assimp";
    std::unique_ptr<aiScene> scene = std::make_unique<aiScene>();
    aiNode* nodes[3] = {};

    static aiMatrix4x4 matrix(const anim::transform& t) { return adapter::to_assimp(anim::compose_matrix(t)); }

    assimp_fixture() {
        nodes[0] = new aiNode("Root");
        nodes[1] = new aiNode("A");
        nodes[2] = new aiNode("B");
        scene->mRootNode = nodes[0];  // the scene deletes the tree
        nodes[0]->addChildren(1, &nodes[1]);
        nodes[1]->addChildren(1, &nodes[2]);
        nodes[0]->mTransformation = matrix(root_start);
        nodes[1]->mTransformation = matrix(a_start);
        nodes[2]->mTransformation = matrix(b_start);
    }
    adapter make_adapter() { return adapter(*scene); }
    adapter::node_handle node(int i) const { return nodes[i]; }
    // Through assimp's own matrix product, so the matrix layout is checked too.
    glm::vec3 world_origin(int i) const {
        aiMatrix4x4 m;
        for (const aiNode* n = nodes[i]; n; n = n->mParent) m = n->mTransformation * m;
        const aiVector3D p = m * aiVector3D(0, 0, 0);
        return {p.x, p.y, p.z};
    }
};
#endif

#ifdef ANIM_HAVE_OSG
struct osg_fixture {
    using adapter = anim::osg_adapter;
    static constexpr const char* name = "OpenSceneGraph";
    // Both transform node types: Root and B are MatrixTransforms, A a PositionAttitudeTransform.
    osg::ref_ptr<osg::Group> world = new osg::Group;
    osg::ref_ptr<osg::MatrixTransform> root = new osg::MatrixTransform;
    osg::ref_ptr<osg::PositionAttitudeTransform> a = new osg::PositionAttitudeTransform;
    osg::ref_ptr<osg::MatrixTransform> b = new osg::MatrixTransform;

    osg_fixture() {
        world->setName("World");
        root->setName("Root");
        a->setName("A");
        b->setName("B");
        world->addChild(root);
        root->addChild(a);
        a->addChild(b);
        root->setMatrix(adapter::to_osg(anim::compose_matrix(root_start)));
        a->setPosition({0, 1, 0});
        const glm::quat q = a_start.rotation;
        a->setAttitude(osg::Quat(q.x, q.y, q.z, q.w));
        a->setScale({2, 2, 2});
        b->setMatrix(adapter::to_osg(anim::compose_matrix(b_start)));
    }
    adapter make_adapter() { return adapter(*world); }
    adapter::node_handle node(int i) const {
        return i == 0 ? static_cast<osg::Node*>(root.get()) : i == 1 ? static_cast<osg::Node*>(a.get()) : b.get();
    }
    // Through OSG's own traversal, so matrix layout and quaternion convention are checked.
    glm::vec3 world_origin(int i) const {
        const osg::Matrixd m = osg::computeLocalToWorld(node(i)->getParentalNodePaths()[0]);
        const osg::Vec3d p = osg::Vec3d(0, 0, 0) * m;
        return glm::vec3(glm::dvec3(p.x(), p.y(), p.z()));
    }
};
#endif

constexpr float tolerance = 2e-5f;

bool near(glm::vec3 x, glm::vec3 y) { return glm::all(glm::lessThanEqual(glm::abs(x - y), glm::vec3(tolerance))); }
// q and -q are the same rotation; matrix round trips may return either.
bool near(glm::quat x, glm::quat y) { return std::abs(std::abs(glm::dot(x, y)) - 1.0f) <= tolerance; }

template <class Adapter>
void check_transform(const Adapter& adapter, typename Adapter::node_handle n, const anim::transform& expected) {
    const anim::transform t = adapter.local_transform(n);
    INFO("node '", std::string(adapter.name(n)), "' position ", t.position, " rotation ", t.rotation, " scale ",
         t.scale);
    CHECK(near(t.position, expected.position));
    CHECK(near(t.rotation, expected.rotation));
    CHECK(near(t.scale, expected.scale));
}

}  // namespace

TEST_CASE_TEMPLATE_DEFINE("adapter conformance: hierarchy, cross-fade, additive layer, untouched channels, errors", F,
                          adapter_conformance) {
    F fixture;
    INFO("adapter: ", F::name);
    using adapter_type = typename F::adapter;
    anim::basic_animation_controller<adapter_type> controller(fixture.make_adapter(), fixture.node(0));
    const adapter_type& adapter = controller.adapter();
    const auto root = fixture.node(0), a = fixture.node(1), b = fixture.node(2);

    // "walk", 1 s looped: Root (the controller's own node, by name) moves x 1 -> 3, A turns
    // 0 -> 90 deg about x, B scales 1 -> 3; a track for a node that does not exist.
    auto walk = anim_test::empty_animation("walk", 1.0f);
    auto& walk_root = walk->add_transform_track("Root", channel::position);
    REQUIRE(walk_root.add_key({0.0f, {1, 0, 0}}));
    REQUIRE(walk_root.add_key({1.0f, {3, 0, 0}}));
    auto& walk_a = walk->add_transform_track("A", channel::rotation);
    REQUIRE(walk_a.add_key({0.0f, {}, glm::quat(1, 0, 0, 0)}));
    REQUIRE(walk_a.add_key({1.0f, {}, about(90, {1, 0, 0})}));
    auto& walk_b = walk->add_transform_track("B", channel::scale);
    REQUIRE(walk_b.add_key({0.0f, {}, glm::quat(1, 0, 0, 0), {1, 1, 1}}));
    REQUIRE(walk_b.add_key({1.0f, {}, glm::quat(1, 0, 0, 0), {3, 3, 3}}));
    REQUIRE(walk->add_transform_track("Missing", channel::position).add_key({0.0f, {7, 7, 7}}));

    // "run": holds Root at x 5 and B at scale 5.
    auto run = anim_test::empty_animation("run", 1.0f);
    REQUIRE(run->add_transform_track("Root", channel::position).add_key({0.0f, {5, 0, 0}}));
    REQUIRE(run->add_transform_track("B", channel::scale).add_key({0.0f, {}, glm::quat(1, 0, 0, 0), {5, 5, 5}}));

    // "lean", additive on layer 1: Root y 0 -> 2 over 1 s (held at 0.5 s: +1 at full weight);
    // A's position, which no lerp instance writes, so the additive layer leaves it alone.
    auto lean = anim_test::empty_animation("lean", 1.0f);
    auto& lean_root = lean->add_transform_track("", channel::position);
    REQUIRE(lean_root.add_key({0.0f, {0, 0, 0}}));
    REQUIRE(lean_root.add_key({1.0f, {0, 2, 0}}));
    auto& lean_a = lean->add_transform_track("A", channel::position);
    REQUIRE(lean_a.add_key({0.0f, {0, 0, 0}}));
    REQUIRE(lean_a.add_key({1.0f, {0, 4, 0}}));

    // No instances: the controller has no effect at all.
    REQUIRE(controller.update(0.1f));
    check_transform(adapter, root, root_start);
    check_transform(adapter, a, a_start);
    check_transform(adapter, b, b_start);

    // walk alone, 0.5 s in: Root x = 1 + 2 * 0.5 = 2, A 45 deg about x, B scale 2.
    REQUIRE(controller.play_new(anim::animation_parameters(walk).set_looped()) == 0);
    REQUIRE(controller.update(0.5f));
    check_transform(adapter, root, {{2, 0, 0}, root_start.rotation, root_start.scale});
    check_transform(adapter, a, {a_start.position, about(45, {1, 0, 0}), a_start.scale});
    check_transform(adapter, b, {b_start.position, b_start.rotation, {2, 2, 2}});
    REQUIRE(controller.binding_errors().size() == 1);
    CHECK(controller.binding_errors()[0].message().find("'Missing'") != std::string::npos);

    // Cross-fade to run over 0.5 s, plus the additive lean at weight 0.5.
    REQUIRE(controller.play_new_exclusive(anim::animation_parameters(run).set_looped(), 0.5f) == 1);
    REQUIRE(controller.add_animation(
                anim::animation_parameters(lean).set_additive().set_layer(1).set_speed(0).set_time(0.5f).set_weight(
                    0.5f)) == 2);

    // 0.25 s later: walk at 0.75 with weight 0.5, run at 0.25 with weight 0.5.
    //   Root x: walk 1 + 2 * 0.75 = 2.5; run moves it halfway to 5 -> 3.75; lean adds
    //   (sample (0,1,0) - first key (0,0,0)) * 0.5 = y + 0.5.
    //   A: walk alone writes the rotation (first writer, full weight): 67.5 deg about x.
    //   B: scale 2.5 -> halfway to 5 = 3.75.
    REQUIRE(controller.update(0.25f));
    REQUIRE(controller.get_num_animations() == 3);
    CHECK(controller.get_animation_parameters(0)->weight == doctest::Approx(0.5f));
    CHECK(controller.get_animation_parameters(1)->weight == doctest::Approx(0.5f));
    check_transform(adapter, root, {{3.75f, 0.5f, 0}, root_start.rotation, root_start.scale});
    check_transform(adapter, a, {a_start.position, about(67.5f, {1, 0, 0}), a_start.scale});
    check_transform(adapter, b, {b_start.position, b_start.rotation, {3.75f, 3.75f, 3.75f}});

    // 0.25 s later walk reaches weight 0 and is removed before applying; run is at weight 1.
    //   Root (5, 0.5, 0); B scale 5; A's rotation is no longer written and keeps 67.5 deg.
    REQUIRE(controller.update(0.25f));
    REQUIRE(controller.get_num_animations() == 2);
    CHECK(controller.get_animation_parameters(0)->animation() == run);
    check_transform(adapter, root, {{5, 0.5f, 0}, root_start.rotation, root_start.scale});
    check_transform(adapter, a, {a_start.position, about(67.5f, {1, 0, 0}), a_start.scale});
    check_transform(adapter, b, {b_start.position, b_start.rotation, {5, 5, 5}});
    // B's origin in world space, composed by the scene graph itself:
    //   A.R * A.S * B.pos = 67.5 deg about x of (0, 0, 2) = (0, -2 sin 67.5, 2 cos 67.5)
    //   + A.pos           = (0, -0.8477591, 0.7653669)
    //   Root.R (30 deg about y): x = 0.7653669 sin 30, z = 0.7653669 cos 30; + Root.pos
    {
        const glm::vec3 w = fixture.world_origin(2);
        INFO("world origin of B ", w);
        // The rotations were blended by the default rotation interpolation, which stays within
        // 0.004 degrees of exact slerp (docs/resource.md): at a lever arm of 2 that is up to
        // 1.4e-4 in position, hence the wider tolerance here.
        CHECK(glm::all(
            glm::lessThanEqual(glm::abs(w - glm::vec3(5.3826834f, -0.3477591f, 0.6628301f)), glm::vec3(3e-4f))));
    }

    // Many more frames: the untouched channels do not drift through the matrix round trips.
    for (int i = 0; i < 600; ++i) REQUIRE(controller.update(1.0f / 60.0f));
    check_transform(adapter, root, {{5, 0.5f, 0}, root_start.rotation, root_start.scale});
    check_transform(adapter, b, {b_start.position, b_start.rotation, {5, 5, 5}});

    // The missing node was reported once, however many frames ran.
    CHECK(controller.binding_errors().size() == 1);
}

TEST_CASE_TEMPLATE_INVOKE(adapter_conformance, embedded_fixture);
#ifdef ANIM_HAVE_ASSIMP
TEST_CASE_TEMPLATE_INVOKE(adapter_conformance, assimp_fixture);
#endif
#ifdef ANIM_HAVE_OSG
TEST_CASE_TEMPLATE_INVOKE(adapter_conformance, osg_fixture);
#endif
