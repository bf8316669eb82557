// anim/io/assimp.hpp on real files from Debian's assimp-testmodels. The expected values
// come from assimp directly (the raw aiScene), read here independently of the importer.
#if defined(ANIM_TEST_HAVE_ASSIMP) && defined(ANIM_ASSIMP_MODELS_DIR)

#include "io_test_support.hpp"

#include <anim/anim.hpp>
#include <anim/io/assimp.hpp>

#include <doctest/doctest.h>

#include <cstdio>
#include <functional>
#include <limits>
#include <fstream>
#include <set>
#include <sstream>

namespace {

using io_test::same_rotation;

struct raw_file {
    Assimp::Importer importer;
    const aiScene* scene = nullptr;
    explicit raw_file(const std::string& path) {
        importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_PRESERVE_PIVOTS, false);
        scene = importer.ReadFile(path, 0);
    }
};

glm::mat4 to_mat4(const aiMatrix4x4& m) {
    glm::mat4 r;  // aiMatrix4x4 is row-major: a1..a4 is the first row
    for (int row = 0; row < 4; ++row)
        for (int col = 0; col < 4; ++col) r[col][row] = m[static_cast<unsigned>(row)][static_cast<unsigned>(col)];
    return r;
}

// The embedded tree mirrors the aiNode tree: names, child order and world matrices.
void check_tree(const aiNode* raw, const anim::scene_node& node, const glm::mat4& raw_parent_world, int& mismatches) {
    const glm::mat4 raw_world = raw_parent_world * to_mat4(raw->mTransformation);
    if (node.name() != raw->mName.C_Str() || node.child_count() != raw->mNumChildren) {
        if (mismatches++ == 0) MESSAGE("node '" << raw->mName.C_Str() << "' vs '" << node.name() << "'");
        return;
    }
    const glm::mat4 w = node.world_matrix();
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
            if (std::abs(w[c][r] - raw_world[c][r]) > 1e-3f * std::max(1.0f, std::abs(raw_world[c][r]))) {
                if (mismatches++ == 0)
                    MESSAGE("world matrix of '" << node.name() << "' differs at [" << c << "][" << r << "]");
                return;
            }
    for (unsigned i = 0; i < raw->mNumChildren; ++i)
        check_tree(raw->mChildren[i], node.child(i), raw_world, mismatches);
}

// Every raw key: at its time the sample is the key; halfway to the next key it is the
// interpolation computed by hand. Counts the mismatches (one assertion per channel).
template <class RawKey, class Sample, class Convert, class Between, class Same>
int check_channel(const RawKey* keys, unsigned n, double tps, float length, Sample sample, Convert convert,
                  Between between, Same same, const std::string& what) {
    int bad = 0;
    for (unsigned k = 0; k < n; ++k) {
        const float t = static_cast<float>(keys[k].mTime / tps);
        const auto expected = convert(keys[k].mValue);
        if (!same(sample(t), expected) && bad++ == 0) MESSAGE(what << " key #" << k << " at " << t);
        if (k + 1 < n) {
            const float t1 = static_cast<float>(keys[k + 1].mTime / tps);
            const float mid = 0.5f * (t + t1);
            const float f = (mid - t) / (t1 - t);
            const auto expected_mid = between(expected, convert(keys[k + 1].mValue), f);
            if (!same(sample(mid), expected_mid) && bad++ == 0)
                MESSAGE(what << " between keys #" << k << " and #" << k + 1);
        }
    }
    (void)length;
    return bad;
}

