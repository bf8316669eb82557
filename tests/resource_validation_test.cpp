// Every error the resource layer reports: the code, a message naming the track (or
// animation) and key, and that the rejected call changed nothing. Also status / result<T>.

#include <anim/resource/animation.hpp>

#include <doctest/doctest.h>

#include <limits>
#include <string>
#include <vector>

namespace {

using anim::errc;
using anim::interpolation;

const float nan_f = std::numeric_limits<float>::quiet_NaN();
const float inf_f = std::numeric_limits<float>::infinity();
const glm::quat identity(1.0f, 0.0f, 0.0f, 0.0f);

bool mentions(const anim::status& s, const std::string& text) { return s.message().find(text) != std::string::npos; }

/// Everything observable about a transform track's keys, to check "unchanged".
struct transform_snapshot {
    std::vector<float> position_times, rotation_times, scale_times;
    std::vector<glm::vec3> positions, scales, position_tangents, scale_tangents;
    std::vector<glm::quat> rotations, rotation_tangents;
    explicit transform_snapshot(const anim::transform_track& t)
        : position_times(t.position_times().begin(), t.position_times().end()),
          rotation_times(t.rotation_times().begin(), t.rotation_times().end()),
          scale_times(t.scale_times().begin(), t.scale_times().end()),
          positions(t.positions().begin(), t.positions().end()),
          scales(t.scales().begin(), t.scales().end()),
          position_tangents(both(t.position_keys())),
          scale_tangents(both(t.scale_keys())),
          rotations(t.rotations().begin(), t.rotations().end()),
          rotation_tangents(both(t.rotation_keys())) {}
    template <class T>
    static std::vector<T> both(const anim::channel_keys<T>& k) {
        std::vector<T> v(k.in_tangents.begin(), k.in_tangents.end());
        v.insert(v.end(), k.out_tangents.begin(), k.out_tangents.end());
        return v;
    }
    bool operator==(const transform_snapshot&) const = default;
};

template <class T>
std::vector<T> values_of(const anim::animation::variant_track& t) {
    const auto v = t.values<T>();
    return {v.begin(), v.end()};
}
std::vector<float> times_of(const anim::animation::variant_track& t) { return {t.times().begin(), t.times().end()}; }

}  // namespace

TEST_CASE("status and result<T>") {
    const anim::status ok;
    CHECK(ok.ok());
    CHECK(static_cast<bool>(ok));
    CHECK(ok.code() == errc::ok);
    CHECK(ok.message().empty());
    CHECK(anim::status::success().ok());
    ok.ignore();

    const anim::status bad(errc::non_finite, "track 'x': key #3 has a non-finite time");
    CHECK_FALSE(bad.ok());
    CHECK_FALSE(static_cast<bool>(bad));
    CHECK(bad.code() == errc::non_finite);
    CHECK(bad.message() == "track 'x': key #3 has a non-finite time");
    CHECK_NOTHROW(ok.throw_if_error());
    CHECK_THROWS_AS(bad.throw_if_error(), anim::error);
    try {
        bad.throw_if_error();
    } catch (const anim::error& e) {
        CHECK(e.code() == errc::non_finite);
        CHECK(std::string(e.what()) == bad.message());
    }

    anim::result<int> value(42);
    CHECK(value.ok());
    CHECK(static_cast<bool>(value));
    CHECK(value.value() == 42);
    CHECK(*value == 42);
    *value = 7;
    CHECK(value.value() == 7);
    CHECK(value.error().ok());

    anim::result<std::string> text(std::string("abc"));
    CHECK(text->size() == 3);

    const anim::result<int> failed(anim::status(errc::out_of_range, "index 9 is past the end"));
    CHECK_FALSE(failed.ok());
    CHECK_FALSE(static_cast<bool>(failed));
    CHECK(failed.error().code() == errc::out_of_range);
    CHECK(failed.error().message() == "index 9 is past the end");
    CHECK_THROWS_AS((void)failed.value(), anim::error);
    try {
        (void)*failed;
    } catch (const anim::error& e) {
        CHECK(e.code() == errc::out_of_range);
    }

    CHECK(std::string(anim::to_string(errc::ok)) == "ok");
    CHECK(std::string(anim::to_string(errc::non_finite)) == "non-finite value");
    CHECK(std::string(anim::to_string(errc::type_mismatch)) == "type mismatch");
    CHECK(std::string(anim::to_string(errc::duplicate_name)) == "duplicate name");
    CHECK(std::string(anim::to_string(errc::empty_track)) == "empty track");
    CHECK(std::string(anim::to_string(errc::out_of_range)) == "out of range");
    CHECK(std::string(anim::to_string(errc::invalid_argument)) == "invalid argument");
    CHECK(std::string(anim::to_string(interpolation::tension_spline)) == "tension_spline");
}

