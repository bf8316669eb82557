// Snapshots of the controller's own state (docs/controller.md, "Controller state"): layer
// masks, root-motion settings and pinned sync leaders are stored by save_snapshot and restored
// by load_snapshot, in both forms; bad state is refused with what and where, nothing changed.

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include "test_support.hpp"

#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace {

/// Actor
///   Hips
///     Spine
///   Tail (only in the "full" scene)
struct cs_scene {
    anim::scene scene;
    anim::scene_node* actor = &scene.root().create_child("Actor");
    anim::scene_node* hips = &actor->create_child("Hips");
    anim::scene_node* spine = &hips->create_child("Spine");
    explicit cs_scene(bool with_tail = true) {
        if (with_tail) actor->create_child("Tail");
    }
};

/// Hips from (0,0,0) at 0 s to (`hips`,0,0) at `length` s, Spine from (0,0,0) to (0,`spine`,0).
std::shared_ptr<anim::animation> cs_clip(const char* name, float length, float hips, float spine) {
    auto a = anim_test::empty_animation(name, length);
    auto& h = a->add_transform_track("Hips", anim::channel::position);
    REQUIRE(h.add_key({0.0f, {0.0f, 0.0f, 0.0f}}));
    REQUIRE(h.add_key({length, {hips, 0.0f, 0.0f}}));
    auto& s = a->add_transform_track("Spine", anim::channel::position);
    REQUIRE(s.add_key({0.0f, {0.0f, 0.0f, 0.0f}}));
    REQUIRE(s.add_key({length, {0.0f, spine, 0.0f}}));
    return a;
}

struct cs_fixture {
    std::shared_ptr<anim::animation> walk = cs_clip("walk", 1.0f, 1.0f, 2.0f);
    std::shared_ptr<anim::animation> run = cs_clip("run", 0.5f, 2.0f, 4.0f);
    std::function<std::shared_ptr<const anim::animation>(const std::string&)> lib =
        [this](const std::string& name) -> std::shared_ptr<const anim::animation> {
        if (name == "walk") return walk;
        if (name == "run") return run;
        return nullptr;
    };

    /// walk (layer 0, weight 1) and run (layer 1, weight 0.5) in sync group "loco"; run's layer
    /// masked to the Spine; root motion of the Hips on the ground plane of +Z up; run pinned
    /// as the leader, where the default would be the heavier walk.
    void set_up(anim::animation_controller& c) {
        REQUIRE(c.play_new(anim::animation_parameters(walk).set_looped().set_sync_group("loco")) == 0);
        REQUIRE(c.play_new(anim::animation_parameters(run).set_looped().set_layer(1).set_weight(0.5f).set_sync_group(
                    "loco")) == 1);
        REQUIRE(c.set_layer_mask(1, anim::bone_mask(0.0f).set_subtree("Spine", 1.0f)));
        anim::root_motion_settings rm;
        rm.bone = "Hips";
        rm.mode = anim::root_motion_mode::ground_translation;
        rm.keep_root_in_place = false;
        rm.up = {0.0f, 0.0f, 2.0f};  // normalised to (0, 0, 1) by set_root_motion
        REQUIRE(c.set_root_motion(rm));
        REQUIRE(c.get_sync_leader("loco") == 0);
        REQUIRE(c.set_sync_leader("loco", 1));
    }
};

bool cs_same_bits(glm::vec3 a, glm::vec3 b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void cs_check_restored(const anim::animation_controller& c) {
    REQUIRE(c.layer_mask(1));
    CHECK(*c.layer_mask(1) == anim::bone_mask(0.0f).set_subtree("Spine", 1.0f));
    CHECK_FALSE(c.layer_mask(2));
    REQUIRE(c.has_root_motion());
    CHECK(c.get_root_motion_settings().bone == "Hips");
    CHECK(c.get_root_motion_settings().mode == anim::root_motion_mode::ground_translation);
    CHECK_FALSE(c.get_root_motion_settings().keep_root_in_place);
    CHECK(c.get_root_motion_settings().up == glm::vec3(0.0f, 0.0f, 1.0f));
    CHECK(c.get_sync_leader("loco") == 1);
}

}  // namespace

