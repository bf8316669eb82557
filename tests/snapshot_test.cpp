// Controller snapshots (docs/controller.md, "Snapshots"): bit-identical restore in both
// forms, the byte and text layouts written out by hand, and rejection of broken input with
// the controller left unchanged.

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include "allocation_counter.hpp"
#include "test_support.hpp"

#include <bit>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace {

using anim_test::line_animation;

using params = anim::animation_parameters;

struct library {
    std::map<std::string, std::shared_ptr<const anim::animation>> by_name;
    void add(const std::shared_ptr<anim::animation>& a) { by_name[a->name()] = a; }
    std::shared_ptr<const anim::animation> operator()(const std::string& name) const {
        const auto it = by_name.find(name);
        return it == by_name.end() ? nullptr : it->second;
    }
};

void check_identical(const std::vector<params>& expected, const std::vector<params>& actual) {
    REQUIRE(expected.size() == actual.size());
    for (std::size_t i = 0; i < expected.size(); ++i) {
        INFO("instance " << i << ": expected " << expected[i] << " got " << actual[i]);
        CHECK(anim::identical(expected[i], actual[i]));
    }
}

bool same_bits(glm::vec3 a, glm::vec3 b) {
    return std::bit_cast<std::uint32_t>(a.x) == std::bit_cast<std::uint32_t>(b.x) &&
           std::bit_cast<std::uint32_t>(a.y) == std::bit_cast<std::uint32_t>(b.y) &&
           std::bit_cast<std::uint32_t>(a.z) == std::bit_cast<std::uint32_t>(b.z);
}

std::string bytes(std::initializer_list<int> values) {
    std::string s;
    for (int v : values) s.push_back(static_cast<char>(v));
    return s;
}

struct snapshot_fixture {
    library lib;
    std::shared_ptr<anim::animation> walk = line_animation("walk", 1.0f, {1, 0, 0});
    std::shared_ptr<anim::animation> wave = line_animation("wave \"big\"\n\\", 0.8f, {0, 1, 0});
    std::shared_ptr<anim::animation> nod = line_animation("nod", 2.0f, {0, 0, 1});
    anim::scene scene;
    anim::scene_node& actor = scene.root().create_child("Actor");
    anim::animation_controller controller{scene, actor};

    snapshot_fixture() {
        lib.add(walk);
        lib.add(wave);
        lib.add(nod);
    }

    /// Overlapping fades, layers, additive, odd ranges, negative speed, -0 and a mid-fade step.
    void play_something() {
        REQUIRE(controller.play_new(params(walk).set_looped().set_speed(1.3f), 0.3f) != anim::npos);
        REQUIRE(controller.update(1.0f / 60.0f));
        REQUIRE(
            controller.play_new(params(wave).set_looped().set_layer(2).set_additive().set_weight(0.7f).set_start_bone(
                "Spine \"upper\"")) != anim::npos);
        REQUIRE(controller.play_new(params(nod)
                                        .set_time_range(0.25f, 1.75f)
                                        .set_time(1.0f)
                                        .set_speed(-0.5f)
                                        .set_auto_fade_out(0.4f)
                                        .set_keep_on_zero_weight()) != anim::npos);
        REQUIRE(controller.play_new(params(walk).set_keep_on_completion().set_speed(-0.0f)) != anim::npos);
        for (int i = 0; i < 7; ++i) REQUIRE(controller.update(0.0371f));
        REQUIRE(controller.fade(nod, 0.2f, 0.25f));
        REQUIRE(controller.update(0.01f));
        REQUIRE(controller.get_num_animations() == 4);
    }
};

}  // namespace