TEST_CASE("transform track: non-finite key data is rejected and the track is unchanged") {
    anim::transform_track tr("hips");
    REQUIRE(tr.add_key({0.0f, {1, 2, 3}, identity, {1, 1, 1}}).ok());
    const transform_snapshot before(tr);

    const auto expect_rejected = [&](const anim::status& s, errc code, const std::string& what) {
        CAPTURE(s.message());
        CHECK(s.code() == code);
        CHECK(mentions(s, "transform track 'hips'"));
        CHECK(mentions(s, "key #1"));  // the key being added is the track's second
        CHECK(mentions(s, what));
        CHECK(transform_snapshot(tr) == before);
    };
    for (float bad : {nan_f, inf_f, -inf_f}) {
        CAPTURE(bad);
        expect_rejected(tr.add_key({bad, {}, identity}), errc::non_finite, "non-finite time");
        expect_rejected(tr.add_key({0.5f, {bad, 0, 0}, identity}), errc::non_finite, "non-finite position");
        expect_rejected(tr.add_key({0.5f, {0, 0, bad}, identity}), errc::non_finite, "non-finite position");
        expect_rejected(tr.add_key({0.5f, {}, glm::quat(bad, 0, 0, 0)}), errc::non_finite, "non-finite rotation");
        expect_rejected(tr.add_key({0.5f, {}, glm::quat(1, 0, bad, 0)}), errc::non_finite, "non-finite rotation");
        expect_rejected(tr.add_key({0.5f, {}, identity, {1, bad, 1}}), errc::non_finite, "non-finite scale");
        // Each of the six tangents.
        for (int which = 0; which < 6; ++which) {
            CAPTURE(which);
            anim::transform_tangents t;
            switch (which) {
            case 0: t.in_position.x = bad; break;
            case 1: t.out_position.y = bad; break;
            case 2: t.in_rotation.w = bad; break;
            case 3: t.out_rotation.z = bad; break;
            case 4: t.in_scale.z = bad; break;
            default: t.out_scale.x = bad; break;
            }
            expect_rejected(tr.add_key({0.5f, {}, identity}, t), errc::non_finite, "non-finite tangent");
        }
    }
    // The time appears in the message too.
    CHECK(mentions(tr.add_key({0.5f, {nan_f, 0, 0}, identity}), "time 0.5"));
    // A zero quaternion is no rotation.
    expect_rejected(tr.add_key({0.5f, {}, glm::quat(0, 0, 0, 0)}), errc::invalid_argument, "zero rotation");
    // After all that, a good key still goes in.
    REQUIRE(tr.add_key({0.5f, {}, identity}).ok());
    CHECK(tr.size(anim::channel::all) == 2);
}

TEST_CASE("transform track: tension and weights") {
    anim::transform_track tr("spine");
    for (float bad : {nan_f, inf_f}) {
        const auto s = tr.set_tension(bad);
        CHECK(s.code() == errc::non_finite);
        CHECK(mentions(s, "transform track 'spine'"));
        CHECK(tr.tension() == 0.5f);
    }
    REQUIRE(tr.set_tension(0.0f).ok());  // tension 0: flat tangents, allowed
    for (float bad : {nan_f, inf_f, -1.0f}) {
        const auto s = tr.set_weight(anim::channel::position, bad);
        CHECK(s.code() == errc::invalid_argument);
        CHECK(mentions(s, "transform track 'spine'"));
        CHECK(tr.weight(anim::channel::position) == 1.0f);
    }
}

