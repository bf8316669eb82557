// anim/io/bvh.hpp: anim's own BVH reader. Expected values come from the file's text, read
// here with iostreams (not the reader's from_chars), rotations composed by hand from
// matrices; on the real file also from assimp when it is available.
#include "io_test_support.hpp"

#include <anim/anim.hpp>
#include <anim/io/bvh.hpp>
#if defined(ANIM_TEST_HAVE_ASSIMP)
#include <anim/io/assimp.hpp>
#endif

#include <doctest/doctest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

using io_test::same_rotation;

// Rotation of a BVH channel list composed by hand: matrices multiplied in listing order.
glm::quat rotation_by_hand(const std::vector<std::string>& channels, const std::vector<double>& values) {
    glm::dmat4 m(1.0);
    for (std::size_t c = 0; c < channels.size(); ++c) {
        const std::string& ch = channels[c];
        if (ch.find("rotation") == std::string::npos) continue;
        const glm::dvec3 axis = ch[0] == 'X'   ? glm::dvec3(1, 0, 0)
                                : ch[0] == 'Y' ? glm::dvec3(0, 1, 0)
                                               : glm::dvec3(0, 0, 1);
        m = m * glm::rotate(glm::dmat4(1.0), glm::radians(values[c]), axis);
    }
    return glm::quat(glm::quat_cast(m));
}

// The file read independently: joints in order with their channels and offsets, End Sites,
// and the motion's lines split into numbers.
struct raw_bvh {
    struct joint {
        std::string name;
        int parent = -1;
        glm::vec3 offset{0};
        std::vector<std::string> channels;
        bool end_site = false;
    };
    std::vector<joint> joints;  // depth-first, End Sites included
    std::vector<std::vector<double>> frames;
    double frame_time = 0;

    explicit raw_bvh(const std::string& path) {
        std::ifstream in(path);
        std::string word;
        std::vector<int> open;
        int pending = -1;
        while (in >> word && word != "MOTION") {
            if (word == "ROOT" || word == "JOINT" || word == "End") {
                joint j;
                in >> j.name;  // "Site" for an End Site
                j.end_site = word == "End";
                j.parent = open.empty() ? -1 : open.back();
                if (j.end_site) j.name = "EndSite_" + joints[static_cast<std::size_t>(j.parent)].name;
                joints.push_back(j);
                pending = static_cast<int>(joints.size()) - 1;
            } else if (word == "{") {
                open.push_back(pending);
            } else if (word == "}") {
                open.pop_back();
            } else if (word == "OFFSET") {
                auto& j = joints[static_cast<std::size_t>(open.back())];
                in >> j.offset.x >> j.offset.y >> j.offset.z;
            } else if (word == "CHANNELS") {
                std::size_t n = 0;
                in >> n;
                auto& j = joints[static_cast<std::size_t>(open.back())];
                j.channels.resize(n);
                for (auto& c : j.channels) in >> c;
            }
        }
        std::string line;
        std::getline(in, line);
        std::getline(in, line);  // Frames: N
        std::getline(in, line);  // Frame Time: t
        frame_time = std::stod(line.substr(line.find(':') + 1));
        while (std::getline(in, line)) {
            std::istringstream values(line);
            std::vector<double> v;
            double x;
            while (values >> x) v.push_back(x);
            if (!v.empty()) frames.push_back(std::move(v));
        }
    }
};

const std::string small_bvh =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "  OFFSET 0 0 0\n"
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "  JOINT Chest\n"
    "  {\n"
    "    OFFSET 0 5 0\n"
    "    CHANNELS 3 Yrotation Xrotation Zrotation\n"
    "    End Site\n"
    "    {\n"
    "      OFFSET 0 3 0\n"
    "    }\n"
    "  }\n"
    "  JOINT Tail\n"
    "  {\n"
    "    OFFSET 1 2 3\n"
    "    CHANNELS 1 Yposition\n"
    "  }\n"
    "}\n"
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: 0.5\n"
    "1 2 3 90 0 0 0 0 0 7\n"
    "4 5 6 0 90 0 90 90 0 -1.5\n";

