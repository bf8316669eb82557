// anim/io/ani.hpp: the Urho3D / rbfx binary animation format, read from bytes assembled
// here by hand (independently of the writer), written and read back, and broken on purpose.
#include <anim/io/ani.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

namespace {

// Little-endian file image built field by field, the way the format describes it.
struct image {
    std::vector<std::byte> b;
    image& raw(const char* s) {
        for (; *s; ++s) b.push_back(static_cast<std::byte>(*s));
        return *this;
    }
    image& str(const std::string& s) {
        for (char c : s) b.push_back(static_cast<std::byte>(c));
        b.push_back(std::byte{0});
        return *this;
    }
    image& u8(unsigned v) {
        b.push_back(static_cast<std::byte>(v));
        return *this;
    }
    image& u32(std::uint32_t v) {
        for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::byte>((v >> (8 * i)) & 0xffu));
        return *this;
    }
    image& f(float v) {
        std::uint32_t u;
        std::memcpy(&u, &v, 4);
        return u32(u);
    }
};

// "UANI", one track "Hips" with position + rotation, two keys.
image legacy_file() {
    image i;
    i.raw("UANI").str("Walk").f(2.0f).u32(1);
    i.str("Hips").u8(3).u32(2);
    i.f(0.0f).f(1).f(2).f(3).f(1).f(0).f(0).f(0);  // time, pos xyz, rot wxyz
    i.f(2.0f).f(3).f(2).f(1).f(0).f(0).f(1).f(0);  // 180 degrees about y
    return i;
}

anim::result<std::shared_ptr<anim::animation>> read(const image& i) { return anim::io::read_ani(i.b, "test.ani"); }

}  // namespace

TEST_CASE("ani: a legacy UANI file gives its name, length, channel mask and keys (rotation stored w, x, y, z)") {
    auto r = read(legacy_file());
    REQUIRE_MESSAGE(r.ok(), r.error().message());
    const anim::animation& a = **r;
    CHECK(a.name() == "Walk");
    CHECK(a.length() == 2.0f);
    REQUIRE(a.transform_tracks().size() == 1);
    const anim::transform_track* t = a.find_transform_track("Hips");
    REQUIRE(t);
    CHECK(t->channels() == (anim::channel::position | anim::channel::rotation));
    REQUIRE(t->position_times().size() == 2);
    REQUIRE(t->rotation_times().size() == 2);
    CHECK(t->scale_times().empty());
    CHECK(t->rotation_times()[1] == 2.0f);
    CHECK(t->positions()[0] == glm::vec3(1, 2, 3));
    CHECK(t->positions()[1] == glm::vec3(3, 2, 1));
    CHECK(t->rotations()[1] == glm::quat(0, 0, 1, 0));
    CHECK(t->weight(anim::channel::rotation) == 1.0f);
    anim::transform_hint hint;
    // Halfway: position lerp (2, 2, 2); rotation 90 degrees about y.
    const anim::transform mid = t->sample(1.0f, 2.0f, false, hint);
    CHECK(mid.position.x == doctest::Approx(2.0f));
    CHECK(mid.rotation.w == doctest::Approx(std::sqrt(0.5f)));
    CHECK(mid.rotation.y == doctest::Approx(std::sqrt(0.5f)));
}