TEST_CASE_FIXTURE(snapshot_fixture, "snapshot: binary and text restore bit for bit and play on identically") {
    play_something();
    const auto state = controller.get_all_animation_parameters();
    for (const auto format : {anim::snapshot_format::binary, anim::snapshot_format::text}) {
        CAPTURE(static_cast<int>(format));
        const auto saved = anim::save_snapshot(controller, format);
        REQUIRE(saved);

        anim::scene other_scene;
        anim::scene_node& other_actor = other_scene.root().create_child("Actor");
        anim::animation_controller other(other_scene, other_actor);
        REQUIRE(other.play_new(params(nod).set_looped()) == 0);  // replaced by the snapshot
        const anim::status loaded = anim::load_snapshot(other, *saved, lib);
        REQUIRE_MESSAGE(loaded, loaded.message());
        check_identical(state, other.get_all_animation_parameters());

        // Saving the restored state gives the same bytes.
        const auto again = anim::save_snapshot(other, format);
        REQUIRE(again);
        CHECK(*again == *saved);

        // Both play on identically (a copy of the source is advanced alongside).
        anim::scene source_scene;
        anim::scene_node& source_actor = source_scene.root().create_child("Actor");
        anim::animation_controller source(source_scene, source_actor);
        REQUIRE(source.replace_animations(state, 0.0f, 0.0f));
        for (int frame = 0; frame < 40; ++frame) {
            REQUIRE(source.update(0.029f));
            REQUIRE(other.update(0.029f));
            CHECK(same_bits(source_actor.position(), other_actor.position()));
            check_identical(source.get_all_animation_parameters(), other.get_all_animation_parameters());
        }
    }
}

TEST_CASE_FIXTURE(snapshot_fixture, "snapshot: the binary layout, byte by byte") {
    params p = params(walk).set_looped().set_layer(3).set_additive().set_time(0.5f).set_speed(2.0f);
    p.instance_index = 258;
    p.weight = 0.25f;
    p.target_weight_delay = 1.0f;
    const auto saved = anim::write_snapshot_binary(std::vector<params>{p});
    REQUIRE(saved);
    const std::string expected = std::string("ANIMSNAP", 8) + bytes({4, 0}) +
                                 bytes({1, 0, 0, 0}) +                                    // version 4, 1 instance
                                 bytes({4, 0, 0, 0}) + "walk" +                           // animation name
                                 bytes({2, 1, 0, 0, 0, 0, 0, 0}) +                        // instance_index 258
                                 bytes({3, 0, 0, 0}) +                                    // layer 3
                                 bytes({1 | 2 | 4}) + bytes({1}) +                        // flags, blend mode additive
                                 bytes({0, 0, 0, 0}) +                                    // start bone ""
                                 bytes({0, 0, 0, 0}) +                                    // sync group ""
                                 bytes({0, 0, 0, 0, 0, 0, 0xE0, 0x3F}) +                  // time 0.5 (double)
                                 bytes({0, 0, 0, 0}) + bytes({0, 0, 0x80, 0x3F}) +        // time_min 0, time_max 1
                                 bytes({0, 0, 0, 0x40}) +                                 // speed 2
                                 bytes({0, 0, 0x80, 0x3E}) + bytes({0, 0, 0x80, 0x3F}) +  // weight 0.25, target 1
                                 bytes({0, 0, 0x80, 0x3F}) + bytes({0, 0, 0, 0}) +        // delay 1, auto fade-out 0
                                 bytes({0}) +                                             // no mask (version 3)
                                 bytes({0});      // no controller state (version 4)
    CHECK(saved->size() == 14 + 62 + 4 + 1 + 1);  // header, fixed record part, "walk", mask flag, state flag
    CHECK(*saved == expected);
}

