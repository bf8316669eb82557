// What the assimp and OpenSceneGraph adapters do beyond the shared conformance test
// (adapter_conformance_test.cpp): skeletons, morphs, attributes and their errors.

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include "test_support.hpp"

#ifdef ANIM_HAVE_ASSIMP
#include <anim/scene/adapters/assimp_adapter.hpp>
#endif
#ifdef ANIM_HAVE_OSG
#include <anim/scene/adapters/osg_adapter.hpp>
#endif

#include <memory>
#include <string>

namespace {

struct deferred_bones : anim::default_policies {
    static constexpr bool defer_bone_evaluation = true;
};

[[maybe_unused]] bool contains(const std::string& text, const char* part) {
    return text.find(part) != std::string::npos;
}

}  // namespace

#ifdef ANIM_HAVE_ASSIMP

namespace {

// Model (one mesh with bones Hips and Spine and two morph targets)
//   Hips
//     Spine
//   Prop
struct assimp_model {
    std::unique_ptr<aiScene> scene = std::make_unique<aiScene>();
    aiNode* model = new aiNode("Model");
    aiNode* hips = new aiNode("Hips");
    aiNode* spine = new aiNode("Spine");
    aiNode* prop = new aiNode("Prop");
    aiMesh* mesh = new aiMesh;

    assimp_model() {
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
        mesh->mBones[0]->mName = aiString("Spine");
        mesh->mBones[1]->mName = aiString("Hips");
        mesh->mNumAnimMeshes = 2;
        mesh->mAnimMeshes = new aiAnimMesh* [2] { new aiAnimMesh, new aiAnimMesh };
    }
};

aiVector3D position_of(const aiNode* n) {
    return {n->mTransformation.a4, n->mTransformation.b4, n->mTransformation.c4};
}

}  // namespace

TEST_CASE("assimp adapter: mesh bones form the skeleton of their node; bone tracks wait for the pose step") {
    assimp_model m;
    anim::assimp_adapter adapter(*m.scene);
    const auto skeleton = adapter.skeleton(m.model);
    REQUIRE(skeleton != nullptr);
    REQUIRE(adapter.bone_count(skeleton) == 2);
    CHECK(adapter.bone_node(skeleton, 0) == m.spine);  // in the mesh's bone order
    CHECK(adapter.bone_node(skeleton, 1) == m.hips);
    CHECK(adapter.skeleton(m.hips) == nullptr);

    auto a = anim_test::empty_animation("A");
    REQUIRE(a->add_transform_track("Spine", anim::channel::position).add_key({0.0f, {1, 2, 3}}));
    REQUIRE(a->add_transform_track("Prop", anim::channel::position).add_key({0.0f, {4, 5, 6}}));
    anim::basic_animation_controller<anim::assimp_adapter, deferred_bones> controller(adapter, m.model);
    REQUIRE(controller.add_animation(anim::animation_parameters(a)) == 0);
    REQUIRE(controller.update(0.0f));
    CHECK(position_of(m.prop) == aiVector3D(4, 5, 6));   // plain node: written by update
    CHECK(position_of(m.spine) == aiVector3D(0, 0, 0));  // bone: waits for evaluate_bones
    controller.evaluate_bones();
    CHECK(position_of(m.spine) == aiVector3D(1, 2, 3));
    CHECK(controller.binding_errors().empty());
}

TEST_CASE("assimp adapter: morph weights and node attributes; unresolvable paths are reported") {
    assimp_model m;
    auto a = anim_test::empty_animation("A");
    REQUIRE(a->add_variant_track<float>("@AnimatedModel/Morphs/1")->add_key(0.0f, 0.75f));
    REQUIRE(a->add_variant_track<glm::vec3>("Prop/@/Position")->add_key(0.0f, glm::vec3(7, 8, 9)));
    REQUIRE(a->add_variant_track<glm::quat>("Prop/@/Rotation")->add_key(0.0f, glm::quat(0, 0, 0, 1)));
    REQUIRE(a->add_variant_track<float>("@AnimatedModel/Morphs/2")->add_key(0.0f, 1.0f));
    REQUIRE(a->add_variant_track<float>("@/Position")->add_key(0.0f, 1.0f));
    REQUIRE(a->add_variant_track<float>("@/Colour")->add_key(0.0f, 1.0f));
    anim::basic_animation_controller<anim::assimp_adapter> controller(*m.scene, *m.model);
    REQUIRE(controller.add_animation(anim::animation_parameters(a)) == 0);
    REQUIRE(controller.update(0.0f));
    CHECK(m.mesh->mAnimMeshes[1]->mWeight == 0.75f);
    CHECK(m.mesh->mAnimMeshes[0]->mWeight == 0.0f);
    CHECK(position_of(m.prop) == aiVector3D(7, 8, 9));
    // 180 deg about z: x and y axes flip.
    CHECK(m.prop->mTransformation.a1 == doctest::Approx(-1.0f));
    CHECK(m.prop->mTransformation.b2 == doctest::Approx(-1.0f));
    CHECK(m.prop->mTransformation.c3 == doctest::Approx(1.0f));

    const auto& errors = controller.binding_errors();
    REQUIRE(errors.size() == 3);
    CHECK(contains(errors[0].message(), "has no morph 2 (it has 2)"));
    CHECK(errors[1].code() == anim::errc::type_mismatch);
    CHECK(contains(errors[1].message(), "'Position'"));
    CHECK(contains(errors[2].message(), "no attribute 'Colour'"));
}