anim::result<anim::io::import_result> import_text(const std::string& text, anim::scene& scene,
                                                  anim::scene_node& parent) {
    return anim::io::import_bvh_text(text, "small.bvh", scene, parent);
}

}  // namespace

TEST_CASE("bvh: a small file gives its hierarchy, channels and keys (rotations in channel order, degrees)") {
    anim::scene scene;
    auto r = import_text(small_bvh, scene, scene.root());
    REQUIRE_MESSAGE(r.ok(), r.error().message());
    REQUIRE(r->root);
    CHECK(r->root->name() == "Hips");
    REQUIRE(r->root->child_count() == 2);
    const anim::scene_node& chest = r->root->child(0);
    CHECK(chest.name() == "Chest");
    CHECK(chest.local_transform().position == glm::vec3(0, 5, 0));
    REQUIRE(chest.child_count() == 1);
    CHECK(chest.child(0).name() == "EndSite_Chest");
    CHECK(chest.child(0).local_transform().position == glm::vec3(0, 3, 0));
    CHECK(r->root->child(1).name() == "Tail");

    REQUIRE(r->animations.size() == 1);
    const anim::animation& a = *r->animations[0];
    CHECK(a.name() == "Motion");
    CHECK(a.length() == 0.5f);  // 2 frames, 0.5 s apart
    REQUIRE(a.transform_tracks().size() == 3);
    const anim::transform_track* hips = a.find_transform_track("Hips");
    const anim::transform_track* chest_track = a.find_transform_track("Chest");
    const anim::transform_track* tail = a.find_transform_track("Tail");
    REQUIRE(hips);
    REQUIRE(chest_track);
    REQUIRE(tail);
    // Only the channels the file animates are in the mask.
    CHECK(hips->channels() == (anim::channel::position | anim::channel::rotation));
    CHECK(chest_track->channels() == anim::channel::rotation);
    CHECK(tail->channels() == anim::channel::position);
    REQUIRE(hips->position_times().size() == 2);
    CHECK(hips->position_times()[1] == 0.5f);
    CHECK(hips->positions()[0] == glm::vec3(1, 2, 3));
    CHECK(hips->positions()[1] == glm::vec3(4, 5, 6));
    const float h = std::sqrt(0.5f);
    // Frame 0: 90 degrees about z; frame 1: 90 degrees about x.
    CHECK(same_rotation(hips->rotations()[0], glm::quat(h, 0, 0, h)));
    CHECK(same_rotation(hips->rotations()[1], glm::quat(h, h, 0, 0)));
    // Chest "Yrotation Xrotation Zrotation" 90 90 0 is Ry(90) * Rx(90): z goes to -y (Rx
    // turns z to -y, Ry keeps -y). The other order would give +x.
    const glm::vec3 z_turned = chest_track->rotations()[1] * glm::vec3(0, 0, 1);
    CHECK(io_test::near(z_turned, glm::vec3(0, -1, 0), 1e-6f));
    CHECK(same_rotation(chest_track->rotations()[0], glm::quat(1, 0, 0, 0)));
    // A lone Yposition channel replaces the OFFSET's y and keeps its x and z.
    CHECK(tail->positions()[0] == glm::vec3(1, 7, 3));
    CHECK(tail->positions()[1] == glm::vec3(1, -1.5f, 3));
}

TEST_CASE("bvh: import_options choose animations, hierarchy or both") {
    anim::scene scene;
    anim::io::import_options only_motion;
    only_motion.import_hierarchy = false;
    auto m = anim::io::import_bvh_text(small_bvh, "small.bvh", scene, scene.root(), only_motion);
    REQUIRE_MESSAGE(m.ok(), m.error().message());
    CHECK(m->root == nullptr);
    CHECK(scene.root().child_count() == 0);
    REQUIRE(m->animations.size() == 1);
    CHECK(m->animations[0]->transform_tracks().size() == 3);

    anim::io::import_options only_tree;
    only_tree.import_animations = false;
    auto t = anim::io::import_bvh_text(small_bvh, "small.bvh", scene, scene.root(), only_tree);
    REQUIRE_MESSAGE(t.ok(), t.error().message());
    CHECK(t->animations.empty());
    REQUIRE(t->root);
    CHECK(t->root->name() == "Hips");
    // The motion is still checked.
    auto bad = anim::io::import_bvh_text(small_bvh + "1 2\n", "small.bvh", scene, scene.root(), only_tree);
    REQUIRE_FALSE(bad.ok());
    CHECK(bad.error().message() == "small.bvh: line 26: frame #2 has 2 values, expected 10");
}

