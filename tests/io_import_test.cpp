// The readers for every user (docs/io.md, "Scene-free reads"): clips plus a skeleton
// description without a scene, a user value-type list, a foreign scene graph built from the
// description, the file-index map, the rest pose, the parent check, and one root and naming
// rule across anim's glTF reader and assimp.

#include <anim/anim.hpp>
#include <anim/io/bvh.hpp>
#include <doctest/doctest.h>

#include "io_test_support.hpp"

#ifdef ANIM_TEST_HAVE_ASSIMP
#include <anim/io/assimp.hpp>
#include <anim/scene/adapters/assimp_adapter.hpp>
#endif
#ifdef ANIM_TEST_HAVE_TINYGLTF
#include <anim/io/gltf.hpp>
#endif

#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace {

// Hips (OFFSET 1 2 3, six channels) -> Arm (OFFSET 0 1 0, rotation) -> End Site (0 0 2).
// Hips' position channels replace its OFFSET: (0, 0, 0) at frame 0, (4, 5, 6) at frame 1;
// Arm turns from 0 to 90 degrees about y.
const std::string import_bvh_file = R"(HIERARCHY
ROOT Hips
{
  OFFSET 1 2 3
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Arm
  {
    OFFSET 0 1 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 0 2
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.5
0 0 0 0 0 0 0 0 0
4 5 6 0 0 0 0 0 90
)";

const glm::quat import_identity(1.0f, 0.0f, 0.0f, 0.0f);

bool import_same(const anim::transform& a, const anim::transform& b, float tolerance = 1e-5f) {
    return io_test::near(a.position, b.position, tolerance) && io_test::same_rotation(a.rotation, b.rotation) &&
           io_test::near(a.scale, b.scale, tolerance);
}

// A value-type list of the user's own: no double, int, bool, ...
using import_my_types = anim::type_list<float, glm::vec3, glm::quat>;

}  // namespace

TEST_CASE("import: read_bvh_text describes the tree without a scene") {
    auto r = anim::io::read_bvh_text(import_bvh_file, "small.bvh");
    REQUIRE_MESSAGE(r.ok(), r.error().message());
    CHECK(r->warnings.empty());
    const auto& nodes = r->skeleton.nodes;
    REQUIRE(nodes.size() == 3);
    CHECK(nodes[0].name == "Hips");
    CHECK(nodes[0].file_name == "Hips");
    CHECK(nodes[0].parent == anim::npos);
    CHECK(nodes[0].rest.position == glm::vec3(1, 2, 3));
    CHECK(nodes[0].file_index == 0);
    CHECK(nodes[1].name == "Arm");
    CHECK(nodes[1].parent == 0);
    CHECK(nodes[1].rest.position == glm::vec3(0, 1, 0));
    CHECK(nodes[1].file_index == 1);
    CHECK(nodes[2].name == "EndSite_Arm");
    CHECK(nodes[2].parent == 1);
    CHECK(nodes[2].rest.position == glm::vec3(0, 0, 2));
    CHECK(r->skeleton.models.empty());
    CHECK(r->skeleton.find("Arm") == 1);
    CHECK(r->skeleton.find("Leg") == anim::npos);
    REQUIRE(r->animations.size() == 1);
    CHECK(r->animations[0]->length() == 0.5f);
    CHECK(r->animations[0]->validate().ok());
}

TEST_CASE("import: the parent must be a node of the scene passed; overloads without a parent use its root") {
    anim::scene scene, other;
    auto wrong = anim::io::import_bvh_text(import_bvh_file, "small.bvh", scene, other.root());
    REQUIRE_FALSE(wrong.ok());
    CHECK(wrong.error().code() == anim::errc::invalid_argument);
    CHECK(wrong.error().message() == "small.bvh: the parent node '' is not a node of the scene passed to the import");
    CHECK(scene.root().child_count() == 0);
    CHECK(other.root().child_count() == 0);

    auto r = anim::io::import_bvh_text(import_bvh_file, "small.bvh", scene);
    REQUIRE_MESSAGE(r.ok(), r.error().message());
    REQUIRE(r->root);
    CHECK(r->root->parent() == &scene.root());
    // The map from file node index to created node, and the one parallel to the skeleton.
    REQUIRE(r->nodes.size() == 3);
    CHECK(r->nodes[0] == r->root);
    CHECK(r->node_of_file_index(1) == &r->root->child(0));
    CHECK(r->node_of_file_index(1)->name() == "Arm");
    CHECK(r->node_of_file_index(2) == &r->root->child(0).child(0));
    CHECK(r->node_of_file_index(3) == nullptr);
}