TEST_CASE("variant track: non-finite time, value or tangent is rejected and the track is unchanged") {
    anim::animation a("a");
    auto f = a.add_variant_track<float>("@Light/Brightness", interpolation::cubic);
    REQUIRE(f.ok());
    REQUIRE(f->add_key(0.0f, 1.0f).ok());
    REQUIRE(f->add_key(1.0f, 2.0f).ok());
    const auto& track = f->track();
    const auto times_before = times_of(track);
    const auto values_before = values_of<float>(track);

    const auto expect_rejected = [&](const anim::status& s, const std::string& what) {
        CAPTURE(s.message());
        CHECK(s.code() == errc::non_finite);
        CHECK(mentions(s, "variant track '@Light/Brightness'"));
        CHECK(mentions(s, "key #2"));
        CHECK(mentions(s, what));
        CHECK(times_of(track) == times_before);
        CHECK(values_of<float>(track) == values_before);
    };
    for (float bad : {nan_f, inf_f, -inf_f}) {
        CAPTURE(bad);
        expect_rejected(f->add_key(bad, 3.0f), "non-finite time");
        expect_rejected(f->add_key(0.5f, bad), "non-finite value");
        expect_rejected(f->add_key(0.5f, 3.0f, bad, 0.0f), "non-finite tangent");
        expect_rejected(f->add_key(0.5f, 3.0f, 0.0f, bad), "non-finite tangent");
        // The run-time typed entry point checks the same.
        expect_rejected(f->track().add_key(0.5f, anim::animation::value_type(bad)), "non-finite value");
        expect_rejected(f->track().add_key(bad, anim::animation::value_type(1.0f)), "non-finite time");
    }
    // The rejected tangents did not create tangent storage: sampling is still zero-tangent cubic:
    // s=0.5 -> 0.5*1 + 0.5*2 = 1.5.
    anim::frame_hint hint;
    CHECK(track.sample_as<float>(0.5f, 1.0f, false, hint) == doctest::Approx(1.5f));

    // Every floating-point type is checked.
    const auto rejects = [&](auto good, auto bad) {
        using T = decltype(good);
        auto t = a.add_variant_track<T>(std::string("t_") + anim::value_type_name<T>());
        REQUIRE(t.ok());
        CHECK(t->add_key(0.0f, bad).code() == errc::non_finite);
        CHECK(t->add_key(0.0f, good, good, bad).code() == errc::non_finite);
        CHECK(t->track().empty());
        CHECK(t->add_key(0.0f, good).ok());
    };
    rejects(1.0, std::numeric_limits<double>::quiet_NaN());
    rejects(glm::vec2(1), glm::vec2(1, nan_f));
    rejects(glm::vec3(1), glm::vec3(1, 1, inf_f));
    rejects(glm::vec4(1), glm::vec4(nan_f, 1, 1, 1));
    rejects(identity, glm::quat(1, 0, 0, nan_f));
    rejects(anim::colour{1, 1, 1, 1}, anim::colour{1, 1, 1, nan_f});

    // Tension and weight.
    CHECK(f->track().set_tension(nan_f).code() == errc::non_finite);
    CHECK(f->track().tension() == 0.5f);
    CHECK(f->track().set_weight(-0.5f).code() == errc::invalid_argument);
    CHECK(f->track().set_weight(nan_f).code() == errc::invalid_argument);
    CHECK(f->track().weight() == 1.0f);
}