TEST_CASE_FIXTURE(cs_fixture, "snapshot: the controller's layer masks, root motion and sync leaders round-trip") {
    cs_scene a_scene;
    anim::animation_controller a(a_scene.scene, *a_scene.actor);
    set_up(a);

    const auto text = anim::save_snapshot(a, anim::snapshot_format::text);
    REQUIRE_MESSAGE(text, text.error().message());
    // The state lines come between the last instance and the end line, in the writer's order.
    const std::string state_lines =
        "controller layer_masks=1 root_motion=true sync_leaders=1\n"
        "layer_mask layer=1 mask=0;S\"Spine\"=1\n"
        "root_motion bone=\"Hips\" mode=ground_translation keep_root_in_place=false up=0,0,1\n"
        "sync_leader group=\"loco\" instance=1\n"
        "end\n";
    REQUIRE(text->size() > state_lines.size());
    CHECK(text->substr(text->size() - state_lines.size()) == state_lines);
    CHECK(text->rfind("anim-snapshot 4 instances=2\n", 0) == 0);

    for (const auto format : {anim::snapshot_format::text, anim::snapshot_format::binary}) {
        CAPTURE(format == anim::snapshot_format::text ? "text" : "binary");
        cs_scene source_scene;
        anim::animation_controller source(source_scene.scene, *source_scene.actor);
        set_up(source);
        const auto data = anim::save_snapshot(source, format);
        REQUIRE_MESSAGE(data, data.error().message());
        cs_scene b_scene;
        anim::animation_controller b(b_scene.scene, *b_scene.actor);
        // State the snapshot replaces: a mask on layer 2, other root-motion settings.
        REQUIRE(b.set_layer_mask(2, anim::bone_mask(0.5f)));
        anim::root_motion_settings other;
        other.bone = "Spine";
        REQUIRE(b.set_root_motion(other));
        const anim::status loaded = anim::load_snapshot(b, *data, lib);
        REQUIRE_MESSAGE(loaded, loaded.message());
        cs_check_restored(b);

        // Both play on bit for bit: poses and root-motion deltas, 10 frames of 0.05 s.
        for (int frame = 0; frame < 10; ++frame) {
            REQUIRE(source.update(0.05f));
            REQUIRE(b.update(0.05f));
            CHECK(cs_same_bits(source_scene.hips->position(), b_scene.hips->position()));
            CHECK(cs_same_bits(source_scene.spine->position(), b_scene.spine->position()));
            CHECK(cs_same_bits(source.root_motion().translation, b.root_motion().translation));
        }
        // And a snapshot of the restored controller restores again.
        const auto again = anim::save_snapshot(b, format);
        REQUIRE(again);
        cs_scene c_scene;
        anim::animation_controller c(c_scene.scene, *c_scene.actor);
        REQUIRE(anim::load_snapshot(c, *again, lib));
        cs_check_restored(c);
    }
}

TEST_CASE_FIXTURE(cs_fixture, "snapshot: the restored root motion moves the character as the original did") {
    // walk alone: Hips x = t over 1 s, so a 0.25 s step moves 0.25 on the ground (x, y) plane
    // of +Z up; keep_root_in_place is false, so the Hips show x = 0.25 too.
    cs_scene a_scene;
    anim::animation_controller a(a_scene.scene, *a_scene.actor);
    REQUIRE(a.play_new(anim::animation_parameters(walk).set_looped()) == 0);
    anim::root_motion_settings rm;
    rm.bone = "Hips";
    rm.mode = anim::root_motion_mode::ground_translation;
    rm.keep_root_in_place = false;
    rm.up = {0.0f, 0.0f, 1.0f};
    REQUIRE(a.set_root_motion(rm));
    const auto saved = anim::save_snapshot(a);
    REQUIRE(saved);

    cs_scene b_scene;
    anim::animation_controller b(b_scene.scene, *b_scene.actor);
    REQUIRE(anim::load_snapshot(b, *saved, lib));
    REQUIRE(b.update(0.25f));
    CHECK(b.root_motion().translation == glm::vec3(0.25f, 0.0f, 0.0f));
    CHECK(b_scene.hips->position() == glm::vec3(0.25f, 0.0f, 0.0f));

    // A snapshot of a controller without root motion turns it off.
    cs_scene c_scene;
    anim::animation_controller plain(c_scene.scene, *c_scene.actor);
    REQUIRE(plain.play_new(anim::animation_parameters(walk).set_looped()) == 0);
    const auto without = anim::save_snapshot(plain);
    REQUIRE(without);
    REQUIRE(anim::load_snapshot(b, *without, lib));
    CHECK_FALSE(b.has_root_motion());
    REQUIRE(b.update(0.25f));
    CHECK(b.root_motion().translation == glm::vec3(0.0f));
}

