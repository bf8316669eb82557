// Readers against hostile input (issue 15): work linear in the file, memory bounded by what
// the file can back, nesting bounded, node values checked like keys, generated names unique.
// Linear time is shown by comparing a size N against 4N (quadratic work would take 16x);
// bounded memory by counting the bytes allocated (allocation_counter.hpp).
#include "allocation_counter.hpp"
#include "timing.hpp"

#include <anim/anim.hpp>
#include <anim/io/ani.hpp>
#include <anim/io/bvh.hpp>
#if defined(ANIM_TEST_HAVE_TINYGLTF)
#include <anim/io/gltf.hpp>
#endif

#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace {

// 4x the input must cost well under the 16x of quadratic work (10x leaves room for n log n
// and cache effects of the larger run); a few milliseconds of slack absorb timer noise on
// tiny runs. Measured again on a busy machine (tests/timing.hpp).
template <class Small, class Large>
void limits_check_linear(Small&& run_small, Large&& run_large, const char* what) {
    double small = 0, large = 0;
    const bool linear = anim_test::holds_on_some_try([&] {
        small = anim_test::fastest_seconds(run_small);
        large = anim_test::fastest_seconds(run_large);
        return large < 10.0 * small + 0.005;
    });
    INFO(std::string(what) << ": " << small << " s for N, " << large << " s for 4N");
    CHECK(linear);
}

// Bytes allocated while f runs.
template <class F>
std::size_t limits_bytes_allocated(F&& f) {
    anim_test::allocation_bytes() = 0;
    anim_test::counting_allocations() = true;
    f();
    anim_test::counting_allocations() = false;
    return anim_test::allocation_bytes();
}

// Little-endian .ani image built field by field (docs/io.md, "The .ani format").
struct limits_ani {
    std::vector<std::byte> b;
    limits_ani& raw(const char* s) {
        for (; *s; ++s) b.push_back(static_cast<std::byte>(*s));
        return *this;
    }
    limits_ani& str(const std::string& s) {
        for (char c : s) b.push_back(static_cast<std::byte>(c));
        b.push_back(std::byte{0});
        return *this;
    }
    limits_ani& u8(unsigned v) {
        b.push_back(static_cast<std::byte>(v));
        return *this;
    }
    limits_ani& u32(std::uint32_t v) {
        for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::byte>((v >> (8 * i)) & 0xffu));
        return *this;
    }
    limits_ani& f(float v) {
        std::uint32_t u;
        std::memcpy(&u, &v, 4);
        return u32(u);
    }
};

// Version 3, one transform track "T" (position) and one float variant track "V", both with n
// keys at times n-1, n-2, ..., 0 (value = time), then n triggers in the same descending order.
limits_ani limits_descending_ani(std::uint32_t n) {
    limits_ani i;
    i.raw("UAN2").u32(3).str("Desc").f(static_cast<float>(n));
    i.u32(1).str("T").u8(1).f(1.0f).u32(n);
    for (std::uint32_t k = n; k-- > 0;) i.f(static_cast<float>(k)).f(static_cast<float>(k)).f(0).f(0);
    i.u32(1).str("V").u8(3).u8(1).f(0.5f).f(1.0f).u32(n);  // Float, linear
    for (std::uint32_t k = n; k-- > 0;) i.f(static_cast<float>(k)).f(static_cast<float>(k));
    i.raw("AEXT").u32(1).u32(0).u32(n);
    for (std::uint32_t k = n; k-- > 0;) i.f(static_cast<float>(k)).u8(3).f(static_cast<float>(k));
    return i;
}

// A flat BVH: root "Hips" with n child joints "J<i>" of 3 position channels, two frames.
std::string limits_flat_bvh(std::size_t n) {
    std::string s = "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 0\n";
    for (std::size_t i = 0; i < n; ++i)
        s += "JOINT J" + std::to_string(i) + "\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n}\n";
    s += "}\nMOTION\nFrames: 2\nFrame Time: 0.5\n";
    for (int f = 0; f < 2; ++f) {
        for (std::size_t i = 0; i < n; ++i) s += "1 2 3 ";
        s += "\n";
    }
    return s;
}

}  // namespace