TEST_CASE("variant track: run-time type mismatch") {
    anim::animation a("a");
    auto f = a.add_variant_track<float>("speed");
    REQUIRE(f.ok());
    REQUIRE(f->add_key(0.0f, 1.0f).ok());
    auto& track = f->track();

    const auto expect_mismatch = [&](const anim::status& s, const std::string& given) {
        CAPTURE(s.message());
        CHECK(s.code() == errc::type_mismatch);
        CHECK(mentions(s, "variant track 'speed'"));
        CHECK(mentions(s, "key #1"));
        CHECK(mentions(s, "type " + given));
        CHECK(mentions(s, "holds float"));
        CHECK(track.size() == 1);
    };
    expect_mismatch(track.add_key(0.5f, anim::animation::value_type(std::string("fast"))), "string");
    expect_mismatch(track.add_key(0.5f, anim::animation::value_type(2)), "int");
    expect_mismatch(track.add_key(0.5f, 2.0), "double");  // statically double, not float
    expect_mismatch(track.add_key(0.5f, "fast"), "string");
    expect_mismatch(track.add_key(0.5f, glm::vec3(1), glm::vec3(0), glm::vec3(0)), "vec3");
    expect_mismatch(track.add_key(0.5f, anim::animation::value_type(glm::ivec2(1))), "ivec2");
    // The right type through the run-time entry point works.
    CHECK(track.add_key(0.5f, anim::animation::value_type(2.0f)).ok());
    CHECK(track.size() == 2);

    auto s = a.add_variant_track<std::string>("label");
    REQUIRE(s.ok());
    const auto st = s->track().add_key(0.0f, anim::animation::value_type(true));
    CHECK(st.code() == errc::type_mismatch);
    CHECK(mentions(st, "holds string"));
    CHECK(s->track().empty());
}

TEST_CASE("animation length must be finite and non-negative") {
    anim::animation a("walk");
    REQUIRE(a.set_length(2.0f).ok());
    for (float bad : {nan_f, inf_f, -inf_f}) {
        const auto s = a.set_length(bad);
        CHECK(s.code() == errc::non_finite);
        CHECK(mentions(s, "animation 'walk'"));
        CHECK(a.length() == 2.0f);
    }
    const auto neg = a.set_length(-0.5f);
    CHECK(neg.code() == errc::invalid_argument);
    CHECK(mentions(neg, "animation 'walk'"));
    CHECK(mentions(neg, "negative"));
    CHECK(a.length() == 2.0f);
    CHECK(a.set_length(0.0f).ok());
    CHECK(a.length() == 0.0f);
}

TEST_CASE("variant track names: another type is a duplicate, a bad type index is out of range") {
    anim::animation a("a");
    auto f = a.add_variant_track<float>("@/Variables/Speed");
    REQUIRE(f.ok());
    REQUIRE(f->add_key(0.0f, 1.0f).ok());

    auto as_int = a.add_variant_track<int>("@/Variables/Speed");
    REQUIRE_FALSE(as_int.ok());
    CHECK(as_int.error().code() == errc::duplicate_name);
    CHECK(mentions(as_int.error(), "variant track '@/Variables/Speed'"));
    CHECK(mentions(as_int.error(), "type float"));
    CHECK(mentions(as_int.error(), "requested int"));
    CHECK_THROWS_AS((void)as_int.value(), anim::error);

    auto as_string = a.add_variant_track("@/Variables/Speed", anim::animation::value_types::index_of<std::string>);
    CHECK(as_string.error().code() == errc::duplicate_name);
    CHECK(mentions(as_string.error(), "requested string"));

    auto bad_index = a.add_variant_track("other", anim::animation::value_types::size);
    CHECK(bad_index.error().code() == errc::out_of_range);
    CHECK(mentions(bad_index.error(), "variant track 'other'"));

    // Nothing was created or changed.
    CHECK(a.variant_tracks().size() == 1);
    CHECK(a.find_variant_track("other") == nullptr);
    CHECK(a.find_variant_track("@/Variables/Speed")->size() == 1);
    CHECK(a.find_variant_track("@/Variables/Speed")->holds<float>());
    // A transform track may share the name.
    CHECK(a.add_transform_track("@/Variables/Speed").name() == "@/Variables/Speed");
}