TEST_CASE("assimp adapter: structure changes are announced, then bindings follow") {
    assimp_model m;
    anim::assimp_adapter adapter(*m.scene);
    auto a = anim_test::empty_animation("A");
    REQUIRE(a->add_transform_track("Late", anim::channel::position).add_key({0.0f, {1, 1, 1}}));
    anim::basic_animation_controller<anim::assimp_adapter> controller(adapter, m.model);
    REQUIRE(controller.add_animation(anim::animation_parameters(a)) == 0);
    REQUIRE(controller.update(0.0f));
    REQUIRE(controller.binding_errors().size() == 1);

    aiNode* late = new aiNode("Late");
    m.prop->addChildren(1, &late);
    const auto before = controller.adapter().structure_version();
    controller.adapter().notify_structure_changed();
    CHECK(controller.adapter().structure_version() == before + 1);
    REQUIRE(controller.update(0.0f));
    CHECK(position_of(late) == aiVector3D(1, 1, 1));
}

#endif  // ANIM_HAVE_ASSIMP

#ifdef ANIM_HAVE_OSG

TEST_CASE("OpenSceneGraph adapter: transform attributes on transform nodes; plain groups have none") {
    osg::ref_ptr<osg::Group> world = new osg::Group;
    osg::ref_ptr<osg::PositionAttitudeTransform> actor = new osg::PositionAttitudeTransform;
    osg::ref_ptr<osg::Group> folder = new osg::Group;
    osg::ref_ptr<osg::MatrixTransform> prop = new osg::MatrixTransform;
    world->setName("World");
    actor->setName("Actor");
    folder->setName("Folder");
    prop->setName("Prop");
    world->addChild(actor);
    actor->addChild(folder);
    folder->addChild(prop);

    anim::osg_adapter adapter(*world);
    CHECK(adapter.parent(prop.get()) == folder.get());
    CHECK(adapter.child_count(prop.get()) == 0);
    CHECK(adapter.local_transform(folder.get()) == anim::transform{});

    auto a = anim_test::empty_animation("A");
    REQUIRE(a->add_variant_track<glm::vec3>("@/Scale")->add_key(0.0f, glm::vec3(2, 3, 4)));
    REQUIRE(a->add_variant_track<glm::vec3>("Folder/Prop/@/Position")->add_key(0.0f, glm::vec3(1, 2, 3)));
    REQUIRE(a->add_variant_track<glm::vec3>("Folder/@/Position")->add_key(0.0f, glm::vec3(1, 2, 3)));
    REQUIRE(a->add_variant_track<glm::vec3>("@Light/Colour")->add_key(0.0f, glm::vec3(1, 2, 3)));
    // A transform track that finds a plain group binds but has nothing to write.
    REQUIRE(a->add_transform_track("Folder", anim::channel::position).add_key({0.0f, {5, 5, 5}}));
    anim::basic_animation_controller<anim::osg_adapter> controller(adapter, actor.get());
    REQUIRE(controller.add_animation(anim::animation_parameters(a)) == 0);
    REQUIRE(controller.update(0.0f));
    CHECK(actor->getScale() == osg::Vec3d(2, 3, 4));
    CHECK(prop->getMatrix().getTrans() == osg::Vec3d(1, 2, 3));
    const auto& errors = controller.binding_errors();
    REQUIRE(errors.size() == 2);
    CHECK(contains(errors[0].message(), "'Folder' is a Group, not a MatrixTransform or PositionAttitudeTransform"));
    CHECK(contains(errors[1].message(), "no component 'Light'"));
}

#endif  // ANIM_HAVE_OSG