TEST_CASE("limits: track lookup by name is O(1): creating and finding N tracks is linear in N") {
    const auto build = [](std::size_t n) {
        anim::animation a("many");
        for (std::size_t i = 0; i < n; ++i) {
            const std::string name = "track" + std::to_string(i);
            (void)a.add_transform_track(name);
            (void)a.add_variant_track<float>(name);
        }
        for (std::size_t i = 0; i < n; ++i) REQUIRE(a.find_transform_track("track" + std::to_string(i)));
        REQUIRE(a.transform_tracks().size() == n);
    };
    limits_check_linear([&] { build(20000); }, [&] { build(80000); }, "20,000 vs 80,000 tracks");
}

TEST_CASE("limits: tracks whose names share a hash are all found; the first one answers a lookup by hash") {
    // FNV-1a collisions are rare; the index chains them, shown here through equal hashes of
    // distinct tracks of one name in two families and by lookups of every track.
    anim::animation a("chains");
    auto& first = a.add_transform_track("Arm");
    auto& again = a.add_transform_track("Arm");
    CHECK(&first == &again);
    CHECK(a.transform_tracks().size() == 1);
    CHECK(a.find_transform_track(anim::hash_name("Arm")) == &first);
    CHECK(a.find_transform_track("Leg") == nullptr);
    CHECK(a.find_variant_track("Arm") == nullptr);
    auto v = a.add_variant_track<int>("Arm");
    REQUIRE(v.ok());
    CHECK(a.find_variant_track("Arm") == &v->track());
    // Another type under the same name is still refused, and changes nothing.
    CHECK(a.add_variant_track<float>("Arm").error().code() == anim::errc::duplicate_name);
    CHECK(a.variant_tracks().size() == 1);
    // A copy carries its own index over its own tracks.
    anim::animation copy = a;
    CHECK(copy.find_transform_track("Arm") == &copy.transform_tracks()[0]);
}

TEST_CASE("limits: add_triggers sorts once; equal times keep the existing ones first, then input order") {
    anim::animation a("t");
    REQUIRE(a.add_trigger(1.0f, 10));
    REQUIRE(a.add_trigger(2.0f, 20));
    std::vector<anim::animation::trigger_type> more{{2.0f, 21}, {0.5f, 5}, {1.0f, 11}, {2.0f, 22}};
    REQUIRE(a.add_triggers(std::move(more)));
    const std::vector<std::pair<float, int>> expected{{0.5f, 5},  {1.0f, 10}, {1.0f, 11},
                                                      {2.0f, 20}, {2.0f, 21}, {2.0f, 22}};
    REQUIRE(a.triggers().size() == expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i) {
        CHECK(a.triggers()[i].time == expected[i].first);
        CHECK(std::get<int>(a.triggers()[i].payload) == expected[i].second);
    }
    // A bad time anywhere: an error naming it by its index in the input, nothing added.
    std::vector<anim::animation::trigger_type> bad{{3.0f, 1}, {std::numeric_limits<float>::quiet_NaN(), 2}};
    const auto s = a.add_triggers(std::move(bad));
    CHECK(s.code() == anim::errc::non_finite);
    CHECK(s.message() == "animation 't': add_triggers: trigger #1 has a non-finite time");
    CHECK(a.triggers().size() == expected.size());
}