TEST_CASE_FIXTURE(snapshot_fixture, "snapshot: the text layout") {
    params p = params(wave).set_start_bone("Spine").set_time(0.1f).set_weight(0.3f);
    p.target_weight = 1.0f;
    p.target_weight_delay = 0.5f;
    p.speed = -0.0f;
    const auto saved = anim::write_snapshot_text(std::vector<params>{p});
    REQUIRE(saved);
    // 0.1f prints as 0.10000000149011612 in double (the time is kept in double).
    CHECK(*saved ==
          "anim-snapshot 4 instances=1\n"
          "animation=\"wave \\\"big\\\"\\n\\\\\" instance_index=0 layer=0 blend_mode=lerp start_bone=\"Spine\" "
          "looped=false remove_on_completion=true remove_on_zero_weight=true time=0.10000000149011612 time_min=0 "
          "time_max=0.8 speed=-0 weight=0.3 target_weight=1 target_weight_delay=0.5 auto_fade_out_time=0 mask=none "
          "ping_pong=false ping_pong_reversed=false sync_group=\"\"\n"
          "end\n");
    const auto back = anim::read_snapshot_text(*saved, lib);
    REQUIRE_MESSAGE(back, back.error().message());
    check_identical({p}, *back);
    CHECK(std::bit_cast<std::uint32_t>((*back)[0].speed) == 0x80000000u);  // -0 survives

    // Keys in another order and extra blanks read the same.
    const std::string shuffled =
        "anim-snapshot 2 instances=1\n"
        "auto_fade_out_time=0  target_weight_delay=0.5 target_weight=1 weight=0.3 speed=-0 time_max=0.8 "
        "time_min=0 time=0.10000000149011612 remove_on_zero_weight=true remove_on_completion=true looped=false "
        "start_bone=\"Spine\" blend_mode=lerp layer=0 instance_index=0 animation=\"wave \\x22big\\x22\\n\\\\\"\n"
        "end";
    const auto reordered = anim::read_snapshot_text(shuffled, lib);
    REQUIRE_MESSAGE(reordered, reordered.error().message());
    check_identical({p}, *reordered);
}

TEST_CASE_FIXTURE(snapshot_fixture,
                  "snapshot: broken binary input is rejected with its byte offset, the controller unchanged") {
    play_something();
    const auto before = controller.get_all_animation_parameters();
    params p = params(walk);
    const std::string good = *anim::write_snapshot_binary(std::vector<params>{p});
    REQUIRE(good.size() == 82);
    // Offsets in `good`: header 0-13, name 14-21, instance_index 22, layer 30, flags 34,
    // blend 35, start bone 36, sync group 40, time 44, time_min 52, max 56, speed 60, weight 64, ...
    std::string data = good, expected;
    const auto put32 = [&](std::size_t at, std::uint32_t v) {
        for (int i = 0; i < 4; ++i) data[at + static_cast<std::size_t>(i)] = static_cast<char>(v >> (8 * i));
    };
    SUBCASE("bad magic") {
        data[3] = 'X';
        const auto direct = anim::read_snapshot_binary(data, lib);
        REQUIRE_FALSE(direct);
        CHECK(direct.error().message() == "binary snapshot: byte 0: bad magic: not an anim binary snapshot");
        expected =
            "snapshot: byte 0: unknown format: a snapshot starts with \"ANIMSNAP\" (binary) or \"anim-snapshot\" "
            "(text)";
    }
    SUBCASE("unsupported version") {
        data[8] = 5;
        expected = "binary snapshot: byte 8: version 5 is not supported (this reader reads versions 1 to 4)";
    }
    SUBCASE("instance count larger than the data") {
        put32(10, 2);
        expected = "binary snapshot: byte 10: instance count 2 needs at least 116 bytes, 68 left";  // 82 - 14
    }
    SUBCASE("name length past the end") {
        put32(14, 1000);
        expected = "binary snapshot: byte 14: truncated: animation name of 1000 bytes, 64 left";  // 82 - 18
    }
    SUBCASE("unknown animation") {
        data[19] = 'x';  // "walk" -> "wxlk"
        expected = "binary snapshot: byte 14: instance 0: unknown animation 'wxlk'";
    }
    SUBCASE("unknown flag bits") {
        data[34] = 32 | 2 | 4;  // bits 3 and 4 are ping-pong's (version 3)
        expected = "binary snapshot: byte 34: instance 0: unknown flag bits 38";
    }
    SUBCASE("bad blend mode") {
        data[35] = 2;
        expected = "binary snapshot: byte 14: instance 0: blend mode 2 is not 0 (lerp) or 1 (additive)";
    }
    SUBCASE("non-finite weight") {
        put32(64, 0x7FC00000u);
        expected = "binary snapshot: byte 14: instance 0: weight is not finite";
    }
    SUBCASE("time_min above time_max") {
        put32(52, 0x3F800000u);  // time_min 1
        put32(56, 0x3F000000u);  // time_max 0.5
        expected = "binary snapshot: byte 14: instance 0: time_min is greater than time_max";
    }
    SUBCASE("time outside its range") {
        data[51] = 0x40;  // time 2.0 in [0, 1]
        expected = "binary snapshot: byte 14: instance 0: time lies outside [time_min, time_max]";
    }
    SUBCASE("negative delay") {
        put32(72, 0xBF800000u);
        expected = "binary snapshot: byte 14: instance 0: target_weight_delay is negative";
    }
    SUBCASE("trailing garbage") {
        data += "xy";
        expected = "binary snapshot: byte 82: 2 bytes of trailing garbage after the last instance";
    }
    SUBCASE("a repeated instance") {
        put32(10, 2);
        data.pop_back();  // the controller state flag moves behind the second record
        data += good.substr(14);
        expected = "binary snapshot: byte 81: instance 1: animation 'walk' instance_index 0 appears twice";
    }
    std::string seen;
    controller.set_error_callback([&](const anim::status& e) { seen = e.message(); });
    const anim::status s = anim::load_snapshot(controller, data, lib);
    CHECK_FALSE(s);
    CHECK(s.message() == expected);
    // Decode errors go where the controller's own errors go.
    CHECK(seen == expected);
    CHECK(controller.last_error().message() == expected);
    check_identical(before, controller.get_all_animation_parameters());
}

