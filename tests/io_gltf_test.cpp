// anim/io/gltf.hpp on real glTF files (assimp-testmodels) and on small files built here
// for what the real ones lack (STEP, CUBICSPLINE, per-channel key times, GLB, errors).
// Raw values come from tinygltf directly, read independently of the importer.
#if defined(ANIM_TEST_HAVE_TINYGLTF)

#include "io_test_support.hpp"

#include <anim/anim.hpp>
#include <anim/io/gltf.hpp>

#include <doctest/doctest.h>

#include <cstring>
#include <string>
#include <vector>

namespace {

using io_test::same_rotation;

// Float accessor data, read the simple way (tightly packed or strided FLOAT only).
std::vector<float> raw_floats(const tinygltf::Model& m, int accessor) {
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

tinygltf::Model raw_model(const std::string& path) {
    tinygltf::TinyGLTF loader;
    tinygltf::Model m;
    std::string err, warn;
    REQUIRE_MESSAGE(loader.LoadASCIIFromFile(&m, &err, &warn, path), err);
    return m;
}

std::string base64(const std::vector<unsigned char>& in) {
    static const char* a = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (std::size_t i = 0; i < in.size(); i += 3) {
        const unsigned v = unsigned(in[i]) << 16 | (i + 1 < in.size() ? unsigned(in[i + 1]) << 8 : 0u) |
                           (i + 2 < in.size() ? unsigned(in[i + 2]) : 0u);
        out += a[(v >> 18) & 63];
        out += a[(v >> 12) & 63];
        out += i + 1 < in.size() ? a[(v >> 6) & 63] : '=';
        out += i + 2 < in.size() ? a[v & 63] : '=';
    }
    return out;
}

void put(std::vector<unsigned char>& b, std::initializer_list<float> values) {
    for (float v : values) {
        unsigned char c[4];
        std::memcpy(c, &v, 4);
        b.insert(b.end(), c, c + 4);
    }
}

// A small glTF built by hand: node "Arm" (child of "Body") with
//  - translation LINEAR at times 0, 1 (accessor 0 -> 1)
//  - rotation STEP at times 0, 0.5, 2 (accessor 2 -> 3)
//  - scale CUBICSPLINE at times 0, 2 (accessor 4 -> 5), tangents in value units per second
//  - "Body" carries a mesh with 2 morph targets whose weights are STEP at 0, 1 (6 -> 7).
struct synthetic {
    std::vector<unsigned char> bin;
    std::string json(bool embedded_buffer) const {
        auto view = [](std::size_t off, std::size_t len) {
            return "{\"buffer\":0,\"byteOffset\":" + std::to_string(off) + ",\"byteLength\":" + std::to_string(len) +
                   "}";
        };
        auto acc = [](int v, std::size_t n, const char* type) {
            return "{\"bufferView\":" + std::to_string(v) + ",\"componentType\":5126,\"count\":" + std::to_string(n) +
                   ",\"type\":\"" + type + "\"}";
        };
        std::string j =
            "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"name\":\"Synthetic\",\"nodes\":[0]}],";
        j += "\"nodes\":[{\"name\":\"Body\",\"mesh\":0,\"children\":[1],\"translation\":[0,1,0]},{\"name\":\"Arm\"}],";
        j += "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":8},\"targets\":[{\"POSITION\":8},{"
             "\"POSITION\":8}]}],"
             "\"weights\":[0.25,0.5]}],";
        j += "\"buffers\":[{\"byteLength\":" + std::to_string(bin.size()) +
             (embedded_buffer ? ",\"uri\":\"data:application/octet-stream;base64," + base64(bin) + "\""
                              : std::string()) +
             "}],";
        j += "\"bufferViews\":[" + view(0, 8) + "," + view(8, 24) + "," + view(32, 12) + "," + view(44, 48) + "," +
             view(92, 8) + "," + view(100, 72) + "," + view(172, 8) + "," + view(180, 16) + "," + view(196, 36) + "],";
        j +=
            "\"accessors\":[" + acc(0, 2, "SCALAR") + "," + acc(1, 2, "VEC3") + "," + acc(2, 3, "SCALAR") + "," +
            acc(3, 3, "VEC4") + "," + acc(4, 2, "SCALAR") + "," + acc(5, 6, "VEC3") + "," + acc(6, 2, "SCALAR") + "," +
            acc(7, 4, "SCALAR") + "," +
            "{\"bufferView\":8,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]}],";
        j += "\"animations\":[{\"name\":\"Wave\",\"samplers\":["
             "{\"input\":0,\"output\":1,\"interpolation\":\"LINEAR\"},{\"input\":2,\"output\":3,\"interpolation\":"
             "\"STEP\"},"
             "{\"input\":4,\"output\":5,\"interpolation\":\"CUBICSPLINE\"},{\"input\":6,\"output\":7,\"interpolation\":"
             "\"STEP\"}],"
             "\"channels\":[{\"sampler\":0,\"target\":{\"node\":1,\"path\":\"translation\"}},"
             "{\"sampler\":1,\"target\":{\"node\":1,\"path\":\"rotation\"}},"
             "{\"sampler\":2,\"target\":{\"node\":1,\"path\":\"scale\"}},"
             "{\"sampler\":3,\"target\":{\"node\":0,\"path\":\"weights\"}}]}]}";
        return j;
    }
    synthetic() {
        put(bin, {0, 1});                                // 0: translation times
        put(bin, {0, 0, 0, 2, 4, 6});                    // 8: translations
        put(bin, {0, 0.5f, 2});                          // 32: rotation times
        put(bin, {0, 0, 0, 1, 0, 1, 0, 0, 0, 0, 1, 0});  // 44: rotations x y z w
        put(bin, {0, 2});                                // 92: scale times
        put(bin, {0, 0, 0, 1, 1, 1, 3, 0, 0,             // 100: key 0 in, value, out
                  0, 0, 0, 2, 2, 2, 0, 0, 0});           //      key 1 in, value, out
        put(bin, {0, 1});                                // 172: weight times
        put(bin, {0.1f, 0.2f, 0.9f, 0.8f});              // 180: weights per key, per target
        put(bin, {0, 0, 0, 1, 0, 0, 0, 1, 0});           // 196: positions of the mesh
    }
    std::vector<std::byte> glb() const {
        std::string j = json(false);
        while (j.size() % 4) j += ' ';
        std::vector<std::byte> out;
        auto u32 = [&](std::uint32_t v) {
            for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::byte>((v >> (8 * i)) & 0xffu));
        };
        const std::size_t total = 12 + 8 + j.size() + 8 + bin.size();
        for (char c : std::string("glTF")) out.push_back(static_cast<std::byte>(c));
        u32(2), u32(static_cast<std::uint32_t>(total));
        u32(static_cast<std::uint32_t>(j.size())), u32(0x4E4F534Au);
        for (char c : j) out.push_back(static_cast<std::byte>(c));
        u32(static_cast<std::uint32_t>(bin.size())), u32(0x004E4942u);
        for (unsigned char c : bin) out.push_back(static_cast<std::byte>(c));
        return out;
    }
};