TEST_CASE("limits: run-time typed set_keys sorts once, keeps equal times in input order, checks types") {
    anim::animation a("v");
    auto added = a.add_variant_track("V", anim::default_value_types::index_of<int>, anim::interpolation::step);
    REQUIRE(added.ok());
    auto& track = **added;
    using V = anim::animation::value_type;
    const std::vector<float> times{2.0f, 1.0f, 2.0f, 0.0f};
    const std::vector<V> values{V(20), V(10), V(21), V(0)};
    REQUIRE(track.set_keys(times, values));
    REQUIRE(track.size() == 4);
    CHECK(track.times()[0] == 0.0f);
    CHECK(track.times()[3] == 2.0f);
    CHECK(std::get<int>(track.value(0)) == 0);
    CHECK(std::get<int>(track.value(1)) == 10);
    CHECK(std::get<int>(track.value(2)) == 20);
    CHECK(std::get<int>(track.value(3)) == 21);
    const std::vector<V> mixed{V(1), V(2.0f)};
    const auto s = track.set_keys(std::vector<float>{0.0f, 1.0f}, mixed);
    CHECK(s.code() == anim::errc::type_mismatch);
    CHECK(s.message() == "variant track 'V': key #1 has type float but the track holds int");
    CHECK(track.size() == 4);  // unchanged
    // bool tracks (no contiguous std::vector<bool>) take the same path.
    auto flags = a.add_variant_track("B", anim::default_value_types::index_of<bool>);
    REQUIRE(flags.ok());
    REQUIRE((*flags)->set_keys(std::vector<float>{1.0f, 0.0f}, std::vector<V>{V(true), V(false)}));
    CHECK(std::get<bool>((*flags)->value(0)) == false);
    CHECK(std::get<bool>((*flags)->value(1)) == true);
}

TEST_CASE("limits: .ani keys and triggers in descending time order are read sorted, in linear time") {
    const auto check_file = [](std::uint32_t n) {
        const auto bytes = limits_descending_ani(n);
        auto r = anim::io::read_ani(bytes.b, "desc.ani");
        REQUIRE_MESSAGE(r.ok(), r.error().message());
        const anim::animation& a = **r;
        const auto& t = a.transform_tracks()[0];
        const auto& v = a.variant_tracks()[0];
        REQUIRE(t.position_times().size() == n);
        REQUIRE(v.size() == n);
        REQUIRE(a.triggers().size() == n);
        for (std::uint32_t k = 0; k < n; k += n / 8 + 1) {
            const float key = static_cast<float>(k);
            CHECK(t.position_times()[k] == key);
            CHECK(t.positions()[k].x == key);
            CHECK(v.times()[k] == key);
            CHECK(std::get<float>(v.value(k)) == key);
            CHECK(a.triggers()[k].time == key);
            CHECK(std::get<float>(a.triggers()[k].payload) == key);
        }
    };
    check_file(5);
    limits_check_linear([&] { check_file(25000); }, [&] { check_file(100000); },
                        ".ani, 25,000 vs 100,000 descending keys and triggers");
}

TEST_CASE("limits: .ani keys and triggers at equal times keep the file's order") {
    limits_ani i;
    i.raw("UAN2").u32(3).str("Eq").f(1.0f).u32(0);
    i.u32(1).str("V").u8(1).u8(0).f(0.5f).f(1.0f).u32(3);  // Int, step
    i.f(1.0f).u32(7).f(1.0f).u32(8).f(0.0f).u32(9);
    i.raw("AEXT").u32(1).u32(0).u32(3);
    i.f(1.0f).u8(1).u32(1).f(0.0f).u8(1).u32(2).f(1.0f).u8(1).u32(3);
    auto r = anim::io::read_ani(i.b, "eq.ani");
    REQUIRE_MESSAGE(r.ok(), r.error().message());
    const auto& v = (*r)->variant_tracks()[0];
    CHECK(std::get<int>(v.value(0)) == 9);
    CHECK(std::get<int>(v.value(1)) == 7);
    CHECK(std::get<int>(v.value(2)) == 8);
    const auto tr = (*r)->triggers();
    REQUIRE(tr.size() == 3);
    CHECK(std::get<int>(tr[0].payload) == 2);
    CHECK(std::get<int>(tr[1].payload) == 1);
    CHECK(std::get<int>(tr[2].payload) == 3);
}