TEST_CASE("validate(): empty tracks and keys or triggers outside [0, length]") {
    anim::animation a("run");
    REQUIRE(a.set_length(1.0f).ok());
    CHECK(a.validate().ok());  // nothing to complain about

    SUBCASE("empty transform track") {
        (void)a.add_transform_track("hips");
        const auto s = a.validate();
        CHECK(s.code() == errc::empty_track);
        CHECK(mentions(s, "transform track 'hips'"));
        CHECK(mentions(s, "animation 'run'"));
    }
    SUBCASE("empty variant track") {
        REQUIRE(a.add_variant_track<float>("@Light/Brightness").ok());
        const auto s = a.validate();
        CHECK(s.code() == errc::empty_track);
        CHECK(mentions(s, "variant track '@Light/Brightness'"));
    }
    SUBCASE("keys on both ends are inside") {
        auto& t = a.add_transform_track("hips");
        REQUIRE(t.add_key({0.0f, {}, identity}).ok());
        REQUIRE(t.add_key({1.0f, {}, identity}).ok());
        auto f = a.add_variant_track<float>("f");
        REQUIRE(f.ok());
        REQUIRE(f->add_key(1.0f, 0.0f).ok());
        REQUIRE(a.add_trigger(0.0f, 1).ok());
        REQUIRE(a.add_trigger(1.0f, 2).ok());
        CHECK(a.validate().ok());
    }
    SUBCASE("transform key after length") {
        auto& t = a.add_transform_track("hips");
        REQUIRE(t.add_key({0.0f, {}, identity}).ok());
        REQUIRE(t.add_key({1.5f, {}, identity}).ok());
        const auto s = a.validate();
        CHECK(s.code() == errc::out_of_range);
        CHECK(mentions(s, "transform track 'hips'"));
        CHECK(mentions(s, "key #1"));
        CHECK(mentions(s, "1.5"));
    }
    SUBCASE("variant key before 0") {
        auto f = a.add_variant_track<int>("count");
        REQUIRE(f.ok());
        REQUIRE(f->add_key(-0.25f, 1).ok());
        REQUIRE(f->add_key(0.5f, 2).ok());
        const auto s = a.validate();
        CHECK(s.code() == errc::out_of_range);
        CHECK(mentions(s, "variant track 'count'"));
        CHECK(mentions(s, "key #0"));
    }
    SUBCASE("shortening the length moves keys outside") {
        auto& t = a.add_transform_track("hips");
        REQUIRE(t.add_key({0.0f, {}, identity}).ok());
        REQUIRE(t.add_key({0.9f, {}, identity}).ok());
        CHECK(a.validate().ok());
        REQUIRE(a.set_length(0.5f).ok());
        CHECK(a.validate().code() == errc::out_of_range);
    }
    SUBCASE("trigger outside") {
        REQUIRE(a.add_trigger(0.5f, 1).ok());
        REQUIRE(a.add_trigger(2.0f, std::string("late")).ok());
        const auto s = a.validate();
        CHECK(s.code() == errc::out_of_range);
        CHECK(mentions(s, "trigger #1"));
        CHECK(mentions(s, "animation 'run'"));
    }
}

TEST_CASE("trigger with a non-finite time is rejected") {
    anim::animation a("jump");
    REQUIRE(a.set_length(1.0f).ok());
    REQUIRE(a.add_trigger(0.5f, std::string("land")).ok());
    for (float bad : {nan_f, inf_f, -inf_f}) {
        const auto s = a.add_trigger(bad, 1);
        CHECK(s.code() == errc::non_finite);
        CHECK(mentions(s, "animation 'jump'"));
        CHECK(mentions(s, "trigger #1"));
        REQUIRE(a.triggers().size() == 1);
        CHECK(a.triggers()[0].time == 0.5f);
    }
}
