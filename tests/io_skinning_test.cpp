// docs/io.md, "Skinning": inverse bind matrices imported from glTF skins and assimp bones,
// and the skinning matrices the animated model computes from them after playing a clip,
// compared with an independent computation from the raw file (tinygltf / assimp read here,
// the pose at time t sampled by hand from the file's keys).

#include "io_test_support.hpp"

#include <anim/anim.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#if defined(ANIM_TEST_HAVE_TINYGLTF) || defined(ANIM_TEST_HAVE_ASSIMP)
namespace {

/// Element-wise, relative to the largest element of `expected` (FBX files are in centimetres).
bool skin_near(const glm::mat4& actual, const glm::mat4& expected, float tolerance) {
    float scale = 1.0f;
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) scale = std::max(scale, std::abs(expected[c][r]));
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
            if (!(std::abs(actual[c][r] - expected[c][r]) <= tolerance * scale)) return false;
    return true;
}

/// T * R * S from its parts, with glm's own functions.
glm::mat4 trs(const glm::vec3& t, const glm::quat& r, const glm::vec3& s) {
    glm::mat4 m = glm::mat4_cast(r);
    glm::mat4 scale(1.0f);
    scale[0][0] = s.x, scale[1][1] = s.y, scale[2][2] = s.z;
    m = m * scale;
    m[3] = glm::vec4(t, 1.0f);
    return m;
}

/// Index of the key interval holding t in `times` and the fraction within it; times clamp.
std::pair<std::size_t, float> bracket(const std::vector<float>& times, float t) {
    if (times.size() < 2 || t <= times.front()) return {0, 0.0f};
    if (t >= times.back()) return {times.size() - 1, 0.0f};
    std::size_t k = 0;
    while (times[k + 1] <= t) ++k;
    return {k, (t - times[k]) / (times[k + 1] - times[k])};
}

}  // namespace
#endif

#if defined(ANIM_TEST_HAVE_TINYGLTF)
#include <anim/io/gltf.hpp>

namespace {

glm::vec3 skin_vec3(const std::vector<double>& v) {
    return {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
}

std::vector<float> skin_raw_floats(const tinygltf::Model& m, int accessor) {
    const auto& acc = m.accessors[static_cast<std::size_t>(accessor)];
    const auto& view = m.bufferViews[static_cast<std::size_t>(acc.bufferView)];
    const auto& buf = m.buffers[static_cast<std::size_t>(view.buffer)].data;
    const int comps = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(acc.type));
    const std::size_t stride = view.byteStride ? view.byteStride : static_cast<std::size_t>(comps) * 4;
    std::vector<float> out;
    for (std::size_t e = 0; e < acc.count; ++e)
        for (int c = 0; c < comps; ++c) {
            float v;
            std::memcpy(
                &v, buf.data() + view.byteOffset + acc.byteOffset + e * stride + static_cast<std::size_t>(c) * 4, 4);
            out.push_back(v);
        }
    return out;
}

/// The skinning matrices of skin 0 of simple_skin at time t, from the raw file alone: node
/// TRS, the animation's rotation keys of its one channel sampled by hand (LINEAR: slerp),
/// inverse(world(mesh node)) x world(joint) x inverse bind.
std::vector<glm::mat4> simple_skin_expected(const tinygltf::Model& m, float t) {
    const std::size_t count = m.nodes.size();
    std::vector<glm::mat4> local(count);
    std::vector<int> parent(count, -1);
    for (std::size_t i = 0; i < count; ++i) {
        const auto& n = m.nodes[i];
        glm::vec3 p(0.0f), s(1.0f);
        glm::quat r(1.0f, 0.0f, 0.0f, 0.0f);
        if (n.translation.size() == 3) p = skin_vec3(n.translation);
        if (n.rotation.size() == 4)
            r = glm::quat(static_cast<float>(n.rotation[3]), static_cast<float>(n.rotation[0]),
                          static_cast<float>(n.rotation[1]), static_cast<float>(n.rotation[2]));
        if (n.scale.size() == 3) s = skin_vec3(n.scale);
        local[i] = trs(p, r, s);
        for (int c : n.children) parent[static_cast<std::size_t>(c)] = static_cast<int>(i);
    }
    const auto& channel = m.animations[0].channels[0];
    REQUIRE(channel.target_path == "rotation");
    const auto& sampler = m.animations[0].samplers[static_cast<std::size_t>(channel.sampler)];
    REQUIRE(sampler.interpolation == "LINEAR");
    const std::vector<float> times = skin_raw_floats(m, sampler.input);
    const std::vector<float> values = skin_raw_floats(m, sampler.output);
    const auto [k, f] = bracket(times, t);
    const auto key = [&](std::size_t i) {
        return glm::quat(values[4 * i + 3], values[4 * i], values[4 * i + 1], values[4 * i + 2]);
    };
    const glm::quat r = f == 0.0f ? key(k) : io_test::slerp_by_hand(key(k), key(k + 1), f);
    const auto& target = m.nodes[static_cast<std::size_t>(channel.target_node)];
    glm::vec3 p(0.0f);
    if (target.translation.size() == 3) p = skin_vec3(target.translation);
    local[static_cast<std::size_t>(channel.target_node)] = trs(p, glm::normalize(r), glm::vec3(1.0f));

    const auto world = [&](int i) {
        glm::mat4 w(1.0f);
        for (; i >= 0; i = parent[static_cast<std::size_t>(i)]) w = local[static_cast<std::size_t>(i)] * w;
        return w;
    };
    const auto& skin = m.skins[0];
    const std::vector<float> binds = skin_raw_floats(m, skin.inverseBindMatrices);
    int mesh_node = -1;
    for (std::size_t i = 0; i < count; ++i)
        if (m.nodes[i].skin == 0) mesh_node = static_cast<int>(i);
    std::vector<glm::mat4> out;
    for (std::size_t j = 0; j < skin.joints.size(); ++j) {
        glm::mat4 bind;
        for (int c = 0; c < 4; ++c)
            for (int row = 0; row < 4; ++row) bind[c][row] = binds[16 * j + static_cast<std::size_t>(4 * c + row)];
        out.push_back(glm::inverse(world(mesh_node)) * world(skin.joints[j]) * bind);
    }
    return out;
}

tinygltf::Model skin_raw_model(const std::string& path) {
    tinygltf::TinyGLTF loader;
    tinygltf::Model m;
    std::string err, warn;
    REQUIRE_MESSAGE(loader.LoadASCIIFromFile(&m, &err, &warn, path), err);
    return m;
}

}  // namespace