TEST_CASE("bvh: the root track binds to the imported root; halfway between frames is the interpolation") {
    anim::scene scene;
    auto r = import_text(small_bvh, scene, scene.root());
    REQUIRE_MESSAGE(r.ok(), r.error().message());
    anim::animation_controller controller(scene, *r->root);
    controller.play_new(anim::animation_parameters(r->animations[0]));
    REQUIRE(controller.update(0.25f));
    CHECK(io_test::near(r->root->position(), glm::vec3(2.5f, 3.5f, 4.5f), 1e-6f));
    const float h = std::sqrt(0.5f);
    CHECK(
        same_rotation(r->root->rotation(), io_test::slerp_by_hand(glm::quat(h, 0, 0, h), glm::quat(h, h, 0, 0), 0.5f)));
    CHECK(io_test::near(r->root->child(1).position(), glm::vec3(1, 2.75f, 3), 1e-6f));
}

TEST_CASE("bvh: broken files are clear errors naming the file and line, and nothing is created") {
    const auto replaced = [](std::string text, const std::string& from, const std::string& to) {
        const std::size_t at = text.find(from);
        REQUIRE(at != std::string::npos);
        return text.replace(at, from.size(), to);
    };
    struct broken_case {
        std::string text;
        std::string message;  // expected text after "small.bvh: "
    };
    const std::vector<broken_case> cases = {
        {replaced(small_bvh, "CHANNELS 3 Yrotation Xrotation Zrotation", "CHANNELS 4 Yrotation Xrotation Zrotation"),
         "line 9: CHANNELS of joint 'Chest' says 4 but lists 3"},
        {replaced(small_bvh, "CHANNELS 3 Yrotation Xrotation Zrotation", "CHANNELS 2 Yrotation Xrotation Zrotation"),
         "line 9: CHANNELS of joint 'Chest' says 2 but lists more ('Zrotation')"},
        {replaced(small_bvh, "CHANNELS 1 Yposition", "CHANNELS 1 Wposition"),
         "line 18: CHANNELS of joint 'Tail' says 1 but channel #0 is 'Wposition'"},
        {replaced(small_bvh, "4 5 6 0 90", "4 5 6x 0 90"),
         "line 25: frame #1 value #2 (Hips): '6x' is not a finite number"},
        {replaced(small_bvh, "OFFSET 0 5 0", "OFFSET 0 nan 0"),
         "line 8: OFFSET of joint 'Chest': 'nan' is not a finite number"},
        {replaced(small_bvh, "MOTION\nFrames: 2\nFrame Time: 0.5\n1 2 3 90 0 0 0 0 0 7\n4 5 6 0 90 0 90 90 0 -1.5\n",
                  ""),
         "line 21: the MOTION section is missing"},
        {replaced(small_bvh, "4 5 6 0 90 0 90 90 0 -1.5", "4 5 6 0 90 0 90 90 0"),
         "line 25: frame #1 has 9 values, expected 10"},
        {replaced(small_bvh, "4 5 6 0 90 0 90 90 0 -1.5", "4 5 6 0 90 0 90 90 0 -1.5 8"),
         "line 25: frame #1 has more than the 10 values the channels need ('8')"},
        {replaced(small_bvh, "Frames: 2", "Frames: 3"),
         "line 26: frame #2 is missing: Frames says 3 but the file ends after 2"},
        {replaced(small_bvh, "Frame Time: 0.5", "Frame Time: 0"), "line 23: Frame Time must be positive"},
        {replaced(small_bvh, "Frames: 2", "Frames: -2"), "line 22: Frames: '-2' is not a count"},
        {replaced(small_bvh, "  JOINT Tail", "  Joint Tail"), "line 15: unexpected 'Joint' in joint 'Hips'"},
        {replaced(small_bvh, "HIERARCHY", "HIERARCHIE"), "line 1: the file does not start with HIERARCHY"},
        // One '}' fewer: Tail becomes Chest's child and MOTION (now line 20) lands inside Hips.
        {replaced(small_bvh, "    }\n  }\n  JOINT Tail", "    }\n  JOINT Tail"),
         "line 20: unexpected 'MOTION' in joint 'Hips'"},
        {small_bvh.substr(0, small_bvh.find("  JOINT Tail")),
         "line 2: the file ends inside joint 'Hips' (a '}' is missing)"},
        {small_bvh + "ROOT Other\n", "line 26: unexpected 'ROOT'"},
        {replaced(small_bvh, "JOINT Tail", "JOINT Chest"), ""},  // a repeated name is not an error (renamed)
    };
    for (const auto& c : cases) {
        CAPTURE(c.message);
        anim::scene scene;
        anim::scene_node& holder = scene.root().create_child("Holder");
        auto r = import_text(c.text, scene, holder);
        if (c.message.empty()) {
            REQUIRE_MESSAGE(r.ok(), r.error().message());
            CHECK(r->root->child(1).name() == "Chest~3");  // node index 3 in depth-first order
            CHECK(r->animations[0]->find_transform_track("Chest~3"));
            continue;
        }
        REQUIRE_FALSE(r.ok());
        CHECK(r.error().code() == anim::errc::parse_error);
        const std::string& m = r.error().message();
        CHECK_MESSAGE(m.rfind("small.bvh: " + c.message, 0) == 0, m);
        CHECK(holder.child_count() == 0);
    }

    // 1000 levels of nesting are accepted, 1001 are not (the root is level 1).
    const auto nested = [](int depth) {
        std::string text = "HIERARCHY\nROOT j0\n{\n";
        for (int i = 1; i < depth; ++i) text += "JOINT j" + std::to_string(i) + "\n{\n";
        for (int i = 0; i < depth; ++i) text += "}\n";
        return text + "MOTION\nFrames: 0\nFrame Time: 0.1\n";
    };
    {
        anim::scene scene;
        auto deep = import_text(nested(1000), scene, scene.root());
        REQUIRE_MESSAGE(deep.ok(), deep.error().message());
        CHECK(deep->animations[0]->transform_tracks().empty());  // no channels, no tracks
        auto deeper = import_text(nested(1001), scene, scene.root());
        REQUIRE_FALSE(deeper.ok());
        // Line 3 + 2 * 1000 - 1: the name line of the 1001st joint, j1000.
        CHECK(deeper.error().message() == "small.bvh: line 2002: joints nested deeper than 1000 levels");
    }

    anim::scene scene;
    auto missing = anim::io::import_bvh("no/such/file.bvh", scene, scene.root());
    REQUIRE_FALSE(missing.ok());
    CHECK(missing.error().message() == "no/such/file.bvh: cannot open the file");
}

