// Finite but huge input is rejected (or, for rotations, normalised safely) where it enters,
// so that sampling and blending never overflow into inf, NaN or a zero quaternion. The
// bounds are documented in docs/resource.md ("Limits"). Every rejection names the track and
// the key (index and time) and changes nothing.

#include <anim/resource/animation.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

namespace {

using anim::channel;
using anim::errc;
using anim::interpolation;

const glm::quat identity(1.0f, 0.0f, 0.0f, 0.0f);
constexpr float huge = 3e38f;

bool mentions(const anim::status& s, const std::string& text) { return s.message().find(text) != std::string::npos; }
bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

}  // namespace

TEST_CASE("limits: position and scale components beyond 1e18 are rejected at entry") {
    anim::transform_track tr("hips");
    REQUIRE(tr.add_key({0.0f, {1, 2, 3}, identity}).ok());
    const auto expect = [&](const anim::status& s, const std::string& text) {
        CAPTURE(s.message());
        CHECK(s.code() == errc::out_of_range);
        CHECK(mentions(s, "transform track 'hips'"));
        CHECK(mentions(s, text));
        CHECK(tr.size(channel::all) == 1);
        CHECK(tr.positions()[0] == glm::vec3(1, 2, 3));
    };
    expect(tr.add_key({0.5f, {huge, 0, 0}, identity}), "key #1 (time 0.500000) has a position component beyond +-1e18");
    expect(tr.add_key({0.5f, {}, identity, {1, -huge, 1}}),
           "key #1 (time 0.500000) has a scale component beyond +-1e18");
    expect(tr.add_position_key(0.5f, {0, 0, -huge}), "position key #1 (time 0.500000) has a position component");
    expect(tr.add_scale_key(0.5f, {2e18f, 1, 1}), "scale key #1 (time 0.500000) has a scale component");
    const std::vector<float> times = {0.0f, 1.0f, 2.0f};
    const std::vector<glm::vec3> values = {{0, 0, 0}, {huge, 0, 0}, {0, 0, 0}};
    expect(tr.set_position_keys(times, values), "position key #1 (time 1.000000) has a position component");
    // Tangents too (they are multiplied by the key interval).
    expect(tr.add_position_key(0.5f, {}, {huge, 0, 0}, {}), "position key #1 (time 0.500000) has a tangent component");
    anim::transform_tangents t;
    t.out_rotation = glm::quat(0, huge, 0, 0);
    expect(tr.add_key({0.5f, {}, identity}, t), "key #1 (time 0.500000) has a tangent component beyond +-1e18");

    // At the bound: accepted, and interpolation between -1e18 and 1e18 stays finite:
    // -1e18 + (1e18 - -1e18) * 0.5 = 0 exactly.
    anim::transform_track edge("edge", channel::position);
    REQUIRE(edge.add_position_key(0.0f, {-1e18f, 0, 0}).ok());
    REQUIRE(edge.add_position_key(1.0f, {1e18f, 0, 0}).ok());
    anim::transform_hint hint;
    CHECK(edge.sample(0.5f, 1.0f, false, hint).position.x == 0.0f);
    // Looped wrap from 1e18 back to -1e18 stays finite too.
    CHECK(finite(edge.sample(1.0f, 2.0f, true, hint).position));
}

TEST_CASE("limits: key times and lengths beyond 1e9 s are rejected") {
    anim::transform_track tr("arm");
    const auto s = tr.add_position_key(-huge, {0, 0, 0});
    CHECK(s.code() == errc::out_of_range);
    CHECK(mentions(s, "transform track 'arm': position key #0 (time -"));
    CHECK(mentions(s, "has a time beyond +-1e9 s"));
    CHECK(tr.empty());
    CHECK(tr.add_key({2e9f, {}, identity}).code() == errc::out_of_range);
    CHECK(tr.set_rotation_keys(std::vector<float>{0.0f, 1e10f}, std::vector<glm::quat>{identity, identity}).code() ==
          errc::out_of_range);
    CHECK(tr.empty());

    anim::animation a("long");
    REQUIRE(a.set_length(2.0f).ok());
    const auto l = a.set_length(huge);
    CHECK(l.code() == errc::out_of_range);
    CHECK(mentions(l, "animation 'long'"));
    CHECK(mentions(l, "beyond 1e9 s"));
    CHECK(a.length() == 2.0f);
    CHECK(a.set_length(1e9f).ok());

    auto f = a.add_variant_track<float>("f");
    REQUIRE(f.ok());
    const auto v = f->add_key(-huge, 1.0f);
    CHECK(v.code() == errc::out_of_range);
    CHECK(mentions(v, "variant track 'f': key #0"));
    CHECK(f->track().empty());
}