#if defined(ANIM_ASSIMP_MODELS_DIR)
TEST_CASE("glTF simple_skin: skinning matrices at time t match the file's joints, keys and inverse binds") {
    const std::string path = io_test::models_dir() + "/glTF2/simple_skin/simple_skin.gltf";
    const tinygltf::Model raw = skin_raw_model(path);
    anim::scene scene;
    auto r = anim::io::import_gltf(path, scene, scene.root());
    REQUIRE_MESSAGE(r, r.error().message());
    REQUIRE(r->models.size() == 1);
    anim::animated_model& model = *r->models[0];
    REQUIRE(model.bone_count() == raw.skins[0].joints.size());
    REQUIRE(model.inverse_bind_matrices().size() == model.bone_count());
    // Stored as read: the file's floats, column-major.
    const std::vector<float> binds = skin_raw_floats(raw, raw.skins[0].inverseBindMatrices);
    for (std::size_t j = 0; j < model.bone_count(); ++j)
        for (int c = 0; c < 4; ++c)
            for (int row = 0; row < 4; ++row)
                CHECK(model.inverse_bind_matrices()[j][c][row] ==
                      binds[16 * j + static_cast<std::size_t>(4 * c + row)]);

    // 2e-4 of the largest element: the default rotation interpolation is within 0.004 degrees
    // (7e-5 rad) of exact slerp (docs/resource.md, "Rotation accuracy contract"), and the
    // joints sit up to 2 units from the rotated node; the rest is float rounding.
    const float tolerance = 2e-4f;
    SUBCASE("controller on the model's node: bone evaluation updates the matrices") {
        anim::animation_controller ctrl(scene, model.node());
        for (const float t : {0.0f, 0.7f, 1.3f, 2.25f, 3.9f, 5.5f}) {
            CAPTURE(t);
            ctrl.stop_all();
            REQUIRE(ctrl.update(0.0f));
            REQUIRE(ctrl.add_animation(anim::animation_parameters(r->animations[0]).set_time(t)) != anim::npos);
            REQUIRE(ctrl.update(0.0f));
            const auto expected = simple_skin_expected(raw, t);
            REQUIRE(model.skinning_matrices().size() == expected.size());
            for (std::size_t j = 0; j < expected.size(); ++j)
                CHECK(skin_near(model.skinning_matrices()[j], expected[j], tolerance));
        }
    }
    SUBCASE("controller on result.root: the joints are plain nodes, the matrices updated by hand") {
        anim::animation_controller ctrl(scene, *r->root);
        REQUIRE(ctrl.add_animation(anim::animation_parameters(r->animations[0]).set_time(1.3f)) != anim::npos);
        REQUIRE(ctrl.update(0.0f));
        model.update_skinning_matrices();
        const auto expected = simple_skin_expected(raw, 1.3f);
        for (std::size_t j = 0; j < expected.size(); ++j)
            CHECK(skin_near(model.skinning_matrices()[j], expected[j], tolerance));
    }
}
#endif