TEST_CASE("import: restore_rest_pose puts every node back at the file's rest transform exactly") {
    anim::scene scene;
    auto r = anim::io::import_bvh_text(import_bvh_file, "small.bvh", scene);
    REQUIRE_MESSAGE(r.ok(), r.error().message());
    anim::animation_controller controller(scene, *r->root);
    controller.play_new(anim::animation_parameters(r->animations[0]));
    REQUIRE(controller.update(0.25f));
    // Halfway: Hips at (2, 2.5, 3), Arm 45 degrees about y.
    CHECK(io_test::near(r->root->position(), glm::vec3(2.0f, 2.5f, 3.0f), 1e-6f));
    const float half = 3.14159265358979f / 8.0f;
    CHECK(io_test::same_rotation(r->root->child(0).rotation(), glm::quat(std::cos(half), 0, std::sin(half), 0)));
    r->restore_rest_pose();
    for (std::size_t i = 0; i < r->nodes.size(); ++i) {
        CHECK(r->nodes[i]->position() == r->skeleton.nodes[i].rest.position);
        CHECK(r->nodes[i]->rotation() == r->skeleton.nodes[i].rest.rotation);
        CHECK(r->nodes[i]->scale() == r->skeleton.nodes[i].rest.scale);
    }
    CHECK(r->root->position() == glm::vec3(1, 2, 3));
    CHECK(r->root->child(0).rotation() == import_identity);
}

TEST_CASE("import: a user value-type list imports into basic_scene<my_types> and plays on its controller") {
    anim::basic_scene<import_my_types> scene;
    auto r = anim::io::import_bvh_text(import_bvh_file, "small.bvh", scene);
    REQUIRE_MESSAGE(r.ok(), r.error().message());
    static_assert(std::is_same_v<decltype(r->animations[0]), std::shared_ptr<anim::basic_animation<import_my_types>>&>);
    anim::basic_embedded_controller<import_my_types> controller(scene, *r->root);
    controller.play_new(anim::basic_animation_parameters<anim::basic_animation<import_my_types>>(r->animations[0]));
    REQUIRE(controller.update(0.25f));
    // Halfway between the frames: Hips at (2, 2.5, 3), Arm 45 degrees about y.
    CHECK(io_test::near(r->root->position(), glm::vec3(2.0f, 2.5f, 3.0f), 1e-6f));
    const float half = 3.14159265358979f / 8.0f;
    CHECK(io_test::same_rotation(r->root->child(0).rotation(), glm::quat(std::cos(half), 0, std::sin(half), 0)));
    CHECK(controller.binding_errors().empty());
}