// Imports `relative` and checks hierarchy, bones and every key of every channel against
// the raw file. Returns the import for further checks.
anim::io::import_result check_against_raw(const std::string& relative, anim::scene& scene, anim::scene_node& holder,
                                          const raw_file& raw) {
    const std::string path = io_test::models_dir() + "/" + relative;
    REQUIRE_MESSAGE(raw.scene, path);
    auto imported = anim::io::import_assimp(path, scene, holder);
    REQUIRE_MESSAGE(imported.ok(), imported.error().message());
    const anim::io::import_result& r = *imported;
    REQUIRE(r.root);
    CHECK(r.root->parent() == &holder);

    int tree_mismatches = 0;
    check_tree(raw.scene->mRootNode, *r.root, glm::mat4(1.0f), tree_mismatches);
    CHECK(tree_mismatches == 0);

    // Bones: the node carrying a skinned mesh holds a model whose bones are the mesh's.
    std::function<void(const aiNode*)> check_bones = [&](const aiNode* n) {
        for (unsigned m = 0; m < n->mNumMeshes; ++m) {
            const aiMesh* mesh = raw.scene->mMeshes[n->mMeshes[m]];
            if (!mesh->mNumBones) continue;
            const anim::scene_node* node =
                r.root->name() == n->mName.C_Str() ? r.root : r.root->find_descendant(n->mName.C_Str());
            REQUIRE(node);
            const anim::animated_model* model = node->animated_model_component();
            REQUIRE(model);
            std::set<std::string> expected, got;
            for (unsigned b = 0; b < mesh->mNumBones; ++b) expected.insert(mesh->mBones[b]->mName.C_Str());
            for (std::size_t b = 0; b < model->bone_count(); ++b) got.insert(model->bone_node(b).name());
            CHECK(got == expected);
        }
        for (unsigned c = 0; c < n->mNumChildren; ++c) check_bones(n->mChildren[c]);
    };
    check_bones(raw.scene->mRootNode);

    REQUIRE(r.animations.size() == raw.scene->mNumAnimations);
    for (unsigned a = 0; a < raw.scene->mNumAnimations; ++a) {
        const aiAnimation& ra = *raw.scene->mAnimations[a];
        const anim::animation& anim_a = *r.animations[a];
        const double tps = ra.mTicksPerSecond > 0 ? ra.mTicksPerSecond : 25.0;
        CHECK(anim_a.name() == ra.mName.C_Str());
        CHECK(anim_a.length() == doctest::Approx(ra.mDuration / tps));
        CHECK(anim_a.transform_tracks().size() == ra.mNumChannels);
        for (unsigned c = 0; c < ra.mNumChannels; ++c) {
            const aiNodeAnim& ch = *ra.mChannels[c];
            const anim::transform_track* track = anim_a.find_transform_track(ch.mNodeName.C_Str());
            REQUIRE_MESSAGE(track, ch.mNodeName.C_Str());
            anim::channel expected_mask = anim::channel::none;
            if (ch.mNumPositionKeys) expected_mask = expected_mask | anim::channel::position;
            if (ch.mNumRotationKeys) expected_mask = expected_mask | anim::channel::rotation;
            if (ch.mNumScalingKeys) expected_mask = expected_mask | anim::channel::scale;
            CHECK(track->channels() == expected_mask);
            CHECK(track->position_times().size() == ch.mNumPositionKeys);
            CHECK(track->rotation_times().size() == ch.mNumRotationKeys);
            anim::transform_hint hint;
            auto sample = [&](float t) { return track->sample(t, anim_a.length(), false, hint); };
            auto vec = [](const aiVector3D& v) { return glm::vec3(v.x, v.y, v.z); };
            auto lerp = [](glm::vec3 x, glm::vec3 y, float f) { return x + (y - x) * f; };
            // Positions in file units (centimetres in BVH): 1e-4 relative is float rounding.
            auto same_vec = [](glm::vec3 x, glm::vec3 y) { return io_test::near(x, y, 1e-4f); };
            const std::string name = ch.mNodeName.C_Str();
            CHECK(check_channel(
                      ch.mPositionKeys, ch.mNumPositionKeys, tps, anim_a.length(),
                      [&](float t) { return sample(t).position; }, vec, lerp, same_vec, name + " position") == 0);
            CHECK(check_channel(
                      ch.mRotationKeys, ch.mNumRotationKeys, tps, anim_a.length(),
                      [&](float t) { return sample(t).rotation; },
                      [](const aiQuaternion& q) { return glm::quat(q.w, q.x, q.y, q.z); }, io_test::slerp_by_hand,
                      [](glm::quat x, glm::quat y) { return same_rotation(x, y); }, name + " rotation") == 0);
            CHECK(check_channel(
                      ch.mScalingKeys, ch.mNumScalingKeys, tps, anim_a.length(),
                      [&](float t) { return sample(t).scale; }, vec, lerp, same_vec, name + " scale") == 0);
        }
    }
    return std::move(*imported);
}

}  // namespace