TEST_CASE("bvh: every cut of a valid file before its last value is an error, never a partial import") {
    const std::size_t last_value = small_bvh.rfind(' ') + 1;
    for (std::size_t n = 0; n < last_value; ++n) {
        anim::scene scene;
        auto r = import_text(small_bvh.substr(0, n), scene, scene.root());
        CAPTURE(n);
        REQUIRE_FALSE(r.ok());
        CHECK(r.error().message().rfind("small.bvh: line ", 0) == 0);
        CHECK(scene.root().child_count() == 0);
    }
}

TEST_CASE("bvh: frame lines beyond the announced count are checked and ignored; other text after them is an error") {
    anim::scene scene;
    auto extra = import_text(small_bvh + "7 8 9 0 0 0 0 0 0 1\n\n", scene, scene.root());
    REQUIRE_MESSAGE(extra.ok(), extra.error().message());
    CHECK(extra->animations[0]->find_transform_track("Hips")->position_times().size() == 2);
    anim::scene other;
    auto junk = import_text(small_bvh + "7 8 9 0 0 0\n", other, other.root());
    REQUIRE_FALSE(junk.ok());
    CHECK(junk.error().message() == "small.bvh: line 26: frame #2 has 6 values, expected 10");
    CHECK(other.root().child_count() == 0);
}