#ifdef ANIM_TEST_HAVE_ASSIMP
TEST_CASE("import: a foreign scene graph built from read_bvh plays the clip as the embedded scene does") {
    auto read = anim::io::read_bvh_text(import_bvh_file, "small.bvh");
    REQUIRE_MESSAGE(read.ok(), read.error().message());
    // The user's own graph (here assimp's aiNode tree) made from the description.
    aiScene foreign;
    std::vector<aiNode*> made;
    for (const auto& n : read->skeleton.nodes) {
        auto* node = new aiNode(n.name);
        node->mTransformation = anim::assimp_adapter::to_assimp(anim::compose_matrix(n.rest));
        if (n.parent == anim::npos)
            foreign.mRootNode = node;  // the scene deletes the tree
        else
            made[n.parent]->addChildren(1, &node);
        made.push_back(node);
    }
    anim::assimp_adapter adapter(foreign);
    anim::basic_animation_controller<anim::assimp_adapter> foreign_controller(adapter, made[0]);
    foreign_controller.play_new(anim::animation_parameters(read->animations[0]));

    anim::scene scene;
    auto imported = anim::io::import_bvh_text(import_bvh_file, "small.bvh", scene);
    REQUIRE_MESSAGE(imported.ok(), imported.error().message());
    anim::animation_controller controller(scene, *imported->root);
    controller.play_new(anim::animation_parameters(imported->animations[0]));
    // Steps to the times 0, 0.1, 0.25 and 0.4.
    for (const float dt : {0.0f, 0.1f, 0.15f, 0.15f}) {
        REQUIRE(foreign_controller.update(dt));
        REQUIRE(controller.update(dt));
        for (std::size_t i = 0; i < made.size(); ++i) {
            INFO("step ", dt, " node ", read->skeleton.nodes[i].name);
            CHECK(import_same(adapter.local_transform(made[i]), imported->nodes[i]->local_transform()));
        }
    }
    // Back to the rest pose through the description.
    read->skeleton.apply_rest_pose(
        [&](std::size_t i, const anim::transform& rest) { adapter.set_local_transform(made[i], rest); });
    CHECK(import_same(adapter.local_transform(made[0]), anim::transform{{1, 2, 3}, import_identity, {1, 1, 1}}));
    CHECK(foreign_controller.binding_errors().empty());
}

TEST_CASE("import: X/anim_test.x - a bone with no node of its name is left out with a warning") {
    if (io_test::models_dir().empty()) return;
    const std::string path = io_test::models_dir() + "/X/anim_test.x";
    anim::scene scene;
    auto r = anim::io::import_assimp(path, scene);
    REQUIRE_MESSAGE(r.ok(), r.error().message());
    REQUIRE_FALSE(r->warnings.empty());
    CHECK(r->warnings[0] ==
          path + ": mesh 'pCylinder1' has bone 'joint3' with no node of that name; the bone is left out");
    CHECK_FALSE(r->animations.empty());
    for (const auto& a : r->animations) CHECK(a->validate().ok());
}

TEST_CASE("import: LWS negative, unsorted key times - sorted, shifted to start at 0, with a warning") {
    if (io_test::models_dir().empty()) return;
    const std::string path = io_test::models_dir() + "/LWS/move_y_pre_ofrep_post_osc.lws";
    auto r = anim::io::read_assimp(path);
    REQUIRE_MESSAGE(r.ok(), r.error().message());
    REQUIRE_FALSE(r->animations.empty());
    for (const auto& a : r->animations) {
        const auto valid = a->validate();
        CHECK_MESSAGE(valid.ok(), valid.message());
    }
    bool shifted = false;
    for (const auto& w : r->warnings)
        if (w.find("every key is shifted by") != std::string::npos) shifted = true;
    CHECK(shifted);
}
#endif