TEST_CASE("ani: UAN2 version 3 carries track weights and variant tracks with interpolation and tension") {
    image i;
    i.raw("UAN2").u32(3).str("Door").f(1.0f).u32(1);
    i.str("Panel").u8(4).f(0.5f).u32(1).f(0.25f).f(2).f(2).f(2);  // scale only, weight 0.5
    i.u32(2);
    i.str("@Light/Brightness").u8(3).u8(1).f(0.5f).f(0.75f).u32(2).f(0.0f).f(0.0f).f(1.0f).f(4.0f);
    i.str("@/Variables/Label").u8(9).u8(0).f(0.5f).f(1.0f).u32(2).f(0.0f).str("shut").f(0.5f).str("open");
    auto r = read(i);
    REQUIRE_MESSAGE(r.ok(), r.error().message());
    const anim::animation& a = **r;
    const auto* panel = a.find_transform_track("Panel");
    REQUIRE(panel);
    CHECK(panel->channels() == anim::channel::scale);
    CHECK(panel->weight(anim::channel::position) == 0.5f);
    CHECK(panel->weight(anim::channel::scale) == 0.5f);
    CHECK(panel->scales()[0] == glm::vec3(2));
    CHECK(panel->position_times().empty());
    const auto* light = a.find_variant_track("@Light/Brightness");
    REQUIRE(light);
    CHECK(light->holds<float>());
    CHECK(light->mode() == anim::interpolation::linear);
    CHECK(light->tension() == 0.5f);
    CHECK(light->weight() == 0.75f);
    anim::frame_hint hint;
    CHECK(light->sample_as<float>(0.5f, 1.0f, false, hint) == doctest::Approx(2.0f));
    const auto* label = a.find_variant_track("@/Variables/Label");
    REQUIRE(label);
    CHECK(label->holds<std::string>());
    CHECK(label->mode() == anim::interpolation::step);
    CHECK(std::get<std::string>(label->value(1)) == "open");
}

TEST_CASE("ani: write then read gives the same animation (every value type, weights, triggers)") {
    anim::animation a("Everything");
    REQUIRE(a.set_length(3.0f));
    auto& hips = a.add_transform_track("Hips", anim::channel::all);
    REQUIRE(hips.add_key({0.0f, {1, 2, 3}, glm::quat(0.5f, 0.5f, 0.5f, 0.5f), {1, 1, 1}}));
    REQUIRE(hips.add_key({3.0f, {4, 5, 6}, glm::quat(1, 0, 0, 0), {2, 2, 2}}));
    REQUIRE(hips.set_weight(anim::channel::rotation, 0.25f));  // non-uniform: extension block
    auto& arm = a.add_transform_track("Arm", anim::channel::rotation);
    REQUIRE(arm.add_key({1.0f, {}, glm::quat(0, 1, 0, 0), {}}));
    REQUIRE(arm.set_weight(anim::channel::all, 0.5f));  // uniform: the track weight
    auto f = a.add_variant_track<float>("@/Variables/F", anim::interpolation::tension_spline);
    REQUIRE(f);
    REQUIRE((*f)->set_tension(0.3f));
    REQUIRE((*f)->set_weight(0.6f));
    REQUIRE(f->add_key(0.0f, 1.5f));
    REQUIRE(f->add_key(2.0f, -1.5f));
    REQUIRE(a.add_variant_track<int>("@/Variables/I", anim::interpolation::step)->add_key(1.0f, -7));
    REQUIRE(a.add_variant_track<bool>("@/Variables/B")->add_key(1.0f, true));
    REQUIRE(a.add_variant_track<double>("@/Variables/D")->add_key(1.0f, 0.125));
    REQUIRE(a.add_variant_track<std::int64_t>("@/Variables/L")->add_key(1.0f, std::int64_t{1} << 40));
    REQUIRE(a.add_variant_track<glm::vec2>("@/Variables/V2")->add_key(1.0f, glm::vec2(1, 2)));
    REQUIRE(a.add_variant_track<glm::vec3>("@/Variables/V3")->add_key(1.0f, glm::vec3(1, 2, 3)));
    REQUIRE(a.add_variant_track<glm::vec4>("@/Variables/V4")->add_key(1.0f, glm::vec4(1, 2, 3, 4)));
    REQUIRE(a.add_variant_track<glm::ivec2>("@/Variables/IV2")->add_key(1.0f, glm::ivec2(-1, 2)));
    REQUIRE(a.add_variant_track<glm::ivec3>("@/Variables/IV3")->add_key(1.0f, glm::ivec3(-1, 2, -3)));
    REQUIRE(a.add_variant_track<glm::quat>("@/Variables/Q")->add_key(1.0f, glm::quat(0, 0, 0, 1)));
    REQUIRE(a.add_variant_track<anim::colour>("@/Variables/C")->add_key(1.0f, anim::colour{0.1f, 0.2f, 0.3f, 0.4f}));
    REQUIRE(a.add_variant_track<std::string>("@/Variables/S")->add_key(1.0f, std::string("hello")));
    REQUIRE(a.add_trigger(1.5f, anim::animation::value_type(std::string("footstep"))));
    REQUIRE(a.add_trigger(2.5f, anim::animation::value_type(7)));

    auto bytes = anim::io::write_ani(a);
    REQUIRE_MESSAGE(bytes.ok(), bytes.error().message());
    auto r = anim::io::read_ani(*bytes, "roundtrip.ani");
    REQUIRE_MESSAGE(r.ok(), r.error().message());
    const anim::animation& b = **r;
    CHECK(b.name() == a.name());
    CHECK(b.length() == a.length());
    REQUIRE(b.transform_tracks().size() == a.transform_tracks().size());
    for (const auto& ta : a.transform_tracks()) {
        const auto* tb = b.find_transform_track(ta.name());
        REQUIRE(tb);
        CHECK(tb->channels() == ta.channels());
        for (auto c : {anim::channel::position, anim::channel::rotation, anim::channel::scale})
            CHECK(tb->weight(c) == ta.weight(c));
        CHECK(std::ranges::equal(tb->position_times(), ta.position_times()));
        CHECK(std::ranges::equal(tb->rotation_times(), ta.rotation_times()));
        CHECK(std::ranges::equal(tb->scale_times(), ta.scale_times()));
        CHECK(std::ranges::equal(tb->positions(), ta.positions()));
        CHECK(std::ranges::equal(tb->rotations(), ta.rotations()));
        CHECK(std::ranges::equal(tb->scales(), ta.scales()));
    }
    REQUIRE(b.variant_tracks().size() == a.variant_tracks().size());
    for (const auto& va : a.variant_tracks()) {
        const auto* vb = b.find_variant_track(va.name());
        REQUIRE_MESSAGE(vb, va.name());
        CHECK(vb->type_index() == va.type_index());
        CHECK(vb->mode() == va.mode());
        CHECK(vb->tension() == va.tension());
        CHECK(vb->weight() == va.weight());
        REQUIRE(vb->size() == va.size());
        for (std::size_t k = 0; k < va.size(); ++k) {
            CHECK(vb->times()[k] == va.times()[k]);
            CHECK_MESSAGE(vb->value(k) == va.value(k), va.name());
        }
    }
    REQUIRE(b.triggers().size() == 2);
    CHECK(b.triggers()[0].time == 1.5f);
    CHECK(std::get<std::string>(b.triggers()[0].payload) == "footstep");
    CHECK(std::get<int>(b.triggers()[1].payload) == 7);

    // Writing what was read gives the same bytes.
    auto again = anim::io::write_ani(b);
    REQUIRE(again.ok());
    CHECK(*again == *bytes);
}