namespace {

std::string skin_base64(const std::vector<unsigned char>& in) {
    static const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (std::size_t i = 0; i < in.size(); i += 3) {
        const unsigned v = unsigned(in[i]) << 16 | (i + 1 < in.size() ? unsigned(in[i + 1]) << 8 : 0u) |
                           (i + 2 < in.size() ? unsigned(in[i + 2]) : 0u);
        out += alphabet[(v >> 18) & 63];
        out += alphabet[(v >> 12) & 63];
        out += i + 1 < in.size() ? alphabet[(v >> 6) & 63] : '=';
        out += i + 2 < in.size() ? alphabet[v & 63] : '=';
    }
    return out;
}

/// A glTF file: node 0 carries skin 0 whose one joint is node 1 ("J", at (0,2,0)); the skin's
/// inverse bind accessor holds `matrices` (none: no accessor at all).
std::string skinned_gltf(const std::vector<glm::mat4>& matrices, bool with_accessor = true) {
    std::vector<unsigned char> bytes(matrices.size() * 64);
    for (std::size_t i = 0; i < matrices.size(); ++i) std::memcpy(bytes.data() + 64 * i, &matrices[i][0][0], 64);
    std::string json = R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],)"
                       R"("nodes":[{"name":"M","skin":0,"children":[1]},{"name":"J","translation":[0,2,0]}],)";
    if (!with_accessor) return json + R"("skins":[{"name":"S","joints":[1]}]})";
    // Appended piecewise: g++ 12 warns falsely (-Wrestrict) on "literal" + std::string.
    json.append(R"("skins":[{"name":"S","joints":[1],"inverseBindMatrices":0}],)");
    json.append(R"("accessors":[{"bufferView":0,"componentType":5126,"count":)")
        .append(std::to_string(matrices.size()))
        .append(R"(,"type":"MAT4"}],)");
    json.append(R"("bufferViews":[{"buffer":0,"byteLength":)").append(std::to_string(bytes.size())).append("}],");
    json.append(R"("buffers":[{"byteLength":)")
        .append(std::to_string(bytes.size()))
        .append(R"(,"uri":"data:application/octet-stream;base64,)")
        .append(skin_base64(bytes))
        .append(R"("}]})");
    return json;
}

anim::result<anim::io::import_result> import_text(const std::string& json, anim::scene& scene) {
    const auto* data = reinterpret_cast<const std::byte*>(json.data());
    return anim::io::import_gltf_memory(std::span<const std::byte>(data, json.size()), "skin.gltf", "", scene,
                                        scene.root());
}

glm::mat4 skin_translation(glm::vec3 t) {
    glm::mat4 m(1.0f);
    m[3] = glm::vec4(t, 1.0f);
    return m;
}

}  // namespace

TEST_CASE("glTF skins: inverse bind matrices are read, defaulted and checked") {
    anim::scene scene;
    SUBCASE("read from the accessor") {
        auto r = import_text(skinned_gltf({skin_translation({0, -2, 0})}), scene);
        REQUIRE_MESSAGE(r, r.error().message());
        REQUIRE(r->models.size() == 1);
        REQUIRE(r->models[0]->inverse_bind_matrices().size() == 1);
        CHECK(r->models[0]->inverse_bind_matrices()[0] == skin_translation({0, -2, 0}));
        // At rest J's pose cancels its inverse bind: identity.
        CHECK(skin_near(r->models[0]->skinning_matrices()[0], glm::mat4(1.0f), 1e-6f));
    }
    SUBCASE("no accessor: identity (glTF 2.0)") {
        auto r = import_text(skinned_gltf({}, false), scene);
        REQUIRE_MESSAGE(r, r.error().message());
        REQUIRE(r->models[0]->inverse_bind_matrices().size() == 1);
        CHECK(r->models[0]->inverse_bind_matrices()[0] == glm::mat4(1.0f));
        CHECK(r->models[0]->skinning_matrices()[0] == skin_translation({0, 2, 0}));
    }
    SUBCASE("a count other than the joints' is an error naming the skin; nothing is created") {
        auto r = import_text(skinned_gltf({glm::mat4(1.0f), glm::mat4(1.0f)}), scene);
        REQUIRE_FALSE(r);
        CHECK(r.error().code() == anim::errc::parse_error);
        CHECK(r.error().message() == "skin.gltf: skin #0 'S': 2 inverse bind matrices for 1 joints");
        CHECK(scene.root().child_count() == 0);
    }
    SUBCASE("a non-finite matrix is an error naming the skin and the joint") {
        glm::mat4 bad(1.0f);
        bad[2][1] = std::numeric_limits<float>::infinity();
        auto r = import_text(skinned_gltf({bad}), scene);
        REQUIRE_FALSE(r);
        CHECK(r.error().code() == anim::errc::non_finite);
        CHECK(r.error().message() == "skin.gltf: skin #0 'S': inverse bind matrix #0 (joint node #1) is not finite");
        CHECK(scene.root().child_count() == 0);
    }
}
#endif  // ANIM_TEST_HAVE_TINYGLTF