anim::result<anim::io::import_result> import_text(const std::string& json, anim::scene& scene,
                                                  anim::scene_node& parent) {
    return anim::io::import_gltf_memory(std::as_bytes(std::span(json.data(), json.size())), "synthetic.gltf", ".",
                                        scene, parent);
}

void check_synthetic(const anim::io::import_result& r) {
    // The scene's only root node is the file's root (no node added for the scene).
    REQUIRE(r.root);
    CHECK(r.root->name() == "Body");
    REQUIRE(r.root->parent());
    CHECK(r.root->parent()->child_count() == 1);
    const anim::scene_node& body = *r.root;
    CHECK(body.position() == glm::vec3(0, 1, 0));
    REQUIRE(body.child_count() == 1);
    CHECK(body.child(0).name() == "Arm");
    REQUIRE(body.animated_model_component());
    CHECK(body.animated_model_component()->morph_weights() == std::vector<float>{0.25f, 0.5f});

    REQUIRE(r.animations.size() == 1);
    const anim::animation& a = *r.animations[0];
    CHECK(a.name() == "Wave");
    CHECK(a.length() == 2.0f);
    const anim::transform_track* arm = a.find_transform_track("Arm");
    REQUIRE(arm);
    CHECK(arm->channels() == anim::channel::all);
    // Each channel keeps its own key times: no resampling.
    CHECK(arm->position_times().size() == 2);
    CHECK(arm->rotation_times().size() == 3);
    CHECK(arm->scale_times().size() == 2);
    CHECK(arm->mode(anim::channel::position) == anim::interpolation::linear);
    CHECK(arm->mode(anim::channel::rotation) == anim::interpolation::step);
    CHECK(arm->mode(anim::channel::scale) == anim::interpolation::cubic);

    anim::transform_hint hint;
    const anim::transform at_half = arm->sample(0.5f, a.length(), false, hint);
    CHECK(at_half.position == glm::vec3(1, 2, 3));                  // lerp halfway
    CHECK(same_rotation(at_half.rotation, glm::quat(0, 0, 1, 0)));  // STEP: the key at 0.5 (x y z w = 0 1 0 0)
    const anim::transform at_quarter = arm->sample(0.25f, a.length(), false, hint);
    CHECK(same_rotation(at_quarter.rotation, glm::quat(1, 0, 0, 0)));  // STEP holds key 0
    // CUBICSPLINE scale at t = 1 (s = 0.5 of the 2 s interval): Hermite with tangents times
    // the interval (glTF): p0 = 1, m0 = 3 * 2, p1 = 2, m1 = 0 * 2.
    const float s = 0.5f, h00 = 2 * s * s * s - 3 * s * s + 1, h10 = s * s * s - 2 * s * s + s,
                h01 = -2 * s * s * s + 3 * s * s;
    const float expected_x = h00 * 1.0f + h10 * 6.0f + h01 * 2.0f;  // = 0.5 + 0.75 + 1 = 2.25
    const float expected_y = h00 * 1.0f + h01 * 2.0f;               // = 1.5 (y has no tangent)
    const anim::transform at_one = arm->sample(1.0f, a.length(), false, hint);
    CHECK(at_one.scale.x == doctest::Approx(expected_x));
    CHECK(at_one.scale.y == doctest::Approx(expected_y));

    const auto* w0 = a.find_variant_track("@AnimatedModel/Morphs/0");
    const auto* w1 = a.find_variant_track("@AnimatedModel/Morphs/1");
    REQUIRE(w0);
    REQUIRE(w1);
    CHECK(w0->mode() == anim::interpolation::step);
    anim::frame_hint fh;
    CHECK(w0->sample_as<float>(0.5f, 2.0f, false, fh) == 0.1f);
    CHECK(w1->sample_as<float>(1.5f, 2.0f, false, fh) == 0.8f);
}

}  // namespace