TEST_CASE_FIXTURE(snapshot_fixture, "snapshot: every truncation of a binary snapshot is rejected") {
    play_something();
    const auto before = controller.get_all_animation_parameters();
    const std::string good = *anim::save_snapshot(controller, anim::snapshot_format::binary);
    for (std::size_t size = 0; size < good.size(); ++size) {
        CAPTURE(size);
        const anim::status s = anim::load_snapshot(controller, std::string_view(good).substr(0, size), lib);
        REQUIRE_FALSE(s);
        // Shorter than the magic: no form is recognised, which is also reported at byte 0.
        CHECK(s.message().rfind(size < 8 ? "snapshot: byte 0: unknown format" : "binary snapshot: byte ", 0) == 0);
    }
    check_identical(before, controller.get_all_animation_parameters());
}

TEST_CASE_FIXTURE(snapshot_fixture,
                  "snapshot: broken text input is rejected with line and column, the controller unchanged") {
    play_something();
    const auto before = controller.get_all_animation_parameters();
    const std::string header = "anim-snapshot 2 instances=1\n";
    const std::string end = "\nend";
    const std::string line =
        "animation=\"walk\" instance_index=0 layer=0 blend_mode=lerp start_bone=\"\" looped=false "
        "remove_on_completion=true remove_on_zero_weight=true time=0 time_min=0 time_max=1 speed=1 weight=1 "
        "target_weight=1 target_weight_delay=0 auto_fade_out_time=0";
    REQUIRE(anim::read_snapshot_text(header + line + end, lib));
    const auto replace = [&](std::string text, const std::string& from, const std::string& to) {
        const auto at = text.find(from);
        REQUIRE(at != std::string::npos);
        return text.replace(at, from.size(), to);
    };
    std::string data, expected;
    SUBCASE("bad magic") {
        data = "anim-snapshots 2 instances=1\n" + line + end;
        expected = "text snapshot: line 1, column 1: bad magic: not an anim text snapshot";
    }
    SUBCASE("unsupported version") {
        data = "anim-snapshot 7 instances=1\n" + line + end;
        expected = "text snapshot: line 1, column 15: version 7 is not supported (this reader reads versions 1 to 4)";
    }
    SUBCASE("count with garbage") {
        data = "anim-snapshot 2 instances=1x\n" + line + end;
        expected = "text snapshot: line 1, column 27: expected an unsigned integer, found '1x'";
    }
    SUBCASE("count larger than the lines") {
        data = "anim-snapshot 2 instances=2\n" + line + "\n";
        expected = "text snapshot: line 3: truncated: instance 1 of 2 is missing";
    }
    SUBCASE("count larger than the lines, with the end line") {
        data = "anim-snapshot 2 instances=2\n" + line + end;
        expected = "text snapshot: line 3: the snapshot ends after 1 of 2 instances";
    }
    SUBCASE("the end line missing") {
        data = header + line + "\n";
        expected = "text snapshot: line 3: truncated: the line 'end' after the last instance is missing";
    }
    SUBCASE("another line instead of the end line") {
        data = header + line + "\nfin\n";
        expected = "text snapshot: line 3, column 1: expected 'end' after the last instance";
    }
    SUBCASE("absurd count") {
        data = "anim-snapshot 2 instances=18446744073709551615\n" + line + end;
        expected =
            "text snapshot: line 1, column 27: instance count 18446744073709551615 exceeds what the input can hold";
    }
    SUBCASE("unknown key") {
        data = header + line + " colour=1" + end;
        expected = "text snapshot: line 2, column 244: unknown key 'colour'";
    }
    SUBCASE("missing key") {
        data = header + replace(line, " speed=1", "") + end;
        expected = "text snapshot: line 2, column 235: missing key 'speed'";
    }
    SUBCASE("key twice") {
        data = header + line + " layer=2" + end;
        expected = "text snapshot: line 2, column 244: key 'layer' given twice";
    }
    SUBCASE("bad boolean") {
        data = header + replace(line, "looped=false", "looped=0") + end;
        expected = "text snapshot: line 2, column 80: expected true or false, found '0'";
    }
    SUBCASE("bad blend mode") {
        data = header + replace(line, "blend_mode=lerp", "blend_mode=mix") + end;
        expected = "text snapshot: line 2, column 54: blend_mode must be lerp or additive, found 'mix'";
    }
    SUBCASE("not a number") {
        data = header + replace(line, "weight=1 ", "weight=one ") + end;
        expected = "text snapshot: line 2, column 183: expected a number, found 'one'";
    }
    SUBCASE("number out of range") {
        data = header + replace(line, "speed=1", "speed=1e39") + end;
        expected = "text snapshot: line 2, column 174: '1e39' is out of range";
    }
    SUBCASE("non-finite") {
        data = header + replace(line, "speed=1", "speed=inf") + end;
        expected = "text snapshot: line 2: instance 0: speed is not finite";
    }
    SUBCASE("unterminated string") {
        data = header + replace(line, "start_bone=\"\"", "start_bone=\"");
        data = data.substr(0, data.find("start_bone=") + 12);
        expected = "text snapshot: line 2, column 71: unterminated string";
    }
    SUBCASE("unknown escape") {
        data = header + replace(line, "\"walk\"", "\"wa\\qk\"") + end;
        expected = "text snapshot: line 2, column 14: unknown escape '\\q'";
    }
    SUBCASE("unknown animation") {
        data = header + replace(line, "\"walk\"", "\"run\"") + end;
        expected = "text snapshot: line 2: instance 0: unknown animation 'run'";
    }
    SUBCASE("trailing garbage") {
        data = header + line + end + "\n\n";
        expected = "text snapshot: line 4: trailing garbage after the end line";
    }
    SUBCASE("a repeated instance") {
        data = "anim-snapshot 2 instances=2\n" + line + "\n" + line + end;
        expected = "text snapshot: line 3: instance 1: animation 'walk' instance_index 0 appears twice";
    }
    SUBCASE("empty") {
        const auto direct = anim::read_snapshot_text(data, lib);
        REQUIRE_FALSE(direct);
        CHECK(direct.error().message() == "text snapshot: line 1: empty input");
        expected =
            "snapshot: byte 0: unknown format: a snapshot starts with \"ANIMSNAP\" (binary) or \"anim-snapshot\" "
            "(text)";
    }
    std::string seen;
    controller.set_error_callback([&](const anim::status& e) { seen = e.message(); });
    const anim::status s = anim::load_snapshot(controller, data, lib);
    CHECK_FALSE(s);
    CHECK(s.message() == expected);
    // Decode errors go where the controller's own errors go.
    CHECK(seen == expected);
    CHECK(controller.last_error().message() == expected);
    check_identical(before, controller.get_all_animation_parameters());
}