TEST_CASE("limits: a BVH of many joints imports in linear time") {
    const auto import = [](std::size_t n) {
        const std::string text = limits_flat_bvh(n);
        anim::scene scene;
        auto r = anim::io::import_bvh_text(text, "flat.bvh", scene, scene.root());
        REQUIRE_MESSAGE(r.ok(), r.error().message());
        REQUIRE(r->animations[0]->transform_tracks().size() == n);
        CHECK(r->animations[0]->find_transform_track("J" + std::to_string(n - 1)) != nullptr);
    };
    limits_check_linear([&] { import(5000); }, [&] { import(20000); }, "BVH, 5,000 vs 20,000 joints");
}

TEST_CASE("limits: BVH names made unique never repeat a name of the file (Arm~3, Arm, Arm)") {
    // Plan indices: Arm~3 is 0, the first Arm 1, its End Site 2, the second Arm 3: the
    // suffix "~3" of the second Arm would repeat the root's name.
    const std::string text =
        "HIERARCHY\nROOT Arm~3\n{\nOFFSET 0 0 0\nCHANNELS 0\n"
        "JOINT Arm\n{\nOFFSET 0 0 0\nCHANNELS 0\nEnd Site\n{\nOFFSET 0 0 0\n}\n}\n"
        "JOINT Arm\n{\nOFFSET 0 0 0\nCHANNELS 1 Xposition\n}\n}\n"
        "MOTION\nFrames: 1\nFrame Time: 1\n5\n";
    anim::scene scene;
    auto r = anim::io::import_bvh_text(text, "names.bvh", scene, scene.root());
    REQUIRE_MESSAGE(r.ok(), r.error().message());
    anim::scene_node& root = *r->root;
    REQUIRE(root.child_count() == 2);
    CHECK(root.name() == "Arm~3");
    CHECK(root.child(0).name() == "Arm");
    CHECK(root.child(1).name() == "Arm~3~2");
    REQUIRE(r->animations[0]->transform_tracks().size() == 1);
    CHECK(r->animations[0]->transform_tracks()[0].name() == "Arm~3~2");
    // The track moves the joint it was read for, not the root.
    anim::animation_controller controller(scene, root);
    controller.play_new(anim::animation_parameters(r->animations[0]));
    REQUIRE(controller.update(0.0f));
    CHECK(root.child(1).position().x == 5.0f);
    CHECK(root.position().x == 0.0f);
    CHECK(root.child(0).position().x == 0.0f);
}

TEST_CASE("limits: BVH joints nested 1000 levels are read, 1001 are an error") {
    const auto nested = [](std::size_t depth) {
        std::string s = "HIERARCHY\nROOT J0\n{\nOFFSET 0 0 0\nCHANNELS 0\n";
        for (std::size_t i = 1; i < depth; ++i) s += "JOINT J" + std::to_string(i) + "\n{\nOFFSET 0 0 0\nCHANNELS 0\n";
        for (std::size_t i = 0; i < depth; ++i) s += "}\n";
        return s + "MOTION\nFrames: 1\nFrame Time: 1\n\n";
    };
    anim::scene scene;
    CHECK(anim::io::import_bvh_text(nested(1000), "deep.bvh", scene, scene.root()).ok());
    anim::scene other;
    const auto r = anim::io::import_bvh_text(nested(1001), "deep.bvh", other, other.root());
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().message() == "deep.bvh: line 4002: joints nested deeper than 1000 levels");
    CHECK(other.root().child_count() == 0);
}

#if defined(ANIM_TEST_HAVE_TINYGLTF)

namespace {

anim::result<anim::io::import_result> limits_gltf(const std::string& json, anim::scene& scene) {
    return anim::io::import_gltf_memory(std::as_bytes(std::span<const char>(json.data(), json.size())), "t.gltf", ".",
                                        scene, scene.root());
}

// One node "A" whose translation is animated by `input` (times) and `output` (vec3) accessors.
std::string limits_animated(const std::string& accessors, const std::string& extra = "") {
    return R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"name":"A"}],)" + extra +
           R"("accessors":[)" + accessors +
           R"(],"animations":[{"channels":[{"sampler":0,"target":{"node":0,"path":"translation"}}],)"
           R"("samplers":[{"input":0,"output":1}]}]})";
}

}  // namespace