TEST_CASE("glTF: STEP, LINEAR and CUBICSPLINE samplers per channel with their own key times (.gltf)") {
    anim::scene scene;
    synthetic file;
    auto r = import_text(file.json(true), scene, scene.root());
    REQUIRE_MESSAGE(r.ok(), r.error().message());
    check_synthetic(*r);
}

TEST_CASE("glTF: the same file as .glb gives the same result; truncated or damaged GLB is an error") {
    anim::scene scene;
    synthetic file;
    const auto glb = file.glb();
    auto r = anim::io::import_gltf_memory(glb, "synthetic.glb", ".", scene, scene.root());
    REQUIRE_MESSAGE(r.ok(), r.error().message());
    check_synthetic(*r);

    anim::scene other;
    for (std::size_t n : {std::size_t{0}, std::size_t{12}, std::size_t{19}, glb.size() / 2, glb.size() - 1}) {
        auto cut = anim::io::import_gltf_memory(std::span(glb.data(), n), "cut.glb", ".", other, other.root());
        CHECK_FALSE(cut.ok());
        if (!cut.ok()) CHECK(cut.error().message().rfind("cut.glb: ", 0) == 0);
    }
    auto damaged = glb;
    damaged[4] = std::byte{3};  // version 3
    auto v3 = anim::io::import_gltf_memory(damaged, "v3.glb", ".", other, other.root());
    REQUIRE_FALSE(v3.ok());
    CHECK(v3.error().message() == "v3.glb: GLB version 3 (only 2 is glTF 2.0)");
    CHECK(other.root().child_count() == 0);
}