#if defined(ANIM_ASSIMP_MODELS_DIR)

TEST_CASE("bvh: 01_01.bvh - hierarchy and sampled keys equal the file's numbers") {
    const std::string path = io_test::models_dir() + "/BVH/01_01.bvh";
    const raw_bvh raw(path);
    REQUIRE(raw.frames.size() == 2752);
    anim::scene scene;
    anim::scene_node& holder = scene.root().create_child("Holder");
    auto r = anim::io::import_bvh(path, scene, holder);
    REQUIRE_MESSAGE(r.ok(), r.error().message());
    REQUIRE(r->root);
    CHECK(r->root->parent() == &holder);

    // Hierarchy: depth-first order, names, parents and offsets as written.
    std::vector<const anim::scene_node*> nodes;
    std::vector<const anim::scene_node*> stack{r->root};
    while (!stack.empty()) {
        const anim::scene_node* n = stack.back();
        stack.pop_back();
        nodes.push_back(n);
        for (std::size_t c = n->child_count(); c-- > 0;) stack.push_back(&n->child(c));
    }
    REQUIRE(nodes.size() == raw.joints.size());
    std::size_t joints = 0;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        const auto& j = raw.joints[i];
        CAPTURE(j.name);
        CHECK(nodes[i]->name() == j.name);
        CHECK(nodes[i]->local_transform().position == j.offset);
        if (j.parent >= 0) CHECK(nodes[i]->parent() == nodes[static_cast<std::size_t>(j.parent)]);
        if (!j.end_site) ++joints;
    }
    CHECK(joints == 31);

    const anim::animation& a = *r->animations[0];
    CHECK(a.length() == doctest::Approx(2751 * raw.frame_time));
    CHECK(a.transform_tracks().size() == 31);
    // Frames 0, 1, 1000 and the last: every joint's position and rotation at the key time,
    // and halfway to the next frame the interpolation computed here.
    for (const std::size_t f : {std::size_t{0}, std::size_t{1}, std::size_t{1000}, std::size_t{2751}}) {
        const float t = static_cast<float>(static_cast<double>(f) * raw.frame_time);
        std::size_t at = 0;  // index of the joint's first value in the frame
        for (std::size_t i = 0; i < raw.joints.size(); ++i) {
            const auto& j = raw.joints[i];
            if (j.end_site) continue;
            CAPTURE(j.name);
            CAPTURE(f);
            const anim::transform_track* track = a.find_transform_track(j.name);
            REQUIRE(track);
            const auto values_at = [&](std::size_t frame) {
                return std::vector<double>(
                    raw.frames[frame].begin() + static_cast<std::ptrdiff_t>(at),
                    raw.frames[frame].begin() + static_cast<std::ptrdiff_t>(at + j.channels.size()));
            };
            const auto position_at = [&](std::size_t frame) {
                glm::vec3 p = j.offset;
                const auto v = values_at(frame);
                for (std::size_t c = 0; c < j.channels.size(); ++c)
                    if (j.channels[c].find("position") != std::string::npos)
                        p[j.channels[c][0] - 'X'] = static_cast<float>(v[c]);
                return p;
            };
            anim::transform_hint hint;
            const anim::transform s = track->sample(t, a.length(), false, hint);
            const glm::quat q = rotation_by_hand(j.channels, values_at(f));
            CHECK(same_rotation(s.rotation, q));
            const bool positioned = j.channels.size() == 6;  // only Hips in this file
            CHECK(has_channel(track->channels(), anim::channel::position) == positioned);
            if (positioned) CHECK(s.position == position_at(f));
            if (f + 1 < raw.frames.size()) {
                const float t1 = static_cast<float>(static_cast<double>(f + 1) * raw.frame_time);
                const anim::transform mid = track->sample(0.5f * (t + t1), a.length(), false, hint);
                const float frac = (0.5f * (t + t1) - t) / (t1 - t);
                CHECK(same_rotation(mid.rotation,
                                    io_test::slerp_by_hand(q, rotation_by_hand(j.channels, values_at(f + 1)), frac)));
                if (positioned) {
                    const glm::vec3 p0 = position_at(f), p1 = position_at(f + 1);
                    CHECK(io_test::near(mid.position, p0 + (p1 - p0) * frac, 1e-5f));
                }
            }
            at += j.channels.size();
        }
        CHECK(at == raw.frames[f].size());
    }
}