#if defined(ANIM_TEST_HAVE_ASSIMP) && defined(ANIM_TEST_HAVE_TINYGLTF)
TEST_CASE("import: glTF through anim's reader and through assimp - same names and root; clips bind across") {
    if (io_test::models_dir().empty()) return;
    for (const char* file : {"/glTF2/simple_skin/simple_skin.gltf", "/glTF2/BoxTexcoords-glTF/boxTexcoords.gltf"}) {
        const std::string path = io_test::models_dir() + file;
        INFO(path);
        auto ours = anim::io::read_gltf(path);
        auto theirs = anim::io::read_assimp(path);
        REQUIRE_MESSAGE(ours.ok(), ours.error().message());
        REQUIRE_MESSAGE(theirs.ok(), theirs.error().message());
        // assimp adds nodes for nothing here; both trees have the same names and parents.
        REQUIRE(ours->skeleton.nodes.size() == theirs->skeleton.nodes.size());
        for (std::size_t i = 0; i < ours->skeleton.nodes.size(); ++i) {
            CHECK(ours->skeleton.nodes[i].name == theirs->skeleton.nodes[i].name);
            CHECK(ours->skeleton.nodes[i].parent == theirs->skeleton.nodes[i].parent);
        }
    }
    // simple_skin: unnamed nodes node0 -> node1 -> node2; boxTexcoords: three roots under ROOT.
    auto skin = anim::io::read_gltf(io_test::models_dir() + "/glTF2/simple_skin/simple_skin.gltf");
    REQUIRE(skin.ok());
    CHECK(skin->skeleton.nodes[0].name == "node0");
    CHECK(skin->skeleton.nodes[0].file_name.empty());
    CHECK(skin->skeleton.nodes[2].name == "node2");
    auto box = anim::io::read_gltf(io_test::models_dir() + "/glTF2/BoxTexcoords-glTF/boxTexcoords.gltf");
    REQUIRE(box.ok());
    CHECK(box->skeleton.nodes[0].name == "ROOT");
    CHECK(box->skeleton.nodes[0].file_index == anim::npos);
    CHECK(box->skeleton.nodes[1].name == "Cube");

    // simple_skin's clip from assimp plays on the scene anim's reader made, and the other way
    // round, to the same pose.
    const std::string path = io_test::models_dir() + "/glTF2/simple_skin/simple_skin.gltf";
    anim::scene a_scene, b_scene;
    auto a = anim::io::import_gltf(path, a_scene);
    auto b = anim::io::import_assimp(path, b_scene);
    REQUIRE_MESSAGE(a.ok(), a.error().message());
    REQUIRE_MESSAGE(b.ok(), b.error().message());
    anim::animation_controller on_a(a_scene, *a->root), on_b(b_scene, *b->root);
    on_a.play_new(anim::animation_parameters(b->animations[0]));
    on_b.play_new(anim::animation_parameters(a->animations[0]));
    REQUIRE(on_a.update(1.25f));
    REQUIRE(on_b.update(1.25f));
    CHECK(on_a.binding_errors().empty());
    CHECK(on_b.binding_errors().empty());
    const anim::scene_node& a2 = a->root->child(0).child(0);
    const anim::scene_node& b2 = b->root->child(0).child(0);
    CHECK(a2.name() == "node2");
    CHECK(b2.name() == "node2");
    CHECK(io_test::same_rotation(a2.rotation(), b2.rotation(), 1e-5f));
    CHECK_FALSE(io_test::same_rotation(a2.rotation(), import_identity, 1e-3f));  // the clip did move it
}

TEST_CASE("import: a user value-type list reads glTF; morph weights play on its controller") {
    if (io_test::models_dir().empty()) return;
    const std::string path =
        io_test::models_dir() + "/glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf";
    anim::basic_scene<import_my_types> scene;
    auto r = anim::io::import_gltf(path, scene);
    REQUIRE_MESSAGE(r.ok(), r.error().message());
    REQUIRE(r->models.size() == 1);
    anim::basic_embedded_controller<import_my_types> controller(scene, *r->root);
    controller.play_new(anim::basic_animation_parameters<anim::basic_animation<import_my_types>>(r->animations[0]));
    // The default-typed import of the same file, for the expected weights.
    anim::scene plain;
    auto d = anim::io::import_gltf(path, plain);
    REQUIRE(d.ok());
    anim::animation_controller plain_controller(plain, *d->root);
    plain_controller.play_new(anim::animation_parameters(d->animations[0]));
    REQUIRE(controller.update(1.0f));
    REQUIRE(plain_controller.update(1.0f));
    CHECK(r->models[0]->morph_weights() == d->models[0]->morph_weights());
    CHECK(controller.binding_errors().empty());
    r->restore_rest_pose();
    CHECK(r->models[0]->morph_weights() == r->skeleton.models[0].morph_weights);
}
#endif

#ifdef ANIM_TEST_HAVE_ASSIMP
#include <algorithm>
#include <filesystem>
#include <cctype>
#include <set>