TEST_CASE("limits: a cubic track at the bounds samples finite values") {
    // Keys at -1e9 and 1e9 (interval 2e9, exact in float), values 0, tangents 1e18 per
    // second. At t=0 (s=0.5): 0.125 * 2e9 * 1e18 + (-0.125) * 2e9 * 1e18 = 0 exactly.
    anim::transform_track tr("node", channel::position | channel::rotation);
    tr.set_interpolation(interpolation::cubic);
    REQUIRE(tr.add_position_key(-1e9f, {0, 0, 0}, {0, 0, 0}, {1e18f, 0, 0}).ok());
    REQUIRE(tr.add_position_key(1e9f, {0, 0, 0}, {1e18f, 0, 0}, {0, 0, 0}).ok());
    // Rotation: identity to identity with out tangent (0, 1e18, 0, 0) on the first key: at s=0.5
    // q = (0.5 + 0.5) * identity + 0.125 * 2e9 * 1e18 * (x axis) = (1, 2.5e26, 0, 0). |q|^2
    // overflows float; scaled first it normalises to (4e-27, 1, 0, 0): 180 deg about X.
    const glm::quat zero(0, 0, 0, 0);
    REQUIRE(tr.add_rotation_key(-1e9f, identity, zero, glm::quat(0, 1e18f, 0, 0)).ok());
    REQUIRE(tr.add_rotation_key(1e9f, identity, zero, zero).ok());
    anim::transform_hint hint;
    const anim::transform s = tr.sample(0.0f, 1e9f, false, hint);
    CHECK(s.position.x == 0.0f);
    CHECK(std::fabs(s.rotation.x) == doctest::Approx(1.0f));
    CHECK(std::fabs(s.rotation.w) < 1e-6f);
    CHECK(glm::length(s.rotation) == doctest::Approx(1.0f));
}

TEST_CASE("limits: huge or tiny rotation keys are normalised by their largest component") {
    anim::transform_track tr("bone", channel::rotation);
    // (3e38,0,0,0): |q|^2 overflows; divided by 3e38 first it is exactly (1,0,0,0).
    REQUIRE(tr.add_rotation_key(0.0f, glm::quat(huge, 0, 0, 0)).ok());
    // (3e38,3e38,0,0) -> (1,1,0,0)/sqrt 2.
    REQUIRE(tr.add_key({1.0f, {}, glm::quat(huge, huge, 0, 0)}).ok());
    // (0,0,1e-30,0): |q|^2 underflows to 0; scaled it is exactly (0,0,1,0).
    REQUIRE(tr.add_rotation_key(2.0f, glm::quat(0, 0, 1e-30f, 0)).ok());
    const auto r = tr.rotations();
    CHECK(r[0] == identity);
    CHECK(r[1].w == doctest::Approx(std::sqrt(0.5f)));
    CHECK(r[1].x == doctest::Approx(std::sqrt(0.5f)));
    CHECK(r[1].y == 0.0f);
    CHECK(r[2] == glm::quat(0, 0, 1, 0));
    // The bulk path normalises the same way.
    REQUIRE(tr.set_rotation_keys(std::vector<float>{0.0f}, std::vector<glm::quat>{glm::quat(0, -huge, 0, 0)}).ok());
    CHECK(tr.rotations()[0] == glm::quat(0, -1, 0, 0));
}