TEST_CASE("glTF: inconsistent files are errors naming the file and the problem; nothing is created") {
    anim::scene scene;
    synthetic file;
    auto expect_error = [&](std::string json, const std::string& needle) {
        auto r = import_text(json, scene, scene.root());
        REQUIRE_FALSE(r.ok());
        CHECK_MESSAGE(r.error().message().find(needle) != std::string::npos, r.error().message());
        CHECK(r.error().message().rfind("synthetic.gltf: ", 0) == 0);
        CHECK(scene.root().child_count() == 0);
    };
    auto replace = [](std::string s, const std::string& from, const std::string& to) {
        s.replace(s.find(from), from.size(), to);
        return s;
    };
    const std::string good = file.json(true);
    expect_error(replace(good, "{\"node\":1,\"path\":\"translation\"}", "{\"node\":7,\"path\":\"translation\"}"),
                 "channel #0 targets node #7 which does not exist");
    expect_error(replace(good, "{\"bufferView\":7,\"componentType\":5126,\"count\":4",
                         "{\"bufferView\":7,\"componentType\":5126,\"count\":3"),
                 "channel #3 output has 3 values, expected 4 (2 keys x 2 morph targets)");
    expect_error(replace(good, "\"interpolation\":\"STEP\"}],", "\"interpolation\":\"SMOOTH\"}],"),
                 "channel #3: unknown interpolation 'SMOOTH'");
    expect_error(replace(good, "\"children\":[1]", "\"children\":[1,1]"), "node #1 'Arm' has more than one parent");
}

TEST_CASE("glTF: AnimatedMorphCube - morph weights keyed as in the file reach the model through a controller") {
    const std::string path =
        io_test::models_dir() + "/glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf";
    if (io_test::models_dir().empty()) return;
    const tinygltf::Model raw = raw_model(path);
    anim::scene scene;
    auto r = anim::io::import_gltf(path, scene, scene.root());
    REQUIRE_MESSAGE(r.ok(), r.error().message());
    REQUIRE(r->animations.size() == 1);
    const anim::animation& a = *r->animations[0];
    CHECK(a.name() == "Square");
    const auto& sampler = raw.animations[0].samplers[0];
    const std::vector<float> times = raw_floats(raw, sampler.input);
    const std::vector<float> weights = raw_floats(raw, sampler.output);  // per key: target 0, target 1
    REQUIRE(weights.size() == 2 * times.size());
    CHECK(a.length() == times.back());
    const auto* w0 = a.find_variant_track("@AnimatedModel/Morphs/0");
    const auto* w1 = a.find_variant_track("@AnimatedModel/Morphs/1");
    REQUIRE(w0);
    REQUIRE(w1);
    REQUIRE(w0->size() == times.size());
    int bad = 0;
    anim::frame_hint h0, h1;
    for (std::size_t k = 0; k < times.size(); ++k) {
        if (w0->sample_as<float>(times[k], a.length(), false, h0) != weights[2 * k]) ++bad;
        if (w1->sample_as<float>(times[k], a.length(), false, h1) != weights[2 * k + 1]) ++bad;
        if (k + 1 < times.size()) {
            const float mid = 0.5f * (times[k] + times[k + 1]);
            const float expected = 0.5f * (weights[2 * k + 1] + weights[2 * k + 3]);
            if (std::abs(w1->sample_as<float>(mid, a.length(), false, h1) - expected) > 1e-5f) ++bad;
        }
    }
    CHECK(bad == 0);

    // The file's only node is its root.
    const anim::scene_node* cube = r->root;
    CHECK(cube->name() == "AnimatedMorphCube");
    REQUIRE(cube);
    const anim::animated_model* model = cube->animated_model_component();
    REQUIRE(model);
    CHECK(model->morph_count() == 2);
    anim::animation_controller controller(scene, *r->root);
    controller.play_new(anim::animation_parameters(r->animations[0]));
    const std::size_t k = times.size() / 3;
    REQUIRE(controller.update(0.5f * (times[k] + times[k + 1])));
    CHECK(model->morph_weights()[0] == doctest::Approx(0.5f * (weights[2 * k] + weights[2 * k + 2])).epsilon(1e-4));
    CHECK(model->morph_weights()[1] == doctest::Approx(0.5f * (weights[2 * k + 1] + weights[2 * k + 3])).epsilon(1e-4));
}