TEST_CASE_FIXTURE(snapshot_fixture,
                  "snapshot: truncations of a text snapshot are rejected, only the final newline is optional") {
    play_something();
    const std::string good = *anim::save_snapshot(controller, anim::snapshot_format::text);
    REQUIRE(good.back() == '\n');
    for (std::size_t size = 0; size + 1 < good.size(); ++size) {
        CAPTURE(size);
        CHECK_FALSE(anim::read_snapshot_text(std::string_view(good).substr(0, size), lib));
    }
    CHECK(anim::read_snapshot_text(std::string_view(good).substr(0, good.size() - 1), lib));
}

TEST_CASE_FIXTURE(snapshot_fixture, "snapshot: writing refuses parameters a reader would reject") {
    params p(walk);
    p.weight = std::numeric_limits<float>::infinity();
    const auto binary = anim::write_snapshot_binary(std::vector<params>{params(nod), p});
    REQUIRE_FALSE(binary);
    CHECK(binary.error().message() ==
          "write_snapshot_binary: instance 1: animation parameters of 'walk': weight is not finite");
    const auto text = anim::write_snapshot_text(std::vector<params>{params()});
    REQUIRE_FALSE(text);
    CHECK(text.error().message() == "write_snapshot_text: instance 0: animation parameters of '': animation is null");
}