namespace {

// Raw keys of one channel, sorted by time (stably, as the readers sort) and shifted.
template <class Key, class Convert>
auto import_sorted_keys(const Key* keys, unsigned n, double tps, float shift, Convert convert) {
    using T = decltype(convert(keys[0].mValue));
    std::vector<std::pair<float, T>> out;
    for (unsigned k = 0; k < n; ++k)
        out.emplace_back(static_cast<float>(keys[k].mTime / tps) + shift, convert(keys[k].mValue));
    std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    return out;
}

// At most 8 keys per channel, spread over the channel: at a key time (one not shared with a
// neighbour) the sample is the key; halfway to the next key it is the interpolation by hand.
template <class T, class Sample, class Between, class Same>
int import_check_keys(const std::vector<std::pair<float, T>>& keys, Sample sample, Between between, Same same) {
    int bad = 0;
    const std::size_t n = keys.size();
    const std::size_t step = std::max<std::size_t>(1, n / 8);
    for (std::size_t k = 0; k < n; k += step) {
        const bool shared =
            (k > 0 && keys[k - 1].first == keys[k].first) || (k + 1 < n && keys[k + 1].first == keys[k].first);
        if (!shared && !same(sample(keys[k].first), keys[k].second)) ++bad;
        if (k + 1 < n && keys[k + 1].first > keys[k].first && !shared &&
            (k + 2 >= n || keys[k + 2].first != keys[k + 1].first)) {
            const float mid = 0.5f * (keys[k].first + keys[k + 1].first);
            const float f = (mid - keys[k].first) / (keys[k + 1].first - keys[k].first);
            if (!same(sample(mid), between(keys[k].second, keys[k + 1].second, f))) ++bad;
        }
    }
    return bad;
}

// Every channel of `raw` against the track of the same node in `clip` (track names from the
// assimp read, `names`); `present_only`: channels the clip leaves out are not compared (the
// BVH reader leaves out assimp's one-key filler channels, docs/io.md).
int import_check_clip(const aiAnimation& raw, const anim::animation& clip, const std::vector<std::string>& names,
                      bool present_only, std::string& first) {
    const double tps = raw.mTicksPerSecond > 0 ? raw.mTicksPerSecond : 25.0;
    double earliest = 0.0;
    for (unsigned c = 0; c < raw.mNumChannels; ++c) {
        const aiNodeAnim& ch = *raw.mChannels[c];
        for (unsigned k = 0; k < ch.mNumPositionKeys; ++k)
            earliest = std::min(earliest, ch.mPositionKeys[k].mTime / tps);
        for (unsigned k = 0; k < ch.mNumRotationKeys; ++k)
            earliest = std::min(earliest, ch.mRotationKeys[k].mTime / tps);
        for (unsigned k = 0; k < ch.mNumScalingKeys; ++k) earliest = std::min(earliest, ch.mScalingKeys[k].mTime / tps);
    }
    const float shift = static_cast<float>(-earliest);
    int bad = 0;
    const auto vec = [](const aiVector3D& v) { return glm::vec3(v.x, v.y, v.z); };
    const auto quat = [](const aiQuaternion& q) { return glm::quat(q.w, q.x, q.y, q.z); };
    const auto lerp = [](glm::vec3 x, glm::vec3 y, float f) { return x + (y - x) * f; };
    // 1e-4 relative: float rounding of file units; rotations 1e-5 (io_test::same_rotation).
    const auto same_vec = [](glm::vec3 x, glm::vec3 y) { return io_test::near(x, y, 1e-4f); };
    const auto same_quat = [](glm::quat x, glm::quat y) { return io_test::same_rotation(x, y); };
    for (unsigned c = 0; c < raw.mNumChannels && c < names.size(); ++c) {
        const aiNodeAnim& ch = *raw.mChannels[c];
        const anim::transform_track* track = clip.find_transform_track(names[c]);
        if (!track) {
            if (first.empty()) first = "no track '" + names[c] + "'";
            ++bad;
            continue;
        }
        anim::transform_hint hint;
        const auto sample = [&](float t) { return track->sample(t, clip.length(), false, hint); };
        const auto has = [&](anim::channel x) {
            return !present_only || (track->channels() & x) != anim::channel::none;
        };
        const int before = bad;
        if (has(anim::channel::position))
            bad += import_check_keys(
                import_sorted_keys(ch.mPositionKeys, ch.mNumPositionKeys, tps, shift, vec),
                [&](float t) { return sample(t).position; }, lerp, same_vec);
        if (has(anim::channel::rotation))
            bad += import_check_keys(
                import_sorted_keys(ch.mRotationKeys, ch.mNumRotationKeys, tps, shift, quat),
                [&](float t) { return sample(t).rotation; }, io_test::slerp_by_hand, same_quat);
        if (has(anim::channel::scale))
            bad += import_check_keys(
                import_sorted_keys(ch.mScalingKeys, ch.mNumScalingKeys, tps, shift, vec),
                [&](float t) { return sample(t).scale; }, lerp, same_vec);
        if (bad != before && first.empty()) first = "channel '" + names[c] + "'";
    }
    return bad;
}

}  // namespace