TEST_CASE("glTF: simple_skin - unnamed nodes, the skin's joints become the model's bones, rotation keys") {
    const std::string path = io_test::models_dir() + "/glTF2/simple_skin/simple_skin.gltf";
    if (io_test::models_dir().empty()) return;
    const tinygltf::Model raw = raw_model(path);
    anim::scene scene;
    auto r = anim::io::import_gltf(path, scene, scene.root());
    REQUIRE_MESSAGE(r.ok(), r.error().message());
    // node0 (mesh + skin, the scene's only root) -> node1 (translation 0 1 0) -> node2
    const anim::scene_node& n0 = *r->root;
    CHECK(n0.name() == "node0");
    REQUIRE(n0.child_count() == 1);
    const anim::scene_node& n1 = n0.child(0);
    CHECK(n1.name() == "node1");
    CHECK(n1.position() == glm::vec3(0, 1, 0));
    REQUIRE(n1.child_count() == 1);
    const anim::scene_node& n2 = n1.child(0);
    CHECK(n2.name() == "node2");
    const anim::animated_model* model = n0.animated_model_component();
    REQUIRE(model);
    REQUIRE(model->bone_count() == 2);
    CHECK(&model->bone_node(0) == &n1);
    CHECK(&model->bone_node(1) == &n2);

    REQUIRE(r->animations.size() == 1);
    const anim::animation& a = *r->animations[0];
    const anim::transform_track* t = a.find_transform_track("node2");
    REQUIRE(t);
    CHECK(t->channels() == anim::channel::rotation);
    const auto& sampler = raw.animations[0].samplers[0];
    const std::vector<float> times = raw_floats(raw, sampler.input);
    const std::vector<float> q = raw_floats(raw, sampler.output);  // x y z w per key
    REQUIRE(t->rotation_times().size() == times.size());
    auto raw_q = [&](std::size_t k) { return glm::quat(q[4 * k + 3], q[4 * k], q[4 * k + 1], q[4 * k + 2]); };
    int bad = 0;
    anim::transform_hint hint;
    for (std::size_t k = 0; k < times.size(); ++k) {
        if (!same_rotation(t->sample(times[k], a.length(), false, hint).rotation, raw_q(k))) ++bad;
        if (k + 1 < times.size()) {
            const float mid = 0.5f * (times[k] + times[k + 1]);
            if (!same_rotation(t->sample(mid, a.length(), false, hint).rotation,
                               io_test::slerp_by_hand(raw_q(k), raw_q(k + 1), 0.5f)))
                ++bad;
        }
    }
    CHECK(bad == 0);

    // Played on the file's root node, the track moves node2.
    anim::animation_controller controller(scene, *r->root);
    controller.play_new(anim::animation_parameters(r->animations[0]));
    REQUIRE(controller.update(times[3]));
    CHECK(same_rotation(n2.rotation(), raw_q(3)));
}

#endif