TEST_CASE("limits: variant quaternion keys: zero rejected, others normalised") {
    anim::animation a("a");
    REQUIRE(a.set_length(1.0f).ok());
    auto q = a.add_variant_track<glm::quat>("@Node/Orientation");
    REQUIRE(q.ok());
    REQUIRE(q->add_key(0.0f, glm::quat(0, 0, 0, 2)).ok());  // -> (0,0,0,1)
    const auto s = q->add_key(0.5f, glm::quat(0, 0, 0, 0));
    CHECK(s.code() == errc::invalid_argument);
    CHECK(mentions(s, "variant track '@Node/Orientation': key #1 (time 0.500000) has a zero rotation quaternion"));
    REQUIRE(q->add_key(1.0f, glm::quat(huge, 0, 0, 0)).ok());  // -> identity
    const auto v = q->track().values<glm::quat>();
    REQUIRE(v.size() == 2);
    CHECK(v[0] == glm::quat(0, 0, 0, 1));
    CHECK(v[1] == identity);
    // Through the run-time entry point and the bulk path as well.
    CHECK(q->track().add_key(0.5f, anim::animation::value_type(glm::quat(0, 0, 0, 0))).code() ==
          errc::invalid_argument);
    const std::vector<float> times = {1.0f, 0.0f};
    const std::vector<glm::quat> bad = {identity, glm::quat(0, 0, 0, 0)};
    const auto b = q->set_keys(times, bad);
    CHECK(b.code() == errc::invalid_argument);
    CHECK(mentions(b, "key #1 (time 0.000000) has a zero rotation"));
    CHECK(q->track().size() == 2);
    const std::vector<glm::quat> good = {glm::quat(3, 0, 0, 0), glm::quat(0, 5, 0, 0)};
    REQUIRE(q->set_keys(times, good).ok());
    CHECK(q->track().values<glm::quat>()[0] == glm::quat(0, 1, 0, 0));  // sorted: time 0 first
    CHECK(q->track().values<glm::quat>()[1] == identity);
}

TEST_CASE("limits: colour, vector and float values beyond 1e18 are rejected") {
    anim::animation a("a");
    REQUIRE(a.set_length(1.0f).ok());
    auto c = a.add_variant_track<anim::colour>("@Light/Colour");
    REQUIRE(c.ok());
    const auto s = c->add_key(0.25f, anim::colour{huge, 0, 0, 1});
    CHECK(s.code() == errc::out_of_range);
    CHECK(mentions(s, "variant track '@Light/Colour': key #0 (time 0.250000) has a value component beyond +-1e18"));
    CHECK(c->track().empty());
    auto v = a.add_variant_track<glm::vec4>("v", interpolation::cubic);
    REQUIRE(v.ok());
    CHECK(v->add_key(0.0f, glm::vec4(0, 0, -huge, 0)).code() == errc::out_of_range);
    const auto t = v->add_key(0.0f, glm::vec4(0), glm::vec4(huge), glm::vec4(0));
    CHECK(t.code() == errc::out_of_range);
    CHECK(mentions(t, "has a tangent component beyond +-1e18"));
    CHECK(v->track().empty());
    auto f = a.add_variant_track<float>("f");
    REQUIRE(f.ok());
    CHECK(f->add_key(0.0f, huge).code() == errc::out_of_range);
    auto d = a.add_variant_track<double>("d");
    REQUIRE(d.ok());
    CHECK(d->add_key(0.0f, 1e300).code() == errc::out_of_range);
    CHECK(d->add_key(0.0f, 9e17).ok());
    // At the bound a colour lerps finitely: -1e18 + 2e18 * 0.5 = 0.
    REQUIRE(c->add_key(0.0f, anim::colour{-1e18f, 0, 0, 1}).ok());
    REQUIRE(c->add_key(1.0f, anim::colour{1e18f, 0, 0, 1}).ok());
    anim::frame_hint hint;
    CHECK(c->track().sample_as<anim::colour>(0.5f, 1.0f, false, hint).r == 0.0f);
}

TEST_CASE("limits: track and channel weights lie in [0, 1]") {
    anim::transform_track tr("t");
    const auto s = tr.set_weight(channel::rotation, huge);
    CHECK(s.code() == errc::invalid_argument);
    CHECK(mentions(s, "transform track 't': weight must lie in [0, 1]"));
    CHECK(tr.weight(channel::rotation) == 1.0f);
    CHECK(tr.set_weight(channel::rotation, 1.5f).code() == errc::invalid_argument);
    CHECK(tr.set_weight(channel::rotation, 1.0f).ok());
    anim::animation a("a");
    auto f = a.add_variant_track<float>("f");
    REQUIRE(f.ok());
    CHECK(f->track().set_weight(huge).code() == errc::invalid_argument);
    CHECK(f->track().weight() == 1.0f);
}