TEST_CASE("ani: cubic variant tracks are written with their tangents and read back exactly") {
    anim::animation a("Glow");
    REQUIRE(a.set_length(2.0f));
    auto light = a.add_variant_track<float>("@Light/Brightness", anim::interpolation::cubic);
    REQUIRE(light);
    REQUIRE(light->add_key(0.0f, 1.0f, 0.0f, 2.0f));
    REQUIRE(light->add_key(2.0f, 3.0f, 4.0f, 5.0f));
    // A cubic track whose keys came without tangents: its tangents are zero.
    auto offset = a.add_variant_track<glm::vec3>("@/Variables/Offset", anim::interpolation::cubic);
    REQUIRE(offset);
    REQUIRE(offset->add_key(0.0f, glm::vec3(1, 2, 3)));
    CHECK_FALSE(offset->track().has_tangents());
    CHECK(std::get<glm::vec3>(offset->track().in_tangent(0)) == glm::vec3(0));

    // The layout: per key time + value, then per key the in- and out-tangent.
    image expected;
    expected.raw("UAN2").u32(3).str("Glow").f(2.0f).u32(0).u32(2);
    expected.str("@Light/Brightness").u8(3).u8(3).f(0.5f).f(1.0f).u32(2);
    expected.f(0.0f).f(1.0f).f(2.0f).f(3.0f);  // keys
    expected.f(0.0f).f(2.0f).f(4.0f).f(5.0f);  // tangents: in 0, out 2; in 4, out 5
    expected.str("@/Variables/Offset").u8(5).u8(3).f(0.5f).f(1.0f).u32(1);
    expected.f(0.0f).f(1).f(2).f(3);
    expected.f(0).f(0).f(0).f(0).f(0).f(0);
    auto bytes = anim::io::write_ani(a);
    REQUIRE_MESSAGE(bytes.ok(), bytes.error().message());
    CHECK(*bytes == expected.b);

    auto back = anim::io::read_ani(*bytes, "glow.ani");
    REQUIRE_MESSAGE(back.ok(), back.error().message());
    const auto* t = (*back)->find_variant_track("@Light/Brightness");
    REQUIRE(t);
    CHECK(t->mode() == anim::interpolation::cubic);
    REQUIRE(t->has_tangents());
    CHECK(std::get<float>(t->in_tangent(0)) == 0.0f);
    CHECK(std::get<float>(t->out_tangent(0)) == 2.0f);
    CHECK(std::get<float>(t->in_tangent(1)) == 4.0f);
    CHECK(std::get<float>(t->out_tangent(1)) == 5.0f);
    // Hermite at the middle of [0, 2] (interval h = 2, s = 1/2): basis 1/2, 1/8, 1/2, -1/8:
    // 1/2 * 1 + 1/8 * 2 * 2 + 1/2 * 3 - 1/8 * 2 * 4 = 1.5.
    anim::frame_hint hint;
    CHECK(t->sample_as<float>(1.0f, 2.0f, false, hint) == doctest::Approx(1.5f));
    const auto* o = (*back)->find_variant_track("@/Variables/Offset");
    REQUIRE(o);
    CHECK(o->mode() == anim::interpolation::cubic);
    CHECK(std::get<glm::vec3>(o->value(0)) == glm::vec3(1, 2, 3));
    CHECK(std::get<glm::vec3>(o->out_tangent(0)) == glm::vec3(0));
}