TEST_CASE_FIXTURE(cs_fixture, "snapshot: instance lists alone leave the controller's own state as it is") {
    cs_scene a_scene;
    anim::animation_controller a(a_scene.scene, *a_scene.actor);
    set_up(a);
    // write_snapshot_* of the list alone: version 4 with the state flag 0 / no controller line.
    const auto binary = anim::write_snapshot_binary(a.get_all_animation_parameters());
    const auto text = anim::write_snapshot_text(a.get_all_animation_parameters());
    REQUIRE(binary);
    REQUIRE(text);
    CHECK(binary->back() == 0);
    CHECK(text->find("\ncontroller ") == std::string::npos);

    for (const std::string* data : {&*text, &*binary}) {
        cs_scene b_scene;
        anim::animation_controller b(b_scene.scene, *b_scene.actor);
        REQUIRE(b.set_layer_mask(2, anim::bone_mask(0.5f)));
        REQUIRE(anim::load_snapshot(b, *data, lib));
        CHECK(b.get_num_animations() == 2);
        REQUIRE(b.layer_mask(2));
        CHECK(*b.layer_mask(2) == anim::bone_mask(0.5f));
        CHECK_FALSE(b.layer_mask(1));
        CHECK_FALSE(b.has_root_motion());
        CHECK(b.get_sync_leader("loco") == 0);  // the default: the heavier walk
    }

    // The reader of the list returns the state separately when asked.
    anim::snapshot_controller_state st;
    bool stored = true;
    const auto list = anim::read_snapshot(*binary, lib, st, &stored);
    REQUIRE(list);
    CHECK_FALSE(stored);
    const auto full = anim::save_snapshot(a, anim::snapshot_format::text);
    REQUIRE(full);
    const auto with_state = anim::read_snapshot(*full, lib, st, &stored);
    REQUIRE(with_state);
    CHECK(stored);
    REQUIRE(st.layer_masks.size() == 1);
    CHECK(st.layer_masks[0].layer == 1);
    CHECK(st.has_root_motion);
    REQUIRE(st.sync_leaders.size() == 1);
    CHECK(st.sync_leaders[0].group == "loco");
    CHECK(st.sync_leaders[0].instance == 1);
    CHECK(st == anim::controller_state_of(a));
}