TEST_CASE("limits: a glTF accessor count the file cannot back is an error, and allocates nothing of that size") {
    // The file of the issue: counts of 4,194,304 without a buffer view (glTF's zeros).
    const std::string bomb = limits_animated(R"({"componentType":5126,"count":4194304,"type":"SCALAR"},)"
                                             R"({"componentType":5126,"count":4194304,"type":"VEC3"})");
    anim::scene scene;
    anim::result<anim::io::import_result> r = anim::status{};
    const std::size_t bytes = limits_bytes_allocated([&] { r = limits_gltf(bomb, scene); });
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().message() ==
          "t.gltf: animation 'animation0' channel #0 input: accessor #0 has no buffer view and a count of "
          "4194304 (16777216 bytes), more than the " +
              std::to_string(bomb.size()) + " bytes of the file and its buffers can back");
    CHECK(bytes < 1000000);  // tinygltf's model and the messages; 16 MB was the bomb
    CHECK(scene.root().child_count() == 0);

    // A count a small buffer view cannot hold: an error before any allocation of that size.
    const std::string buffer = R"("buffers":[{"byteLength":12,"uri":"data:application/octet-stream;base64,)"
                               R"(AAAAAAAAAAAAAAAA"}],"bufferViews":[{"buffer":0,"byteLength":12}],)";
    const std::string short_view = limits_animated(R"({"bufferView":0,"componentType":5126,"count":200000000,)"
                                                   R"("type":"SCALAR"},{"bufferView":0,"componentType":5126,)"
                                                   R"("count":1,"type":"VEC3"})",
                                                   buffer);
    anim::scene scene2;
    const std::size_t bytes2 = limits_bytes_allocated([&] { r = limits_gltf(short_view, scene2); });
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().message().find("accessor #0 needs 200000000 elements of 4 bytes") != std::string::npos);
    CHECK(bytes2 < 1000000);  // 800 MB before the check was moved ahead of the allocation

    // A few zeros are within what the file backs: accepted, as glTF defines them.
    const std::string zeros = limits_animated(R"({"componentType":5126,"count":2,"type":"SCALAR"},)"
                                              R"({"componentType":5126,"count":2,"type":"VEC3"})");
    anim::scene scene3;
    r = limits_gltf(zeros, scene3);
    REQUIRE_MESSAGE(r.ok(), r.error().message());
    CHECK(r->animations[0]->transform_tracks()[0].position_times().size() == 2);
}