#if defined(ANIM_TEST_HAVE_ASSIMP) && defined(ANIM_ASSIMP_MODELS_DIR)
#include <anim/io/assimp.hpp>

namespace {

glm::mat4 skin_to_mat4(const aiMatrix4x4& m) {
    glm::mat4 r;  // aiMatrix4x4 is row-major: a1..a4 is the first row
    for (int row = 0; row < 4; ++row)
        for (int col = 0; col < 4; ++col) r[col][row] = m[static_cast<unsigned>(row)][static_cast<unsigned>(col)];
    return r;
}

/// An aiNodeAnim's value at time t (seconds), sampled by hand: lerp / slerp between the keys
/// around t, the end keys held outside them.
template <class Key, class Value, class Mix>
Value sample_keys(const Key* keys, unsigned count, double tps, float t, Mix mix) {
    std::vector<float> times;
    for (unsigned k = 0; k < count; ++k) times.push_back(static_cast<float>(keys[k].mTime / tps));
    const auto [k, f] = bracket(times, t);
    return f == 0.0f ? Value(keys[k].mValue) : mix(Value(keys[k].mValue), Value(keys[k + 1].mValue), f);
}

/// World matrices of the raw tree at time t: animated nodes take the keys, the rest their
/// own transformation; by node name.
void raw_worlds(const aiScene& s, const aiAnimation& a, float t, const aiNode* n, const glm::mat4& parent_world,
                std::vector<std::pair<std::string, glm::mat4>>& out) {
    glm::mat4 local = skin_to_mat4(n->mTransformation);
    const double tps = a.mTicksPerSecond > 0.0 ? a.mTicksPerSecond : 25.0;
    for (unsigned c = 0; c < a.mNumChannels; ++c) {
        const aiNodeAnim& ch = *a.mChannels[c];
        if (std::string(ch.mNodeName.C_Str()) != n->mName.C_Str()) continue;
        aiVector3D s0, p0;
        aiQuaternion r0;
        n->mTransformation.Decompose(s0, r0, p0);
        glm::vec3 p(p0.x, p0.y, p0.z), sc(s0.x, s0.y, s0.z);
        glm::quat r(r0.w, r0.x, r0.y, r0.z);
        const auto lerp = [](glm::vec3 x, glm::vec3 y, float f) { return x + (y - x) * f; };
        const auto vec = [](const aiVector3D& v) { return glm::vec3(v.x, v.y, v.z); };
        if (ch.mNumPositionKeys) {
            struct key {
                double mTime;
                glm::vec3 mValue;
            };
            std::vector<key> k2;
            for (unsigned k = 0; k < ch.mNumPositionKeys; ++k)
                k2.push_back({ch.mPositionKeys[k].mTime, vec(ch.mPositionKeys[k].mValue)});
            p = sample_keys<key, glm::vec3>(k2.data(), ch.mNumPositionKeys, tps, t, lerp);
        }
        if (ch.mNumScalingKeys) {
            struct key {
                double mTime;
                glm::vec3 mValue;
            };
            std::vector<key> k2;
            for (unsigned k = 0; k < ch.mNumScalingKeys; ++k)
                k2.push_back({ch.mScalingKeys[k].mTime, vec(ch.mScalingKeys[k].mValue)});
            sc = sample_keys<key, glm::vec3>(k2.data(), ch.mNumScalingKeys, tps, t, lerp);
        }
        if (ch.mNumRotationKeys) {
            struct key {
                double mTime;
                glm::quat mValue;
            };
            std::vector<key> k2;
            for (unsigned k = 0; k < ch.mNumRotationKeys; ++k) {
                const aiQuaternion& q = ch.mRotationKeys[k].mValue;
                k2.push_back({ch.mRotationKeys[k].mTime, glm::normalize(glm::quat(q.w, q.x, q.y, q.z))});
            }
            r = sample_keys<key, glm::quat>(k2.data(), ch.mNumRotationKeys, tps, t, io_test::slerp_by_hand);
        }
        local = trs(p, glm::normalize(r), sc);
    }
    const glm::mat4 world = parent_world * local;
    out.emplace_back(n->mName.C_Str(), world);
    for (unsigned i = 0; i < n->mNumChildren; ++i) raw_worlds(s, a, t, n->mChildren[i], world, out);
}

const aiNode* skinned_mesh_node(const aiScene& s, const aiNode* n) {
    for (unsigned m = 0; m < n->mNumMeshes; ++m)
        if (s.mMeshes[n->mMeshes[m]]->mNumBones > 0) return n;
    for (unsigned i = 0; i < n->mNumChildren; ++i)
        if (const aiNode* found = skinned_mesh_node(s, n->mChildren[i])) return found;
    return nullptr;
}

}  // namespace