TEST_CASE_FIXTURE(snapshot_fixture, "snapshot: extreme and subnormal values round-trip in both forms") {
    params p(walk);
    p.weight = std::numeric_limits<float>::denorm_min();
    p.target_weight = -std::numeric_limits<float>::max();
    p.speed = std::numeric_limits<float>::min();
    p.target_weight_delay = 3.0e38f;
    // A range must lie within [0, length]: the smallest one above zero, a subnormal.
    p.set_time_range(0.0f, std::numeric_limits<float>::denorm_min());
    p.set_time_precise(std::numeric_limits<double>::denorm_min());
    p.layer = std::numeric_limits<unsigned>::max();
    // The largest instance index a snapshot may carry (docs/controller.md, "Replication");
    // one more is refused by the writer as the readers would refuse it.
    p.instance_index = (std::size_t{1} << 20);
    CHECK_FALSE(anim::write_snapshot_binary(std::vector<params>{p}));
    p.instance_index = (std::size_t{1} << 20) - 1;
    const std::vector<params> state{p};
    const auto text = anim::write_snapshot_text(state);
    const auto binary = anim::write_snapshot_binary(state);
    REQUIRE(text);
    REQUIRE(binary);
    CHECK(text->find(" time=5e-324 ") != std::string::npos);
    CHECK(text->find(" weight=1e-45 ") != std::string::npos);
    const auto from_text = anim::read_snapshot_text(*text, lib);
    const auto from_binary = anim::read_snapshot_binary(*binary, lib);
    REQUIRE_MESSAGE(from_text, from_text.error().message());
    REQUIRE_MESSAGE(from_binary, from_binary.error().message());
    check_identical(state, *from_text);
    check_identical(state, *from_binary);

    // One past the largest layer is out of range.
    std::string big = *text;
    big.replace(big.find("layer=4294967295"), 16, "layer=4294967296");
    const auto rejected = anim::read_snapshot_text(big, lib);
    REQUIRE_FALSE(rejected);
    CHECK(rejected.error().message() ==
          "text snapshot: line 2: instance 0: layer 4294967296 does not fit an unsigned int");
}