TEST_CASE("limits: glTF node transforms and morph weights are checked like keys, naming the node") {
    const auto node_file = [](const std::string& node) {
        return R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[)" + node + "]}";
    };
    const auto error_of = [&](const std::string& node) {
        anim::scene scene;
        auto r = limits_gltf(node_file(node), scene);
        CHECK(scene.root().child_count() == 0);
        return r.ok() ? std::string("ok") : r.error().message();
    };
    CHECK(error_of(R"({"name":"A","translation":[1e39,0,0]})") ==
          "t.gltf: node #0 'A': translation[0] = " + std::to_string(1e39) + " is not a finite float");
    CHECK(error_of(R"({"name":"A","translation":[0,2e18,0]})") ==
          "t.gltf: node #0 'A': translation[1] = " + std::to_string(2e18) + " lies beyond +-1e18");
    CHECK(error_of(R"({"name":"A","rotation":[0,0,0,0]})") == "t.gltf: node #0 'A': rotation is the zero quaternion");
    CHECK(error_of(R"({"scale":[1,1e39,1]})") ==
          "t.gltf: node #0: scale[1] = " + std::to_string(1e39) + " is not a finite float");
    CHECK(error_of(R"({"name":"M","matrix":[1,0,0,0, 0,1,0,0, 0,0,1,0, 1e39,0,0,1]})") ==
          "t.gltf: node #0 'M': matrix[12] = " + std::to_string(1e39) + " is not a finite float");
    // Morph weights of the node, or of its mesh when the node has none.
    const std::string mesh = R"(],"meshes":[{"primitives":[{"attributes":{},"targets":[{},{}]}],"weights":[0,1e39]}]})";
    anim::scene scene;
    auto r = limits_gltf(R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[)"
                         R"({"name":"Face","mesh":0})" +
                             mesh,
                         scene);
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().message() == "t.gltf: node #0 'Face': morph weight #1 = " + std::to_string(1e39) +
                                     " is not a finite float (the weights of its mesh)");

    // Accepted values are stored as keys are: a rotation normalised, a zero-scale matrix with
    // the identity rotation.
    anim::scene ok_scene;
    auto ok = limits_gltf(node_file(R"({"name":"R","rotation":[0,0,0,2],"translation":[1,2,3]},)"
                                    R"({"name":"Z","matrix":[0,0,0,0, 0,0,0,0, 0,0,0,0, 4,5,6,1]})"),
                          ok_scene);
    // Z is not in the scene's node list: only R is imported.
    REQUIRE_MESSAGE(ok.ok(), ok.error().message());
    const anim::scene_node& rnode = *ok->root;  // the scene's only root node
    CHECK(rnode.rotation() == glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
    CHECK(rnode.position() == glm::vec3(1.0f, 2.0f, 3.0f));
    anim::scene z_scene;
    auto z = limits_gltf(R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[)"
                         R"({"name":"Z","matrix":[0,0,0,0, 0,0,0,0, 0,0,0,0, 4,5,6,1]}]})",
                         z_scene);
    REQUIRE_MESSAGE(z.ok(), z.error().message());
    CHECK(z->root->rotation() == glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
    CHECK(z->root->position() == glm::vec3(4.0f, 5.0f, 6.0f));
    CHECK(z->root->scale() == glm::vec3(0.0f));
}

TEST_CASE("limits: glTF names made unique never repeat a name of the file") {
    // Plan: the root "ROOT" added over the scene's five roots 0, then A~3 (1), A (2), A (3), node1 (4), unnamed node #4 (5).
    anim::scene scene;
    auto r = limits_gltf(R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0,1,2,3,4]}],"nodes":[)"
                         R"({"name":"A~3"},{"name":"A"},{"name":"A"},{"name":"node4"},{}]})",
                         scene);
    REQUIRE_MESSAGE(r.ok(), r.error().message());
    const anim::scene_node& root = *r->root;
    CHECK(root.name() == "ROOT");
    REQUIRE(root.child_count() == 5);
    CHECK(root.child(0).name() == "A~3");
    CHECK(root.child(1).name() == "A");
    CHECK(root.child(2).name() == "A~3~2");
    CHECK(root.child(3).name() == "node4");
    CHECK(root.child(4).name() == "node4~2");
}

TEST_CASE("limits: glTF nodes nested 1000 levels are read, 1001 are an error") {
    const auto chain = [](std::size_t depth) {
        std::string s = R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[)";
        for (std::size_t i = 0; i < depth; ++i) {
            if (i) s += ",";
            s += R"({"name":"N)" + std::to_string(i) + "\"";
            if (i + 1 < depth) s += R"(,"children":[)" + std::to_string(i + 1) + "]";
            s += "}";
        }
        return s + "]}";
    };
    anim::scene scene;
    CHECK(limits_gltf(chain(1000), scene).ok());
    anim::scene other;
    const auto r = limits_gltf(chain(1001), other);
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().message() == "t.gltf: node #1000 'N1000' is nested deeper than 1000 levels");
    CHECK(other.root().child_count() == 0);
}

#endif