TEST_CASE("assimp: BVH 01_01 motion capture - 31 tracks, about 23 s, keys and hierarchy as in the file") {
    raw_file raw(io_test::models_dir() + "/BVH/01_01.bvh");
    anim::scene scene;
    anim::scene_node& holder = scene.root().create_child("Holder");
    auto r = check_against_raw("BVH/01_01.bvh", scene, holder, raw);
    REQUIRE(r.animations.size() == 1);
    const anim::animation& a = *r.animations[0];
    CHECK(a.transform_tracks().size() == 31);
    CHECK(a.length() == doctest::Approx(2751.0 / 120.0));  // 2752 frames at 120 Hz
    CHECK(r.root->name() == "Hips");
    // The motion moves the hips (position) and rotates every joint; the others keep one
    // position key (the joint offset).
    CHECK(a.find_transform_track("Hips")->position_times().size() == 2752);
    CHECK(a.find_transform_track("LeftLeg")->position_times().size() == 1);

    // Played through a controller: the scene's Hips follow the keys.
    anim::animation_controller controller(scene, holder);
    controller.play_new(anim::animation_parameters(r.animations[0]));
    REQUIRE(controller.update(1.0f));
    const aiNodeAnim* hips = raw.scene->mAnimations[0]->mChannels[0];
    REQUIRE(std::string(hips->mNodeName.C_Str()) == "Hips");
    const aiVector3D p120 = hips->mPositionKeys[120].mValue;  // frame 120 = 1 s
    CHECK(io_test::near(r.root->position(), {p120.x, p120.y, p120.z}, 1e-4f));
    const aiQuaternion q120 = hips->mRotationKeys[120].mValue;
    CHECK(same_rotation(r.root->rotation(), glm::quat(q120.w, q120.x, q120.y, q120.z)));
}

TEST_CASE("assimp: FBX animation_with_skeleton - skeleton, bones of the skinned cube, every key") {
    raw_file raw(io_test::models_dir() + "/FBX/animation_with_skeleton.fbx");
    anim::scene scene;
    anim::scene_node& holder = scene.root().create_child("Holder");
    auto r = check_against_raw("FBX/animation_with_skeleton.fbx", scene, holder, raw);
    REQUIRE(r.animations.size() == 1);
    CHECK(r.animations[0]->length() == doctest::Approx(20.0 / 24.0));
    const anim::scene_node* cube = r.root->find_descendant("Cube");
    REQUIRE(cube);
    REQUIRE(cube->animated_model_component());
    CHECK(cube->animated_model_component()->bone_count() == 14);
    REQUIRE(r.models.size() == 1);
    CHECK(r.models[0] == cube->animated_model_component());
}

TEST_CASE("assimp: Collada box_nested_animation - nested bone animated in seconds from ticks") {
    raw_file raw(io_test::models_dir() + "/Collada/box_nested_animation.dae");
    anim::scene scene;
    anim::scene_node& holder = scene.root().create_child("Holder");
    auto r = check_against_raw("Collada/box_nested_animation.dae", scene, holder, raw);
    REQUIRE(r.animations.size() == 1);
    const auto* bone = r.animations[0]->find_transform_track("Armature_Bone");
    REQUIRE(bone);
    CHECK(bone->rotation_times().size() == 40);
    CHECK(bone->rotation_times()[0] == doctest::Approx(41.6666 / 1000.0).epsilon(1e-4));
}

TEST_CASE("assimp: glTF morph animation reaches the model's morph weights through a controller") {
    const std::string rel = "glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf";
    raw_file raw(io_test::models_dir() + "/" + rel);
    REQUIRE(raw.scene);
    anim::scene scene;
    anim::scene_node& holder = scene.root().create_child("Holder");
    auto r = anim::io::import_assimp(io_test::models_dir() + "/" + rel, scene, holder);
    REQUIRE_MESSAGE(r.ok(), r.error().message());
    REQUIRE(r->animations.size() == 1);
    const anim::animation& a = *r->animations[0];
    REQUIRE(a.variant_tracks().size() == 2);
    const auto* w1 = a.find_variant_track("@AnimatedModel/Morphs/1");
    REQUIRE(w1);
    const aiMeshMorphAnim& raw_morph = *raw.scene->mAnimations[0]->mMorphMeshChannels[0];
    const double tps = raw.scene->mAnimations[0]->mTicksPerSecond;
    REQUIRE(w1->size() == raw_morph.mNumKeys);
    // Key 30 and the point halfway to key 31, for target 1.
    auto weight_of = [&](unsigned k, unsigned target) {
        for (unsigned v = 0; v < raw_morph.mKeys[k].mNumValuesAndWeights; ++v)
            if (raw_morph.mKeys[k].mValues[v] == target) return static_cast<float>(raw_morph.mKeys[k].mWeights[v]);
        return 0.0f;
    };
    const float t30 = static_cast<float>(raw_morph.mKeys[30].mTime / tps);
    const float t31 = static_cast<float>(raw_morph.mKeys[31].mTime / tps);
    anim::animation_controller controller(scene, *r->root);
    controller.play_new(anim::animation_parameters(r->animations[0]));
    REQUIRE(controller.update(t30));
    const anim::animated_model* model = r->root->animated_model_component();
    REQUIRE(model);
    REQUIRE(model->morph_count() == 2);
    CHECK(model->morph_weights()[1] == doctest::Approx(weight_of(30, 1)).epsilon(1e-5));
    REQUIRE(controller.update(0.5f * (t31 - t30)));
    CHECK(model->morph_weights()[1] == doctest::Approx(0.5f * (weight_of(30, 1) + weight_of(31, 1))).epsilon(1e-4));
}