TEST_CASE("FBX skin through assimp: skinning matrices match assimp's node transforms and offset matrices") {
    const std::string path = io_test::models_dir() + "/FBX/animation_with_skeleton.fbx";
    Assimp::Importer importer;
    importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_PRESERVE_PIVOTS, false);  // as anim's importer reads it
    const aiScene* raw = importer.ReadFile(path, 0);
    REQUIRE(raw);
    REQUIRE(raw->mNumAnimations >= 1);
    const aiNode* mesh_node = skinned_mesh_node(*raw, raw->mRootNode);
    REQUIRE(mesh_node);
    const aiMesh& mesh = *raw->mMeshes[mesh_node->mMeshes[0]];
    REQUIRE(mesh.mNumBones > 1);

    anim::scene scene;
    auto r = anim::io::import_assimp(path, scene, scene.root());
    REQUIRE_MESSAGE(r, r.error().message());
    REQUIRE(r->models.size() == 1);
    anim::animated_model& model = *r->models[0];
    CHECK(model.node().name() == mesh_node->mName.C_Str());
    REQUIRE(model.bone_count() == mesh.mNumBones);
    for (unsigned b = 0; b < mesh.mNumBones; ++b) {
        CHECK(model.bone_node(b).name() == mesh.mBones[b]->mName.C_Str());
        CHECK(model.inverse_bind_matrices()[b] == skin_to_mat4(mesh.mBones[b]->mOffsetMatrix));
    }

    anim::animation_controller ctrl(scene, *r->root);
    for (const float t : {0.0f, 0.3f, 0.61f}) {
        CAPTURE(t);
        ctrl.stop_all();
        REQUIRE(ctrl.update(0.0f));
        REQUIRE(ctrl.add_animation(anim::animation_parameters(r->animations[0]).set_time(t)) != anim::npos);
        REQUIRE(ctrl.update(0.0f));
        model.update_skinning_matrices();

        std::vector<std::pair<std::string, glm::mat4>> worlds;
        raw_worlds(*raw, *raw->mAnimations[0], t, raw->mRootNode, glm::mat4(1.0f), worlds);
        const auto world_of = [&](const std::string& name) {
            const auto it = std::find_if(worlds.begin(), worlds.end(), [&](const auto& w) { return w.first == name; });
            REQUIRE(it != worlds.end());
            return it->second;
        };
        const glm::mat4 to_mesh = glm::inverse(world_of(mesh_node->mName.C_Str()));
        int bad = 0;
        for (unsigned b = 0; b < mesh.mNumBones; ++b) {
            const glm::mat4 expected =
                to_mesh * world_of(mesh.mBones[b]->mName.C_Str()) * skin_to_mat4(mesh.mBones[b]->mOffsetMatrix);
            // 1e-4 of the largest element: float products along a chain of about ten nodes in
            // centimetres, and TRS re-composed from assimp's decomposition.
            if (!skin_near(model.skinning_matrices()[b], expected, 1e-4f) && bad++ == 0)
                MESSAGE("bone " << b << " '" << mesh.mBones[b]->mName.C_Str() << "' differs");
        }
        CHECK(bad == 0);
    }
}
#endif