TEST_CASE("ani: the legacy layout round-trips transform tracks and refuses what it cannot hold") {
    auto first = read(legacy_file());
    REQUIRE(first.ok());
    auto bytes = anim::io::write_ani(**first, anim::io::ani_version::urho3d);
    REQUIRE(bytes.ok());
    CHECK(*bytes == legacy_file().b);  // byte for byte what the hand-made file holds

    anim::animation a("V");
    REQUIRE(a.add_variant_track<float>("@/Variables/F")->add_key(0.0f, 1.0f));
    auto refused = anim::io::write_ani(a, anim::io::ani_version::urho3d);
    REQUIRE_FALSE(refused.ok());
    CHECK(refused.error().message().find("'@/Variables/F'") != std::string::npos);

    anim::animation s("S");
    auto& t = s.add_transform_track("T");
    REQUIRE(t.add_key({}));
    t.set_interpolation(anim::interpolation::step);
    auto step = anim::io::write_ani(s);
    REQUIRE_FALSE(step.ok());
    CHECK(step.error().message().find("transform track 'T' uses step interpolation") != std::string::npos);
}

TEST_CASE("ani: broken files are clear errors naming the file and the problem") {
    auto message_of = [](const image& i) {
        auto r = read(i);
        REQUIRE_FALSE(r.ok());
        CHECK(r.error().code() == anim::errc::parse_error);
        CHECK(r.error().message().rfind("test.ani: ", 0) == 0);
        return r.error().message();
    };
    SUBCASE("wrong file id") {
        CHECK(message_of(image{}.raw("RIFF").u32(0)).find("not an animation file") != std::string::npos);
    }
    SUBCASE("unknown version") {
        const auto m = message_of(image{}.raw("UAN2").u32(9).str("x").f(1).u32(0).u32(0));
        CHECK(m.find("unknown version 9") != std::string::npos);
    }
    SUBCASE("a track count far beyond the file") {
        const auto m = message_of(image{}.raw("UANI").str("x").f(1).u32(0x7fffffffu));
        CHECK(m.find("bad count: transform track count is 2147483647") != std::string::npos);
    }
    SUBCASE("a key count beyond the file") {
        const auto m = message_of(image{}.raw("UANI").str("x").f(1).u32(1).str("Hips").u8(1).u32(1000).f(0));
        CHECK(m.find("transform track #0 'Hips' key count is 1000") != std::string::npos);
    }
    SUBCASE("a channel mask with unknown bits") {
        const auto m = message_of(image{}.raw("UANI").str("x").f(1).u32(1).str("Hips").u8(9).u32(0));
        CHECK(m.find("channel mask 9") != std::string::npos);
    }
    SUBCASE("a NaN key time") {
        const auto m =
            message_of(image{}.raw("UANI").str("x").f(1).u32(1).str("Hips").u8(1).u32(1).f(NAN).f(0).f(0).f(0));
        CHECK(m.find("key #0 time is not finite") != std::string::npos);
    }
    SUBCASE("a zero rotation") {
        const auto m =
            message_of(image{}.raw("UANI").str("x").f(1).u32(1).str("Hips").u8(2).u32(1).f(0).f(0).f(0).f(0).f(0));
        CHECK(m.find("zero rotation") != std::string::npos);
        CHECK(m.find("'Hips'") != std::string::npos);
    }
    SUBCASE("a variant type anim does not have") {
        const auto m =
            message_of(image{}.raw("UAN2").u32(2).str("x").f(1).u32(0).u32(1).str("@/M").u8(21).u8(1).f(0.5f).u32(0));
        CHECK(m.find("value type 21 (Matrix4)") != std::string::npos);
    }
    SUBCASE("junk after the last track") {
        CHECK(message_of(legacy_file().raw("JUNK!")).find("unexpected 5 bytes") != std::string::npos);
    }
}