TEST_CASE("assimp: a broken or missing file is an error naming it, and nothing is created") {
    anim::scene scene;
    anim::scene_node& holder = scene.root().create_child("Holder");
    auto missing = anim::io::import_assimp("no/such/file.bvh", scene, holder);
    REQUIRE_FALSE(missing.ok());
    CHECK(missing.error().message().rfind("no/such/file.bvh: ", 0) == 0);

    // A BVH whose motion section is cut off in the middle of a frame.
    std::ifstream src(io_test::models_dir() + "/BVH/01_01.bvh");
    std::stringstream text;
    text << src.rdbuf();
    const std::string cut = text.str().substr(0, text.str().size() / 2);
    const std::string path = "io_assimp_test_cut.bvh";
    std::ofstream(path) << cut.substr(0, cut.find_last_of(' '));
    auto broken = anim::io::import_assimp(path, scene, holder);
    std::remove(path.c_str());
    REQUIRE_FALSE(broken.ok());
    CHECK(broken.error().message().rfind(path + ": ", 0) == 0);
    CHECK(holder.child_count() == 0);
}

TEST_CASE("assimp: a node transform that is not finite or out of bounds is an error naming the node") {
    const std::string path = io_test::models_dir() + "/Collada/box_nested_animation.dae";
    raw_file raw(path);
    REQUIRE(raw.scene);
    REQUIRE(raw.scene->mRootNode->mNumChildren > 0);
    // The importer owns the scene; it is altered in place to make the bad file.
    aiNode* child = raw.scene->mRootNode->mChildren[0];
    const std::string name = child->mName.C_Str();
    const aiMatrix4x4 good = child->mTransformation;
    anim::scene scene;
    anim::scene_node& holder = scene.root().create_child("Holder");

    // Node #1 in depth-first order (the root is #0), element a4 = row 0, column 3.
    child->mTransformation.a4 = std::numeric_limits<float>::quiet_NaN();
    auto nan = anim::io::import_assimp_scene(*raw.scene, path, holder);
    REQUIRE_FALSE(nan.ok());
    CHECK(nan.error().code() == anim::errc::non_finite);
    CHECK(nan.error().message() ==
          path + ": node #1 '" + name + "': transformation matrix element [0][3] is not a finite float");
    CHECK(holder.child_count() == 0);

    // A translation of 1e30 is finite but beyond the key bound of +-1e18.
    child->mTransformation = good;
    child->mTransformation.b4 = 1e30f;
    auto far = anim::io::read_assimp_scene(*raw.scene, path);
    REQUIRE_FALSE(far.ok());
    CHECK(far.error().code() == anim::errc::parse_error);
    CHECK(far.error().message() ==
          path + ": node #1 '" + name + "': transformation matrix has a translation or scale beyond +-1e18");

    // Scale 0 on every axis leaves the rotation undetermined: identity, as the glTF reader does,
    // with the translation (1, 2, 3) of column 3 kept.
    child->mTransformation = aiMatrix4x4(0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0, 1);
    auto flat = anim::io::read_assimp_scene(*raw.scene, path);
    REQUIRE_MESSAGE(flat.ok(), flat.error().message());
    const anim::transform& rest = flat->skeleton.nodes.at(1).rest;
    CHECK(rest.position == glm::vec3(1.0f, 2.0f, 3.0f));
    CHECK(rest.rotation == glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
    CHECK(rest.scale == glm::vec3(0.0f));

    child->mTransformation = good;
    auto again = anim::io::import_assimp_scene(*raw.scene, path, holder);
    REQUIRE_MESSAGE(again.ok(), again.error().message());
    CHECK(holder.child_count() > 0);
}

#endif