TEST_CASE("import: every animated assimp-testmodels file - sampled poses match the raw keys in every reader") {
    if (io_test::models_dir().empty()) return;
    // The formats whose assimp readers produce node animations (docs/io.md, "The
    // assimp-testmodels sweep"); other files carry none.
    const std::set<std::string> animated_formats = {".bvh",     ".fbx", ".dae",  ".x",   ".gltf",
                                                    ".glb",     ".lws", ".ms3d", ".b3d", ".smd",
                                                    ".md5anim", ".irr", ".ase",  ".3ds", ".cob"};
    int files = 0, animated = 0;
    std::vector<std::string> unreadable;
    for (const auto& e : std::filesystem::recursive_directory_iterator(io_test::models_dir())) {
        if (!e.is_regular_file()) continue;
        std::string ext = e.path().extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(),
                       [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
        if (animated_formats.count(ext) == 0) continue;
        const std::string path = e.path().string();
        ++files;
        Assimp::Importer importer;
        importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_PRESERVE_PIVOTS, false);
        const aiScene* raw = importer.ReadFile(path, aiProcess_ValidateDataStructure);
        if (!raw) {
            unreadable.push_back(path + ": " + importer.GetErrorString());
            continue;
        }
        if (raw->mNumAnimations == 0) continue;
        ++animated;
        INFO(path);
        auto read = anim::io::read_assimp_scene(*raw, path);
        REQUIRE_MESSAGE(read.ok(), read.error().message());
        REQUIRE(read->animations.size() == raw->mNumAnimations);
        for (unsigned a = 0; a < raw->mNumAnimations; ++a) {
            const anim::animation& clip = *read->animations[a];
            CHECK_MESSAGE(clip.validate().ok(), clip.validate().message());
            // Track c carries the unique name of channel c's node (tracks are made in channel order).
            std::vector<std::string> names;
            for (const auto& t : clip.transform_tracks()) names.push_back(t.name());
            std::string first;
            CHECK_MESSAGE(import_check_clip(*raw->mAnimations[a], clip, names, false, first) == 0, "assimp: ", first);
            std::shared_ptr<anim::animation> own;
            if (ext == ".bvh") {
                auto r = anim::io::read_bvh(path);
                REQUIRE_MESSAGE(r.ok(), r.error().message());
                own = r->animations.at(a);
            }
#ifdef ANIM_TEST_HAVE_TINYGLTF
            if (ext == ".gltf" || ext == ".glb") {
                auto r = anim::io::read_gltf(path);
                REQUIRE_MESSAGE(r.ok(), r.error().message());
                own = r->animations.at(a);
            }
#endif
            if (own) {
                std::string own_first;
                CHECK_MESSAGE(import_check_clip(*raw->mAnimations[a], *own, names, true, own_first) == 0,
                              "anim's reader: ", own_first);
                CHECK(own->validate().ok());
            }
        }
    }
    MESSAGE(animated << " animated files of " << files << " in the animated formats; assimp cannot read "
                     << unreadable.size() << ":");
    for (const auto& u : unreadable) MESSAGE("  skipped: " << u);
    CHECK(animated > 10);
}
#endif