TEST_CASE_FIXTURE(snapshot_fixture, "snapshot: a text snapshot cut inside its last number is rejected") {
    // From version 3 the line has the mask, here a mask whose default weight is 0.25.
    REQUIRE(controller.play_new(params(nod).set_auto_fade_out(0.25f).set_mask(anim::bone_mask(0.25f))) != anim::npos);
    std::string good = *anim::save_snapshot(controller, anim::snapshot_format::text);
    // Version 3's sync keys moved to the front of the line (any order reads), so that the
    // line ends with the mask's number.
    const std::string v3_keys = " ping_pong=false ping_pong_reversed=false sync_group=\"\"";
    const auto v3_at = good.find(v3_keys);
    REQUIRE(v3_at != std::string::npos);
    good.erase(v3_at, v3_keys.size());
    good.insert(good.find("\nanimation=") + 1, v3_keys.substr(1) + " ");
    const std::string field = "mask=0.25\n";
    const auto at = good.rfind(field);
    REQUIRE(at != std::string::npos);
    const std::string cut = good.substr(0, at + field.size() - 3);  // "...mask=0."
    REQUIRE(cut.substr(cut.size() - 7) == "mask=0.");
    const auto read = anim::read_snapshot_text(cut, lib);
    REQUIRE_FALSE(read);
    CHECK(read.error().message() ==
          "text snapshot: line 3: truncated: the line 'end' after the last instance is missing");
    // Cut after the whole last line but before the end line: also incomplete.
    CHECK_FALSE(anim::read_snapshot_text(good.substr(0, at + field.size()), lib));
    CHECK(anim::read_snapshot_text(good, lib));
}

TEST_CASE_FIXTURE(snapshot_fixture, "snapshot: version 1 snapshots are still read") {
    // Version 1: the binary layout of version 2 (version 3 without the sync group and the
    // mask block), a text form without the end line.
    const std::string text =
        "anim-snapshot 1 instances=1\n"
        "animation=\"walk\" instance_index=3 layer=1 blend_mode=lerp start_bone=\"\" looped=true "
        "remove_on_completion=true remove_on_zero_weight=true time=0.5 time_min=0 time_max=1 speed=2 weight=1 "
        "target_weight=1 target_weight_delay=0 auto_fade_out_time=0\n";
    const auto from_text = anim::read_snapshot_text(text, lib);
    REQUIRE_MESSAGE(from_text, from_text.error().message());
    REQUIRE(from_text->size() == 1);
    CHECK((*from_text)[0].instance_index == 3);
    CHECK((*from_text)[0].get_time_precise() == 0.5);
    CHECK((*from_text)[0].speed == 2.0f);

    std::string binary = *anim::write_snapshot_binary(*from_text);
    REQUIRE(binary[8] == 4);
    binary[8] = 1;
    REQUIRE(binary.back() == 0);  // version 4's controller state flag (none), which version 1 lacks
    binary.pop_back();
    REQUIRE(binary.back() == 0);  // version 3's mask flag (no mask), likewise
    binary.pop_back();
    // Nor the sync group string: 4 bytes at offset 40 = header 14 + "walk" 8 + instance index
    // 8 + layer 4 + flags and blend 2 + start bone "" 4.
    binary.erase(40, 4);
    const auto from_binary = anim::read_snapshot_binary(binary, lib);
    REQUIRE_MESSAGE(from_binary, from_binary.error().message());
    check_identical(*from_text, *from_binary);
}