#if defined(ANIM_TEST_HAVE_ASSIMP)
TEST_CASE("bvh: 01_01.bvh agrees with the assimp import (names, tree, every key within float rounding)") {
    const std::string path = io_test::models_dir() + "/BVH/01_01.bvh";
    anim::scene ours_scene, theirs_scene;
    auto ours = anim::io::import_bvh(path, ours_scene, ours_scene.root());
    auto theirs = anim::io::import_assimp(path, theirs_scene, theirs_scene.root());
    REQUIRE_MESSAGE(ours.ok(), ours.error().message());
    REQUIRE_MESSAGE(theirs.ok(), theirs.error().message());

    // Same tree: names, child order, local transforms.
    std::vector<std::pair<const anim::scene_node*, const anim::scene_node*>> stack{{ours->root, theirs->root}};
    int tree_mismatches = 0;
    while (!stack.empty()) {
        auto [o, t] = stack.back();
        stack.pop_back();
        if (o->name() != t->name() || o->child_count() != t->child_count() ||
            !io_test::near(o->local_transform().position, t->local_transform().position, 1e-6f) ||
            !same_rotation(o->local_transform().rotation, t->local_transform().rotation)) {
            if (tree_mismatches++ == 0) MESSAGE("'" << o->name() << "' vs '" << t->name() << "'");
            continue;
        }
        for (std::size_t c = 0; c < o->child_count(); ++c) stack.push_back({&o->child(c), &t->child(c)});
    }
    CHECK(tree_mismatches == 0);

    const anim::animation& a = *ours->animations[0];
    const anim::animation& b = *theirs->animations[0];
    CHECK(a.name() == b.name());
    // Key times: f * frame time here, f / (1 / frame time) in assimp: a float ulp apart.
    CHECK(a.length() == doctest::Approx(b.length()).epsilon(1e-6));
    REQUIRE(a.transform_tracks().size() == b.transform_tracks().size());
    int key_mismatches = 0;
    for (std::size_t i = 0; i < b.transform_tracks().size(); ++i) {
        const anim::transform_track& tb = b.transform_tracks()[i];
        const anim::transform_track& ta = a.transform_tracks()[i];
        CAPTURE(tb.name());
        CHECK(ta.name() == tb.name());  // same order, same names
        REQUIRE(ta.rotation_times().size() == tb.rotation_times().size());
        for (std::size_t k = 0; k < tb.rotations().size(); ++k)
            if (!same_rotation(ta.rotations()[k], tb.rotations()[k]) ||
                std::abs(ta.rotation_times()[k] - tb.rotation_times()[k]) >
                    1e-6f * std::max(1.0f, tb.rotation_times()[k]))
                if (key_mismatches++ == 0) MESSAGE("rotation key #" << k);
        if (has_channel(ta.channels(), anim::channel::position)) {
            REQUIRE(ta.positions().size() == tb.positions().size());
            for (std::size_t k = 0; k < tb.positions().size(); ++k)
                if (!io_test::near(ta.positions()[k], tb.positions()[k], 1e-6f) && key_mismatches++ == 0)
                    MESSAGE("position key #" << k);
        } else {
            // assimp keeps the joint's offset as a single position key; ours leaves the
            // channel out and the node keeps that offset.
            REQUIRE(tb.positions().size() == 1);
            const anim::scene_node* node = ours->root->find_descendant(ta.name());
            REQUIRE(node);
            // assimp's own number parser can differ from the correctly rounded value in the
            // last bit.
            CHECK(io_test::near(node->local_transform().position, tb.positions()[0], 1e-6f));
        }
        CHECK_FALSE(has_channel(ta.channels(), anim::channel::scale));
    }
    CHECK(key_mismatches == 0);
}
#endif

#endif