TEST_CASE("ani: every truncation of a valid file is an error, never a crash or a partial animation") {
    anim::animation a("Cut");
    REQUIRE(a.set_length(1.0f));
    auto& t = a.add_transform_track("Hips");
    REQUIRE(t.add_key({0.0f, {1, 2, 3}, glm::quat(1, 0, 0, 0), {1, 1, 1}}));
    REQUIRE(t.set_weight(anim::channel::scale, 0.5f));
    REQUIRE(a.add_variant_track<std::string>("@/Variables/S", anim::interpolation::step)
                ->add_key(0.5f, std::string("abc")));
    REQUIRE(a.add_trigger(0.5f, anim::animation::value_type(1.0f)));
    auto bytes = anim::io::write_ani(a);
    REQUIRE(bytes.ok());
    // Cut exactly before the extension block the rest is a complete rbfx file.
    const std::string text(reinterpret_cast<const char*>(bytes->data()), bytes->size());
    const std::size_t extension_at = text.find("AEXT");
    REQUIRE(extension_at != std::string::npos);
    auto core = anim::io::read_ani(std::span(bytes->data(), extension_at), "cut.ani");
    REQUIRE(core.ok());
    CHECK((*core)->triggers().empty());
    CHECK((*core)->find_transform_track("Hips")->weight(anim::channel::scale) == 1.0f);
    for (std::size_t n = 0; n < bytes->size(); ++n) {
        if (n == extension_at) continue;
        auto r = anim::io::read_ani(std::span(bytes->data(), n), "cut.ani");
        CHECK_MESSAGE(!r.ok(), "prefix of " << n << " bytes");
        if (!r.ok()) CHECK(r.error().message().rfind("cut.ani: offset ", 0) == 0);
    }
    CHECK(anim::io::read_ani(*bytes, "cut.ani").ok());
}

TEST_CASE("ani: load_ani and save_ani go through a file; a missing file names the path") {
    auto missing = anim::io::load_ani("no/such/dir/x.ani");
    REQUIRE_FALSE(missing.ok());
    CHECK(missing.error().message() == "no/such/dir/x.ani: cannot open the file");
    auto a = read(legacy_file());
    REQUIRE(a.ok());
    const std::string path = "io_ani_test_roundtrip.ani";
    REQUIRE(anim::io::save_ani(**a, path));
    auto b = anim::io::load_ani(path);
    REQUIRE_MESSAGE(b.ok(), b.error().message());
    CHECK((*b)->find_transform_track("Hips")->positions()[1] == glm::vec3(3, 2, 1));
    std::remove(path.c_str());
}