TEST_CASE_FIXTURE(snapshot_fixture, "snapshot: writing refuses two different animations of one name") {
    // Both unnamed: a reader resolves '' to one animation and finds (that, 0) twice.
    auto first = std::make_shared<anim::animation>("");
    auto second = std::make_shared<anim::animation>("");
    REQUIRE(first->set_length(1.0f));
    REQUIRE(second->set_length(1.0f));
    REQUIRE(controller.play_new(params(walk)) == 0);
    REQUIRE(controller.play_new(params(first)) == 1);
    REQUIRE(controller.play_new(params(second)) == 2);
    const std::string expected_tail =
        ": instance 2: animation '' is not the animation of that name at instance 1; a snapshot stores "
        "animations by name, so different animations need different names";
    const auto binary = anim::save_snapshot(controller, anim::snapshot_format::binary);
    REQUIRE_FALSE(binary);
    CHECK(binary.error().message() == "write_snapshot_binary" + expected_tail);
    const auto text = anim::save_snapshot(controller, anim::snapshot_format::text);
    REQUIRE_FALSE(text);
    CHECK(text.error().message() == "write_snapshot_text" + expected_tail);

    // Different instances of one animation share its name and do round-trip, unnamed too.
    REQUIRE(controller.remove_animation(2));
    REQUIRE(controller.play_new(params(first)) == 2);
    REQUIRE(controller.get_animation_parameters(2).instance_index == 1);
    library unnamed = lib;
    unnamed.by_name[""] = first;
    for (auto format : {anim::snapshot_format::binary, anim::snapshot_format::text}) {
        const auto saved = anim::save_snapshot(controller, format);
        REQUIRE_MESSAGE(saved, saved.error().message());
        anim::scene other_scene;
        anim::animation_controller other(other_scene, other_scene.root().create_child("Actor"));
        REQUIRE(anim::load_snapshot(other, *saved, unnamed));
        check_identical(controller.get_all_animation_parameters(), other.get_all_animation_parameters());
    }

    // Two animations named "walk": the later instance is named.
    auto impostor = line_animation("walk", 1.0f, {0, 0, 5});
    REQUIRE(controller.play_new(params(impostor)) == 3);
    const auto clash = anim::save_snapshot(controller, anim::snapshot_format::text);
    REQUIRE_FALSE(clash);
    CHECK(clash.error().message().rfind("write_snapshot_text: instance 3: animation 'walk' is not the animation of "
                                        "that name at instance 0",
                                        0) == 0);
}

TEST_CASE_FIXTURE(snapshot_fixture, "snapshot: 256 records at the largest instance index load in bounded memory") {
    // 16 animations x 16 records (about 16 KB) at instance indices near 1,048,575: the
    // controller's free indices are runs, so this costs kilobytes, not gigabytes.
    std::vector<std::shared_ptr<anim::animation>> clips;
    for (int i = 0; i < 16; ++i) {
        clips.push_back(line_animation("clip" + std::to_string(i), 1.0f, {1, 0, 0}));
        lib.add(clips.back());
    }
    std::vector<params> state;
    for (const auto& clip : clips)
        for (std::size_t k = 0; k < 16; ++k) {
            params p = params(clip).set_looped();
            p.instance_index = anim::detail::max_replicated_instance_index - 2 * k;
            state.push_back(p);
        }
    const auto saved = anim::write_snapshot_binary(state);
    REQUIRE(saved);
    CHECK(saved->size() < 20 * 1024);
    anim_test::allocated_bytes() = 0;
    anim_test::counting_allocations() = true;
    const anim::status loaded = anim::load_snapshot(controller, *saved, lib);
    anim_test::counting_allocations() = false;
    REQUIRE(loaded);
    // Decoding and merging 256 records: a few hundred bytes each (names, parameters, lists).
    CHECK(anim_test::allocated_bytes() < 1024 * 1024);
    // Below them every index is free: the next instance of clip0 gets 0.
    const std::size_t i = controller.add_animation(params(clips[0]));
    REQUIRE(i == 256);
    CHECK(controller.get_animation_parameters(i).instance_index == 0);
    check_identical(state, [&] {
        auto all = controller.get_all_animation_parameters();
        all.pop_back();
        return all;
    }());
}