TEST_CASE_FIXTURE(cs_fixture, "snapshot: bad controller state is refused with what and where, nothing changed") {
    cs_scene a_scene;
    anim::animation_controller a(a_scene.scene, *a_scene.actor);
    set_up(a);
    const std::string text = *anim::save_snapshot(a, anim::snapshot_format::text);
    const std::string binary = *anim::save_snapshot(a, anim::snapshot_format::binary);
    // Text lines: 1 header, 2-3 instances, 4 controller, 5 layer_mask, 6 root_motion,
    // 7 sync_leader, 8 end.
    const auto replace = [](std::string s, const std::string& from, const std::string& to) {
        const auto at = s.find(from);
        REQUIRE(at != std::string::npos);
        return s.replace(at, from.size(), to);
    };

    cs_scene b_scene;
    anim::animation_controller b(b_scene.scene, *b_scene.actor);
    REQUIRE(b.play_new(anim::animation_parameters(walk)) == 0);
    REQUIRE(b.set_layer_mask(0, anim::bone_mask(0.25f)));
    const auto before = b.get_all_animation_parameters();
    const auto unchanged = [&] {
        CHECK(b.get_num_animations() == before.size());
        CHECK(anim::identical(b.get_all_animation_parameters()[0], before[0]));
        REQUIRE(b.layer_mask(0));
        CHECK(*b.layer_mask(0) == anim::bone_mask(0.25f));
        CHECK_FALSE(b.layer_mask(1));
        CHECK_FALSE(b.has_root_motion());
    };

    std::string data, expected;
    SUBCASE("a sync leader past the list") {
        data = replace(text, "instance=1\nend", "instance=5\nend");
        expected =
            "text snapshot: line 4: controller state: sync leader of group 'loco': instance 5 is not in the "
            "list of 2 instances";
    }
    SUBCASE("a sync leader outside its group") {
        data = replace(text, "sync_leader group=\"loco\"", "sync_leader group=\"jump\"");
        expected =
            "text snapshot: line 4: controller state: sync leader of group 'jump': instance 1 is in sync "
            "group 'loco'";
    }
    SUBCASE("an unknown root motion mode") {
        data = replace(text, "mode=ground_translation", "mode=ground_translation|sideways");
        // "root_motion bone=\"Hips\" mode=" is 29 characters: the second name starts at column 49.
        expected = "text snapshot: line 6, column 49: unknown root motion mode 'sideways'";
    }
    SUBCASE("a zero up axis") {
        data = replace(text, "up=0,0,1", "up=0,0,0");
        expected = "text snapshot: line 4: controller state: root motion: the up axis is zero";
    }
    SUBCASE("an up axis that is not of unit length") {
        // A controller holds it normalised, so a snapshot must too: 0,0,2 has length 2.
        data = replace(text, "up=0,0,1", "up=0,0,2");
        expected =
            "text snapshot: line 4: controller state: root motion: the up axis has length 2.000000, not 1 "
            "(within 1e-6)";
    }
    SUBCASE("a layer mask weight outside [0, 1]") {
        data = replace(text, "S\"Spine\"=1\n", "S\"Spine\"=2\n");
        expected =
            "text snapshot: line 4: controller state: layer mask of layer 1: bone mask: entry #0 ('Spine'): "
            "weight 2.000000 is not a number in [0, 1]";
    }
    SUBCASE("a state line missing") {
        data = replace(text, "sync_leader group=\"loco\" instance=1\n", "");
        expected = "text snapshot: line 7, column 1: expected a 'sync_leader' line";
    }
    SUBCASE("binary: a bad state flag") {
        // The state block follows the two records; its flag is the byte after them. The last
        // 4 + 4 + "loco" + 4 bytes are the one sync leader, before them the count (4), and so
        // on: easier to find it as the byte that the list-alone form ends with.
        const std::string list_alone = *anim::write_snapshot_binary(a.get_all_animation_parameters());
        const std::size_t flag_at = list_alone.size() - 1;
        data = binary;
        data[flag_at] = 2;
        expected = "binary snapshot: byte " + std::to_string(flag_at) + ": controller state flag 2 is not 0 or 1";
    }
    SUBCASE("binary: a cut state block") {
        data = binary.substr(0, binary.size() - 2);
        expected = "binary snapshot: byte " + std::to_string(binary.size() - 4) +
                   ": truncated: sync leader instance needs 4 bytes, 2 left";
    }
    SUBCASE("a root-motion bone this scene lacks") {
        // Tail exists under a's node, not under b's.
        anim::root_motion_settings tail;
        tail.bone = "Tail";
        REQUIRE(a.set_root_motion(tail));
        data = *anim::save_snapshot(a);
        cs_scene short_scene(false);
        anim::animation_controller c(short_scene.scene, *short_scene.actor);
        expected =
            "set_root_motion: bone 'Tail' is neither below the controller's node 'Actor' nor a bone of its "
            "skeleton; root motion unchanged";
        REQUIRE(c.play_new(anim::animation_parameters(walk)) == 0);
        REQUIRE(c.set_layer_mask(0, anim::bone_mask(0.25f)));
        const auto c_before = c.get_all_animation_parameters();
        const anim::status s = anim::load_snapshot(c, data, lib);
        CHECK_FALSE(s);
        CHECK(s.message() == expected);
        CHECK(c.last_error().message() == expected);
        CHECK(c.get_num_animations() == 1);
        CHECK(anim::identical(c.get_all_animation_parameters()[0], c_before[0]));
        REQUIRE(c.layer_mask(0));
        CHECK(*c.layer_mask(0) == anim::bone_mask(0.25f));
        CHECK_FALSE(c.has_root_motion());
        return;
    }
    const anim::status s = anim::load_snapshot(b, data, lib);
    CHECK_FALSE(s);
    CHECK(s.message() == expected);
    CHECK(b.last_error().message() == expected);
    unchanged();
}

TEST_CASE_FIXTURE(cs_fixture, "snapshot: the writers refuse a controller state the readers would reject") {
    std::vector<anim::animation_parameters> list{anim::animation_parameters(walk).set_sync_group("loco")};
    anim::snapshot_controller_state st;
    st.sync_leaders.push_back({"loco", 3});
    const auto binary = anim::write_snapshot_binary(list, st);
    REQUIRE_FALSE(binary);
    CHECK(binary.error().message() ==
          "write_snapshot_binary: controller state: sync leader of group 'loco': "
          "instance 3 is not in the list of 1 instances");
    st.sync_leaders.clear();
    st.layer_masks.push_back({2, anim::bone_mask(0.0f)});
    st.layer_masks.push_back({1, anim::bone_mask(0.0f)});
    const auto text = anim::write_snapshot_text(list, st);
    REQUIRE_FALSE(text);
    CHECK(text.error().message() ==
          "write_snapshot_text: controller state: layer mask of layer 1: layers must ascend, each once");
}
