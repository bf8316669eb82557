// Sampling of transform and variant tracks: interpolation modes, looping near `length`, frame
// hints and every default value type. Expected values are worked out by hand from the
// formulas; the derivation is in the comment next to each check.

#include <anim/resource/animation.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace {

using anim::interpolation;

constexpr float eps = 1e-5f;

bool near(float a, float b, float tol = eps) { return std::fabs(a - b) <= tol; }
template <glm::length_t L>
bool near(const glm::vec<L, float, glm::defaultp>& a, const glm::vec<L, float, glm::defaultp>& b, float tol = eps) {
    for (glm::length_t i = 0; i < L; ++i)
        if (!near(a[i], b[i], tol)) return false;
    return true;
}
/// Same rotation: q and -q are equal rotations.
bool same_rotation(const glm::quat& a, const glm::quat& b, float tol = 1e-5f) {
    return std::fabs(std::fabs(glm::dot(a, b)) - 1.0f) <= tol;
}
glm::quat about_z(float degrees) { return glm::angleAxis(glm::radians(degrees), glm::vec3(0, 0, 1)); }

/// An animation with one float variant track; keys are {time, value}.
struct float_fixture {
    anim::animation anim{"a"};
    anim::animation::variant_track* track = nullptr;
    float_fixture(float length, std::initializer_list<std::pair<float, float>> keys, interpolation mode) {
        REQUIRE(anim.set_length(length).ok());
        auto r = anim.add_variant_track("v", anim::animation::value_types::index_of<float>, mode);
        REQUIRE(r.ok());
        track = *r;
        for (auto [t, v] : keys) REQUIRE(track->add_key(t, v).ok());
    }
    float at(float t, bool looped) const {
        anim::frame_hint hint;
        return track->sample_as<float>(t, anim.length(), looped, hint);
    }
};

template <class T>
T sample_typed(const anim::animation::variant_track& track, float t, float length, bool looped = false) {
    anim::frame_hint hint;
    const auto v = track.sample(t, length, looped, hint);
    REQUIRE(std::holds_alternative<T>(v));
    return std::get<T>(v);
}

}  // namespace

TEST_CASE("step interpolation takes the key at or before t") {
    // keys (0,1) (1,3) (3,-1), length 4
    float_fixture f(4.0f, {{0.0f, 1.0f}, {1.0f, 3.0f}, {3.0f, -1.0f}}, interpolation::step);
    CHECK(f.at(0.0f, false) == 1.0f);
    CHECK(f.at(0.5f, false) == 1.0f);
    CHECK(f.at(0.999f, false) == 1.0f);
    CHECK(f.at(1.0f, false) == 3.0f);  // exactly on a key: that key
    CHECK(f.at(2.9f, false) == 3.0f);
    CHECK(f.at(3.0f, false) == -1.0f);
    CHECK(f.at(3.5f, false) == -1.0f);  // hold the last key
    // Looped step in the wrap segment still shows the last key until the first comes round.
    CHECK(f.at(3.5f, true) == -1.0f);
}

TEST_CASE("linear interpolation of floats, looped and not") {
    // keys (0,1) (1,3) (3,-1), length 4
    float_fixture f(4.0f, {{0.0f, 1.0f}, {1.0f, 3.0f}, {3.0f, -1.0f}}, interpolation::linear);
    CHECK(near(f.at(0.5f, false), 2.0f));   // 1 + (3-1)*0.5
    CHECK(near(f.at(2.0f, false), 1.0f));   // 3 + (-1-3)*(1/2)
    CHECK(near(f.at(2.5f, false), 0.0f));   // 3 + (-4)*(3/4)
    CHECK(near(f.at(3.5f, false), -1.0f));  // non-looped holds the last key
    CHECK(near(f.at(4.0f, false), -1.0f));
    // Looped: last key (3,-1) -> through length 4 -> first key (0,1); duration 4-3+0 = 1.
    CHECK(near(f.at(3.5f, true), 0.0f));    // -1 + (1-(-1))*0.5
    CHECK(near(f.at(3.25f, true), -0.5f));  // -1 + 2*0.25
    CHECK(near(f.at(4.0f, true), 1.0f));    // factor 1 -> the first key, time `length` == time 0
    // Clamped to [0, length].
    CHECK(near(f.at(5.0f, false), -1.0f));
    CHECK(near(f.at(5.0f, true), 1.0f));
    CHECK(near(f.at(-1.0f, false), 1.0f));
    CHECK(near(f.at(-1.0f, true), 1.0f));
    CHECK(near(f.at(std::numeric_limits<float>::infinity(), true), 1.0f));
    CHECK(near(f.at(-std::numeric_limits<float>::infinity(), false), 1.0f));
}

TEST_CASE("NaN sample time is clamped like any other time (to 0)") {
    float_fixture f(4.0f, {{0.5f, 1.0f}, {1.0f, 3.0f}, {3.0f, -1.0f}}, interpolation::linear);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    CHECK(f.at(nan, false) == f.at(0.0f, false));
    CHECK(f.at(nan, true) == f.at(0.0f, true));
    CHECK(std::isfinite(f.at(nan, true)));
}

TEST_CASE("looped sampling before the first key wraps, non-looped holds the first key") {
    // keys (0.5,10) (1.5,20), length 2. Wrap segment 1.5 -> 2 -> 0.5 lasts 2-1.5+0.5 = 1 s.
    float_fixture f(2.0f, {{0.5f, 10.0f}, {1.5f, 20.0f}}, interpolation::linear);
    CHECK(near(f.at(1.75f, true), 17.5f));  // elapsed 0.25 -> 20 + (10-20)*0.25
    CHECK(near(f.at(0.25f, true), 12.5f));  // elapsed 0.25 + (2-1.5) = 0.75 -> 20 - 7.5
    CHECK(near(f.at(0.0f, true), 15.0f));   // elapsed 0.5
    CHECK(near(f.at(2.0f, true), 15.0f));   // same instant as time 0 in a loop
    CHECK(near(f.at(0.5f, true), 10.0f));   // on the first key
    CHECK(near(f.at(1.0f, true), 15.0f));   // inside the keys looping changes nothing
    CHECK(near(f.at(0.25f, false), 10.0f));
    CHECK(near(f.at(0.0f, false), 10.0f));
    CHECK(near(f.at(1.75f, false), 20.0f));
    CHECK(near(f.at(2.0f, false), 20.0f));
}

TEST_CASE("a key at length - epsilon and a different key at length") {
    // e = 1/1024 (exact in float). Keys (0,0) (1-e,5) (1,9), length 1.
    const float e = 1.0f / 1024.0f;
    float_fixture f(1.0f, {{0.0f, 0.0f}, {1.0f - e, 5.0f}, {1.0f, 9.0f}}, interpolation::linear);
    for (bool looped : {false, true}) {
        CAPTURE(looped);
        // Between the two last keys it is an ordinary segment: factor (e/2)/e = 0.5 -> 5 + 4*0.5.
        CHECK(near(f.at(1.0f - e / 2, looped), 7.0f));
        CHECK(near(f.at(1.0f - e, looped), 5.0f));
        // At `length` there is a key: it is shown; the wrap segment from it to the first key
        // has duration 1-1+0 = 0, so nothing is interpolated through it.
        CHECK(near(f.at(1.0f, looped), 9.0f));
        CHECK(near(f.at(2.0f, looped), 9.0f));
        CHECK(near(f.at(0.0f, looped), 0.0f));
    }

    // Without the key at length, looped wraps from (1-e,5) to (0,0) in e seconds.
    float_fixture g(1.0f, {{0.0f, 0.0f}, {1.0f - e, 5.0f}}, interpolation::linear);
    CHECK(near(g.at(1.0f - e / 2, true), 2.5f));   // factor (e/2)/e = 0.5 -> 5 + (0-5)*0.5
    CHECK(near(g.at(1.0f, true), 0.0f));           // factor 1 -> first key
    CHECK(near(g.at(1.0f - e / 2, false), 5.0f));  // non-looped holds
    CHECK(near(g.at(1.0f, false), 5.0f));
}

TEST_CASE("single-key and zero-length tracks hold their key") {
    float_fixture one(2.0f, {{1.0f, 4.0f}}, interpolation::linear);
    for (float t : {0.0f, 0.5f, 1.0f, 1.5f, 2.0f}) {
        CHECK(one.at(t, false) == 4.0f);
        CHECK(one.at(t, true) == 4.0f);
    }
    float_fixture zero(0.0f, {{0.0f, 1.0f}, {0.0f, 2.0f}}, interpolation::linear);
    // Both keys at 0: the last key at or before t is the later-inserted one; wrap duration 0.
    CHECK(zero.at(0.0f, false) == 2.0f);
    CHECK(zero.at(0.0f, true) == 2.0f);
    CHECK(zero.at(1.0f, true) == 2.0f);
}

TEST_CASE("slerp takes the shortest path across 180 degrees") {
    // Keys: 170 deg about Z at t=0, -170 deg (= 190 deg) at t=1. The short way is
    // 170 -> 180 -> 190, 20 degrees; the long way would pass through 0.
    anim::transform_track tr("bone", anim::channel::rotation);
    REQUIRE(tr.add_key({0.0f, {}, about_z(170.0f)}).ok());
    REQUIRE(tr.add_key({1.0f, {}, about_z(-170.0f)}).ok());
    anim::transform_hint hint;
    const auto at = [&](float t) { return tr.sample(t, 1.0f, false, hint).rotation; };

    // Midpoint: 180 deg about Z, quaternion +-(w=0, z=1). Not identity.
    const glm::quat mid = at(0.5f);
    CHECK(same_rotation(mid, glm::quat(0.0f, 0.0f, 0.0f, 1.0f)));
    CHECK(std::fabs(mid.w) < 1e-5f);
    // Rotating +X by 180 deg about Z gives -X.
    CHECK(near(mid * glm::vec3(1, 0, 0), glm::vec3(-1, 0, 0)));
    // t = 0.25: 170 + 20*0.25 = 175 deg -> +X goes to (cos 175, sin 175, 0). The default
    // (fast_slerp) is within its documented angle bound, which bounds how far a unit vector
    // moves; interpolation::linear_exact is exact slerp.
    const float r175 = glm::radians(175.0f);
    const float r185 = glm::radians(185.0f);
    const float fast_tol = glm::radians(anim::fast_slerp_max_error_degrees) + eps;
    CHECK(near(at(0.25f) * glm::vec3(1, 0, 0), glm::vec3(std::cos(r175), std::sin(r175), 0.0f), fast_tol));
    CHECK(near(at(0.75f) * glm::vec3(1, 0, 0), glm::vec3(std::cos(r185), std::sin(r185), 0.0f), fast_tol));
    tr.set_interpolation(interpolation::linear_exact);
    CHECK(near(at(0.25f) * glm::vec3(1, 0, 0), glm::vec3(std::cos(r175), std::sin(r175), 0.0f)));
    CHECK(near(at(0.75f) * glm::vec3(1, 0, 0), glm::vec3(std::cos(r185), std::sin(r185), 0.0f)));
    tr.set_interpolation(interpolation::linear);
    // Ends are the keys.
    CHECK(same_rotation(at(0.0f), about_z(170.0f)));
    CHECK(same_rotation(at(1.0f), about_z(-170.0f)));
    // Samples stay unit length.
    CHECK(near(glm::length(at(0.3f)), 1.0f));

    // The same on a quat variant track.
    anim::animation a("a");
    REQUIRE(a.set_length(1.0f).ok());
    auto q = a.add_variant_track<glm::quat>("q");
    REQUIRE(q.ok());
    REQUIRE(q->add_key(0.0f, about_z(170.0f)).ok());
    REQUIRE(q->add_key(1.0f, about_z(-170.0f)).ok());
    CHECK(same_rotation(sample_typed<glm::quat>(q->track(), 0.5f, 1.0f), glm::quat(0.0f, 0.0f, 0.0f, 1.0f)));
}

TEST_CASE("slerp between nearly equal and exactly opposite-sign keys") {
    anim::transform_track tr("bone");
    // q and -q: the same rotation, so every sample is that rotation.
    REQUIRE(tr.add_key({0.0f, {}, about_z(40.0f)}).ok());
    REQUIRE(tr.add_key({1.0f, {}, -about_z(40.0f)}).ok());
    anim::transform_hint hint;
    for (float t : {0.0f, 0.25f, 0.5f, 0.9f})
        CHECK(same_rotation(tr.sample(t, 1.0f, false, hint).rotation, about_z(40.0f)));

    // 0.01 deg apart: the nlerp fallback; the midpoint is 0.005 deg.
    anim::transform_track near_tr("bone");
    REQUIRE(near_tr.add_key({0.0f, {}, about_z(0.0f)}).ok());
    REQUIRE(near_tr.add_key({1.0f, {}, about_z(0.01f)}).ok());
    CHECK(same_rotation(near_tr.sample(0.5f, 1.0f, false, hint).rotation, about_z(0.005f)));
}

TEST_CASE("rotation keys are stored normalised") {
    anim::transform_track tr("bone");
    REQUIRE(tr.add_key({0.0f, {}, glm::quat(2.0f, 0.0f, 0.0f, 0.0f)}).ok());  // |q| = 2 -> identity
    REQUIRE(tr.add_key({1.0f, {}, glm::quat(0.0f, 0.0f, 0.0f, 3.0f)}).ok());  // -> (0,0,0,1)
    REQUIRE(tr.add_key({2.0f, {}, glm::quat(1.0f, 1.0f, 0.0f, 0.0f)}).ok());  // -> (1,1,0,0)/sqrt 2
    const auto r = tr.rotations();
    CHECK(r[0] == glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
    CHECK(r[1] == glm::quat(0.0f, 0.0f, 0.0f, 1.0f));
    CHECK(near(r[2].w, std::sqrt(0.5f)));
    CHECK(near(r[2].x, std::sqrt(0.5f)));
    anim::transform_hint hint;
    // Between identity and 180 deg about Z: 90 deg about Z; unit length.
    const glm::quat s = tr.sample(0.5f, 2.0f, false, hint).rotation;
    CHECK(near(glm::length(s), 1.0f));
    CHECK(same_rotation(s, about_z(90.0f)));
}

TEST_CASE("glTF cubic spline on a float variant track, key intervals 2 and 0.5") {
    // Keys (time, value, in a, out b), tangents per second:
    //   k0 (0,   1, a= 0, b=2)
    //   k1 (2,   3, a=-1, b=4)
    //   k2 (2.5, 0, a= 6, b=8)
    // p(s) = h00 p0 + h10 dt b0 + h01 p1 + h11 dt a1,
    // h00 = 2s^3-3s^2+1, h10 = s^3-2s^2+s, h01 = -2s^3+3s^2, h11 = s^3-s^2.
    // s = 0.5 : h = (0.5, 0.125, 0.5, -0.125)
    // s = 0.25: h = (0.84375, 0.140625, 0.15625, -0.046875)
    // s = 0.75: h = (0.15625, 0.046875, 0.84375, -0.140625)
    anim::animation a("a");
    REQUIRE(a.set_length(3.0f).ok());
    auto tr = a.add_variant_track<float>("f", interpolation::cubic);
    REQUIRE(tr.ok());
    REQUIRE(tr->add_key(0.0f, 1.0f, 0.0f, 2.0f).ok());
    REQUIRE(tr->add_key(2.0f, 3.0f, -1.0f, 4.0f).ok());
    REQUIRE(tr->add_key(2.5f, 0.0f, 6.0f, 8.0f).ok());
    const auto& track = tr->track();
    CHECK(track.effective_mode() == interpolation::cubic);
    const auto at = [&](float t, bool looped) {
        anim::frame_hint hint;
        return track.sample_as<float>(t, 3.0f, looped, hint);
    };
    // t=1: dt=2, s=0.5: 0.5*1 + 0.125*2*2 + 0.5*3 + (-0.125)*2*(-1) = 0.5+0.5+1.5+0.25
    CHECK(near(at(1.0f, false), 2.75f));
    // t=0.5: dt=2, s=0.25: 0.84375 + 0.140625*4 + 0.15625*3 + 0.046875*2 = 1.96875
    CHECK(near(at(0.5f, false), 1.96875f));
    // t=2.25: dt=0.5, s=0.5: 0.5*3 + 0.125*0.5*4 + 0 + (-0.125)*0.5*6 = 1.5+0.25-0.375
    CHECK(near(at(2.25f, false), 1.375f));
    // t=2.375: s=0.75: 0.15625*3 + 0.046875*0.5*4 + 0 - 0.140625*0.5*6 = 0.46875+0.09375-0.421875
    CHECK(near(at(2.375f, false), 0.140625f));
    // On keys.
    CHECK(near(at(0.0f, false), 1.0f));
    CHECK(near(at(2.0f, false), 3.0f));
    CHECK(near(at(2.5f, false), 0.0f));
    // Non-looped past the last key holds it.
    CHECK(near(at(2.75f, false), 0.0f));
    // Looped wrap segment k2 -> k0 lasts 3-2.5+0 = 0.5 s; t=2.75 -> s=0.5:
    // 0.5*0 + 0.125*0.5*8 + 0.5*1 + (-0.125)*0.5*a0(=0) = 0.5 + 0.5
    CHECK(near(at(2.75f, true), 1.0f));
}

TEST_CASE("glTF cubic spline wrap segment uses the first key's in tangent") {
    // Keys k0 (0, 1, a=-4, b=0), k1 (2.5, 0, a=0, b=8), length 3 looped.
    // Wrap lasts 0.5 s; t=2.75 -> s=0.5: 0.5*0 + 0.125*0.5*8 + 0.5*1 + (-0.125)*0.5*(-4)
    // = 0.5 + 0.5 + 0.25
    anim::animation a("a");
    REQUIRE(a.set_length(3.0f).ok());
    auto tr = a.add_variant_track<float>("f", interpolation::cubic);
    REQUIRE(tr.ok());
    REQUIRE(tr->add_key(0.0f, 1.0f, -4.0f, 0.0f).ok());
    REQUIRE(tr->add_key(2.5f, 0.0f, 0.0f, 8.0f).ok());
    anim::frame_hint hint;
    CHECK(near(tr->track().sample_as<float>(2.75f, 3.0f, true, hint), 1.25f));
    // t = length: s = 1 -> the first key's value.
    CHECK(near(tr->track().sample_as<float>(3.0f, 3.0f, true, hint), 1.0f));
}

TEST_CASE("glTF cubic spline on transform position, rotation and scale") {
    // Position x uses the float numbers above; y: p=(0,1,1), b0=1, a1=0, b1=0, a2=0.
    // t=1 (dt=2, s=0.5): y = 0.5*0 + 0.125*2*1 + 0.5*1 + (-0.125)*2*0 = 0.75
    // t=2.25 (dt=0.5, s=0.5): y = 0.5*1 + 0 + 0.5*1 + 0 = 1
    anim::transform_track tr("node");
    tr.set_interpolation(interpolation::cubic);
    anim::transform_tangents t0, t1, t2;
    t0.out_position = {2, 1, 0};
    t1.in_position = {-1, 0, 0};
    t1.out_position = {4, 0, 0};
    t2.in_position = {6, 0, 0};
    // Scale: constant 1 with out tangent 1 on k0 -> t=1: 1 + 0.125*2*1 = 1.25 (h00+h01 = 1).
    t0.out_scale = {1, 1, 1};
    const glm::quat id(1, 0, 0, 0);
    REQUIRE(tr.add_key({0.0f, {1, 0, 0}, id, {1, 1, 1}}, t0).ok());
    REQUIRE(tr.add_key({2.0f, {3, 1, 0}, id, {1, 1, 1}}, t1).ok());
    REQUIRE(tr.add_key({2.5f, {0, 1, 0}, id, {1, 1, 1}}, t2).ok());
    REQUIRE(tr.has_tangents());
    // The first key's tangents are kept (it was added with tangents to an empty track).
    CHECK(tr.position_keys().out_tangents[0] == glm::vec3(2, 1, 0));
    anim::transform_hint hint;
    const anim::transform s1 = tr.sample(1.0f, 3.0f, false, hint);
    CHECK(near(s1.position, glm::vec3(2.75f, 0.75f, 0.0f)));
    CHECK(near(s1.scale, glm::vec3(1.25f)));
    CHECK(same_rotation(s1.rotation, glm::quat(1, 0, 0, 0)));
    CHECK(near(tr.sample(0.5f, 3.0f, false, hint).position.x, 1.96875f));
    CHECK(near(tr.sample(2.25f, 3.0f, false, hint).position, glm::vec3(1.375f, 1.0f, 0.0f)));
    CHECK(near(tr.sample(2.375f, 3.0f, false, hint).position.x, 0.140625f));
}

TEST_CASE("glTF cubic rotation follows the formula and does not depend on key signs") {
    // k0 = identity (b0 = 0), k1 = 90 deg about Z = (c,0,0,c), c = sqrt(0.5), a1 = (w=-0.4, z=0.4),
    // dt = 1, s = 0.5: q = 0.5*p0 + 0.5*p1 + (-0.125)*a1 = (0.5+0.5c+0.05, 0, 0, 0.5c-0.05), normalised.
    const float c = std::sqrt(0.5f);
    const glm::quat expected = glm::normalize(glm::quat(0.5f + 0.5f * c + 0.05f, 0.0f, 0.0f, 0.5f * c - 0.05f));
    const glm::quat p1 = about_z(90.0f);
    const glm::quat a1(-0.4f, 0.0f, 0.0f, 0.4f);
    for (float sign : {1.0f, -1.0f}) {
        CAPTURE(sign);
        // Storing k1 as -p1 with tangent -a1 describes the very same curve.
        anim::transform_track tr("node");
        tr.set_interpolation(interpolation::cubic);
        anim::transform_tangents tk1;
        tk1.in_rotation = a1 * sign;
        REQUIRE(tr.add_key({0.0f, {}, glm::quat(1, 0, 0, 0)}, anim::transform_tangents{}).ok());
        REQUIRE(tr.add_key({1.0f, {}, p1 * sign}, tk1).ok());
        anim::transform_hint hint;
        CHECK(same_rotation(tr.sample(0.5f, 1.0f, false, hint).rotation, expected));
        CHECK(near(glm::length(tr.sample(0.3f, 1.0f, false, hint).rotation), 1.0f));

        anim::animation a("a");
        REQUIRE(a.set_length(1.0f).ok());
        auto q = a.add_variant_track<glm::quat>("q", interpolation::cubic);
        REQUIRE(q.ok());
        REQUIRE(q->add_key(0.0f, glm::quat(1, 0, 0, 0), glm::quat(0, 0, 0, 0), glm::quat(0, 0, 0, 0)).ok());
        REQUIRE(q->add_key(1.0f, p1 * sign, a1 * sign, glm::quat(0, 0, 0, 0)).ok());
        CHECK(same_rotation(sample_typed<glm::quat>(q->track(), 0.5f, 1.0f), expected));
    }
}

TEST_CASE("cubic without any tangents uses zero tangents") {
    // p(s) = h00 p0 + h01 p1; s=0.25: 0.84375*0 + 0.15625*8 = 1.25
    float_fixture f(1.0f, {{0.0f, 0.0f}, {1.0f, 8.0f}}, interpolation::cubic);
    CHECK(near(f.at(0.25f, false), 1.25f));
    // Tangent keys mixed with plain keys: the plain ones get zero tangents.
    anim::animation a("a");
    REQUIRE(a.set_length(2.0f).ok());
    auto tr = a.add_variant_track<float>("f", interpolation::cubic);
    REQUIRE(tr.ok());
    REQUIRE(tr->add_key(0.0f, 0.0f).ok());
    REQUIRE(tr->add_key(1.0f, 8.0f, 4.0f, 0.0f).ok());  // a1 = 4
    REQUIRE(tr->add_key(2.0f, 8.0f).ok());
    anim::frame_hint hint;
    // s=0.5, dt=1: 0.5*0 + 0 + 0.5*8 + (-0.125)*1*4 = 3.5
    CHECK(near(tr->track().sample_as<float>(0.5f, 2.0f, false, hint), 3.5f));
    // Second segment: b1 = 0, a2 = 0 -> constant 8.
    CHECK(near(tr->track().sample_as<float>(1.5f, 2.0f, false, hint), 8.0f));
}

TEST_CASE("tension spline: neighbour tangents, zero at open ends, cyclic when looped") {
    // keys (0,0) (1,2) (3,3) (4,1), tension 0.5. Tangents per segment (not scaled by duration):
    //   open:   m0 = 0, m1 = 0.5*(3-0) = 1.5, m2 = 0.5*(1-2) = -0.5, m3 = 0
    //   looped: m0 = 0.5*(v1-v3) = 0.5, m3 = 0.5*(v0-v2) = -1.5
    // s=0.5 weights (0.5, 0.125, 0.5, -0.125); s=0.25 weights (0.84375, 0.140625, 0.15625, -0.046875)
    float_fixture f(5.0f, {{0.0f, 0.0f}, {1.0f, 2.0f}, {3.0f, 3.0f}, {4.0f, 1.0f}}, interpolation::tension_spline);
    REQUIRE(f.track->tension() == 0.5f);
    CHECK(f.track->effective_mode() == interpolation::tension_spline);
    // t=2 (segment 1-2, s=0.5): 0.5*2 + 0.125*1.5 + 0.5*3 + (-0.125)*(-0.5) = 1+0.1875+1.5+0.0625
    CHECK(near(f.at(2.0f, false), 2.75f));
    CHECK(near(f.at(2.0f, true), 2.75f));  // interior keys: looping changes nothing
    // t=1.5 (s=0.25): 0.84375*2 + 0.140625*1.5 + 0.15625*3 + 0.046875*0.5 = 2.390625
    CHECK(near(f.at(1.5f, false), 2.390625f));
    // t=0.5 open: 0 + 0.125*0 + 0.5*2 - 0.125*1.5 = 0.8125
    CHECK(near(f.at(0.5f, false), 0.8125f));
    // t=0.5 looped: 0.125*0.5 + 0.5*2 - 0.125*1.5 = 0.875
    CHECK(near(f.at(0.5f, true), 0.875f));
    // t=3.5 open: 0.5*3 + 0.125*(-0.5) + 0.5*1 + (-0.125)*0 = 1.9375
    CHECK(near(f.at(3.5f, false), 1.9375f));
    // Wrap segment (4,1) -> (5 == 0, 0), 1 s, t=4.5: 0.5*1 + 0.125*(-1.5) + 0.5*0 - 0.125*0.5 = 0.25
    CHECK(near(f.at(4.5f, true), 0.25f));
    CHECK(near(f.at(4.5f, false), 1.0f));  // open: hold

    // tension 0.25: m1 = 0.75, m2 = -0.25: t=2 -> 1 + 0.125*0.75 + 1.5 + 0.125*0.25 = 2.625
    REQUIRE(f.track->set_tension(0.25f).ok());
    CHECK(near(f.at(2.0f, false), 2.625f));
}

TEST_CASE("tension spline on transform position and rotation") {
    // Position x: same keys as the float case -> t=2 gives 2.75.
    // Rotation keys 0, 60, 120 deg about Z, open; segment 0-1 at s=0.5:
    //   m0 = 0, m1 = 0.5*(q2 - q0) = 0.5*((cos60,0,0,sin60) - (1,0,0,0)) = (-0.25, 0, 0, 0.5*sin60)
    //   q = 0.5*q0 + 0.5*q1 - 0.125*m1, normalised.
    anim::transform_track tr("node");
    tr.set_interpolation(interpolation::tension_spline);
    const float xs[] = {0, 2, 3, 1};
    const float ts[] = {0, 1, 3, 4};
    for (int i = 0; i < 4; ++i)
        REQUIRE(tr.add_key({ts[i], {xs[i], 0, 0}, about_z(60.0f * static_cast<float>(std::min(i, 2)))}).ok());
    anim::transform_hint hint;
    CHECK(near(tr.sample(2.0f, 4.0f, false, hint).position.x, 2.75f));

    const glm::quat q0(1, 0, 0, 0), q1 = about_z(60.0f), q2 = about_z(120.0f);
    const glm::quat m1 = (q2 - q0) * 0.5f;
    const glm::quat expected = glm::normalize(q0 * 0.5f + q1 * 0.5f + m1 * -0.125f);
    CHECK(same_rotation(tr.sample(0.5f, 4.0f, false, hint).rotation, expected));

    // A neighbour stored with the other sign is the same rotation and gives the same curve.
    anim::transform_track flipped("node");
    flipped.set_interpolation(interpolation::tension_spline);
    REQUIRE(flipped.add_key({0.0f, {}, q0}).ok());
    REQUIRE(flipped.add_key({1.0f, {}, -q1}).ok());
    REQUIRE(flipped.add_key({3.0f, {}, -q2}).ok());
    REQUIRE(flipped.add_key({4.0f, {}, q2}).ok());
    CHECK(same_rotation(flipped.sample(0.5f, 4.0f, false, hint).rotation, expected));
}

TEST_CASE("frame hint gives the same result as a fresh hint: forward, backward, random") {
    // 30 irregular keys, some with equal times.
    std::vector<float> times;
    for (int i = 0; i < 30; ++i) times.push_back(0.1f * static_cast<float>(i) + 0.03f * static_cast<float>(i % 3));
    times[10] = times[11] = 1.1f;  // duplicates (still sorted: times[9]=0.9, times[12]=1.2)
    const float length = 3.5f;
    anim::animation a("a");
    REQUIRE(a.set_length(length).ok());
    auto tr = a.add_variant_track<float>("f");
    REQUIRE(tr.ok());
    for (std::size_t i = 0; i < times.size(); ++i) REQUIRE(tr->add_key(times[i], static_cast<float>(i * i)).ok());
    const auto& track = tr->track();
    const auto sorted = track.times();

    // The reference for find_key: last index with time <= t, by linear scan.
    const auto brute = [&](float t) {
        std::size_t k = anim::npos;
        for (std::size_t i = 0; i < sorted.size(); ++i)
            if (sorted[i] <= t) k = i;
        return k;
    };
    const auto check_at = [&](float t, anim::frame_hint& reused) {
        CAPTURE(t);
        for (bool looped : {false, true}) {
            anim::frame_hint fresh;
            anim::frame_hint h = reused;
            CHECK(track.sample_as<float>(t, length, looped, h) == track.sample_as<float>(t, length, looped, fresh));
        }
        CHECK(anim::detail::find_key(sorted, t, reused) == brute(t));
    };

    SUBCASE("forward, small steps") {
        anim::frame_hint hint;
        for (float t = 0.0f; t <= length; t += 1.0f / 60.0f) check_at(t, hint);
    }
    SUBCASE("forward, steps over several keys") {
        anim::frame_hint hint;
        for (float t = 0.0f; t <= length; t += 0.37f) check_at(t, hint);
    }
    SUBCASE("backward") {
        anim::frame_hint hint;
        for (float t = length; t >= 0.0f; t -= 1.0f / 60.0f) check_at(t, hint);
        for (float t = length; t >= 0.0f; t -= 0.29f) check_at(t, hint);
    }
    SUBCASE("random jumps, including exact key times and outside the range") {
        anim::frame_hint hint;
        std::mt19937 rng(12345);
        std::uniform_real_distribution<float> dist(-0.5f, length + 0.5f);
        std::uniform_int_distribution<std::size_t> key(0, sorted.size() - 1);
        for (int i = 0; i < 2000; ++i) check_at(i % 4 == 0 ? sorted[key(rng)] : dist(rng), hint);
    }
    SUBCASE("a stale hint past the end") {
        anim::frame_hint hint;
        hint.index = 1000;
        check_at(0.5f, hint);
        hint.index = 1000;
        check_at(3.4f, hint);
    }
}

TEST_CASE("every default value type samples as documented") {
    anim::animation a("types");
    REQUIRE(a.set_length(2.0f).ok());

    SUBCASE("float and double: linear") {
        auto f = a.add_variant_track<float>("f");
        REQUIRE(f.ok());
        REQUIRE(f->add_key(0.0f, 1.0f).ok());
        REQUIRE(f->add_key(2.0f, 2.0f).ok());
        CHECK(near(sample_typed<float>(f->track(), 0.5f, 2.0f), 1.25f));  // 1 + 1*0.25
        auto d = a.add_variant_track<double>("d");
        REQUIRE(d.ok());
        REQUIRE(d->add_key(0.0f, 1.0).ok());
        REQUIRE(d->add_key(2.0f, 2.0).ok());
        CHECK(sample_typed<double>(d->track(), 0.5f, 2.0f) == doctest::Approx(1.25));
        // double cubic (zero tangents): s=0.25 -> 0.84375*1 + 0.15625*2 = 1.15625
        d->track().set_interpolation(interpolation::cubic);
        CHECK(sample_typed<double>(d->track(), 0.5f, 2.0f) == doctest::Approx(1.15625));
    }
    SUBCASE("int and int64: linear, rounding half away from zero") {
        auto i = a.add_variant_track<int>("i");
        REQUIRE(i.ok());
        REQUIRE(i->add_key(0.0f, 0).ok());
        REQUIRE(i->add_key(1.0f, 3).ok());
        REQUIRE(i->add_key(2.0f, -3).ok());
        CHECK(sample_typed<int>(i->track(), 0.5f, 2.0f) == 2);     // 1.5 -> 2
        CHECK(sample_typed<int>(i->track(), 0.25f, 2.0f) == 1);    // 0.75 -> 1
        CHECK(sample_typed<int>(i->track(), 0.125f, 2.0f) == 0);   // 0.375 -> 0
        CHECK(sample_typed<int>(i->track(), 1.5f, 2.0f) == 0);     // 3 + (-6)*0.5 = 0
        CHECK(sample_typed<int>(i->track(), 1.75f, 2.0f) == -2);   // 3 - 4.5 = -1.5 -> -2
        CHECK(sample_typed<int>(i->track(), 1.625f, 2.0f) == -1);  // 3 - 3.75 = -0.75 -> -1
        auto l = a.add_variant_track<std::int64_t>("l");
        REQUIRE(l.ok());
        REQUIRE(l->add_key(0.0f, std::int64_t{10000000000}).ok());
        REQUIRE(l->add_key(1.0f, std::int64_t{10000000003}).ok());
        CHECK(sample_typed<std::int64_t>(l->track(), 0.5f, 2.0f) == 10000000002);  // ...01.5 -> ...02
    }
    SUBCASE("ints in cubic and tension spline fall back to step") {
        auto i = a.add_variant_track<int>("i", interpolation::cubic);
        REQUIRE(i.ok());
        REQUIRE(i->add_key(0.0f, 0, 5, 5).ok());
        REQUIRE(i->add_key(1.0f, 10, 5, 5).ok());
        CHECK(i->track().effective_mode() == interpolation::step);
        CHECK(sample_typed<int>(i->track(), 0.9f, 2.0f) == 0);
        CHECK(sample_typed<int>(i->track(), 1.0f, 2.0f) == 10);
        i->track().set_interpolation(interpolation::tension_spline);
        CHECK(i->track().effective_mode() == interpolation::step);
        CHECK(sample_typed<int>(i->track(), 0.9f, 2.0f) == 0);
        i->track().set_interpolation(interpolation::linear);
        CHECK(sample_typed<int>(i->track(), 0.9f, 2.0f) == 9);
        auto v = a.add_variant_track<glm::ivec2>("iv", interpolation::cubic);
        REQUIRE(v.ok());
        REQUIRE(v->add_key(0.0f, glm::ivec2(0, 0)).ok());
        REQUIRE(v->add_key(1.0f, glm::ivec2(4, 4)).ok());
        CHECK(v->track().effective_mode() == interpolation::step);
        CHECK(sample_typed<glm::ivec2>(v->track(), 0.9f, 2.0f) == glm::ivec2(0, 0));
    }
    SUBCASE("ivec2 and ivec3: per component like int") {
        auto v2 = a.add_variant_track<glm::ivec2>("v2");
        REQUIRE(v2.ok());
        REQUIRE(v2->add_key(0.0f, glm::ivec2(0, 0)).ok());
        REQUIRE(v2->add_key(1.0f, glm::ivec2(3, -3)).ok());
        CHECK(sample_typed<glm::ivec2>(v2->track(), 0.5f, 2.0f) == glm::ivec2(2, -2));  // (1.5, -1.5)
        auto v3 = a.add_variant_track<glm::ivec3>("v3");
        REQUIRE(v3.ok());
        REQUIRE(v3->add_key(0.0f, glm::ivec3(1, 2, 3)).ok());
        REQUIRE(v3->add_key(1.0f, glm::ivec3(2, 4, 7)).ok());
        CHECK(sample_typed<glm::ivec3>(v3->track(), 0.5f, 2.0f) == glm::ivec3(2, 3, 5));  // (1.5, 3, 5)
    }
    SUBCASE("bool: always step") {
        auto b = a.add_variant_track<bool>("b", interpolation::linear);
        REQUIRE(b.ok());
        REQUIRE(b->add_key(0.0f, false).ok());
        REQUIRE(b->add_key(1.0f, true).ok());
        CHECK(b->track().effective_mode() == interpolation::step);
        CHECK(sample_typed<bool>(b->track(), 0.99f, 2.0f) == false);
        CHECK(sample_typed<bool>(b->track(), 1.0f, 2.0f) == true);
        CHECK(sample_typed<bool>(b->track(), 1.5f, 2.0f, true) == true);  // looped wrap: still the last key
        b->track().set_interpolation(interpolation::cubic);
        CHECK(b->track().effective_mode() == interpolation::step);
        CHECK(sample_typed<bool>(b->track(), 0.5f, 2.0f) == false);
        anim::frame_hint hint;
        CHECK(b->track().sample_as<bool>(1.0f, 2.0f, false, hint) == true);
        CHECK(b->track().values<bool>().size() == 2);
        CHECK(std::get<bool>(b->track().value(1)) == true);
        CHECK(std::get<bool>(b->track().reference()) == false);
    }
    SUBCASE("string: always step") {
        auto s = a.add_variant_track<std::string>("s", interpolation::tension_spline);
        REQUIRE(s.ok());
        REQUIRE(s->add_key(0.0f, std::string("a")).ok());
        REQUIRE(s->track().add_key(1.0f, "b").ok());
        CHECK(s->track().effective_mode() == interpolation::step);
        CHECK(sample_typed<std::string>(s->track(), 0.5f, 2.0f) == "a");
        CHECK(sample_typed<std::string>(s->track(), 1.0f, 2.0f) == "b");
        CHECK(sample_typed<std::string>(s->track(), 0.0f, 2.0f, true) == "a");
        // Sampling into a variant that already holds a string reuses it.
        anim::animation::value_type out = std::string("previous");
        anim::frame_hint hint;
        s->track().sample(1.5f, 2.0f, false, hint, out);
        CHECK(std::get<std::string>(out) == "b");
        // Sampling into a variant of another type switches its type.
        anim::animation::value_type other = 3.0f;
        s->track().sample(0.5f, 2.0f, false, hint, other);
        CHECK(std::get<std::string>(other) == "a");
    }
    SUBCASE("vec2, vec3, vec4, colour: linear per component") {
        auto v2 = a.add_variant_track<glm::vec2>("v2");
        REQUIRE(v2.ok());
        REQUIRE(v2->add_key(0.0f, glm::vec2(0, 0)).ok());
        REQUIRE(v2->add_key(1.0f, glm::vec2(2, 4)).ok());
        CHECK(near(sample_typed<glm::vec2>(v2->track(), 0.25f, 2.0f), glm::vec2(0.5f, 1.0f)));
        auto v3 = a.add_variant_track<glm::vec3>("v3");
        REQUIRE(v3.ok());
        REQUIRE(v3->add_key(0.0f, glm::vec3(1, 2, 3)).ok());
        REQUIRE(v3->add_key(2.0f, glm::vec3(3, 2, -1)).ok());
        CHECK(near(sample_typed<glm::vec3>(v3->track(), 0.5f, 2.0f), glm::vec3(1.5f, 2.0f, 2.0f)));  // +0.25*(2,0,-4)
        auto v4 = a.add_variant_track<glm::vec4>("v4");
        REQUIRE(v4.ok());
        REQUIRE(v4->add_key(0.0f, glm::vec4(0)).ok());
        REQUIRE(v4->add_key(1.0f, glm::vec4(1, 2, 3, 4)).ok());
        CHECK(near(sample_typed<glm::vec4>(v4->track(), 0.5f, 2.0f), glm::vec4(0.5f, 1.0f, 1.5f, 2.0f)));
        // Looped wrap for a vector: (1, (1,2,3,4)) -> through 2 -> (0, 0): 1 s, t=1.5 -> half.
        CHECK(near(sample_typed<glm::vec4>(v4->track(), 1.5f, 2.0f, true), glm::vec4(0.5f, 1.0f, 1.5f, 2.0f)));
        auto c = a.add_variant_track<anim::colour>("c");
        REQUIRE(c.ok());
        REQUIRE(c->add_key(0.0f, anim::colour{0, 0, 0, 1}).ok());
        REQUIRE(c->add_key(1.0f, anim::colour{1, 0.5f, 0, 0}).ok());
        const anim::colour mid = sample_typed<anim::colour>(c->track(), 0.5f, 2.0f);
        CHECK(near(mid.r, 0.5f));
        CHECK(near(mid.g, 0.25f));
        CHECK(near(mid.b, 0.0f));
        CHECK(near(mid.a, 0.5f));
        // colour tension spline, two keys open -> zero tangents: s=0.25 -> 0.15625 of the way.
        c->track().set_interpolation(interpolation::tension_spline);
        CHECK(near(sample_typed<anim::colour>(c->track(), 0.25f, 2.0f).r, 0.15625f));
    }
    SUBCASE("vec3 glTF cubic through a variant track") {
        // x: p0=0,b0=1; p1=1,a1=1; dt=2, s=0.5: 0 + 0.125*2*1 + 0.5*1 - 0.125*2*1 = 0.5
        auto v3 = a.add_variant_track<glm::vec3>("v3", interpolation::cubic);
        REQUIRE(v3.ok());
        REQUIRE(v3->add_key(0.0f, glm::vec3(0), glm::vec3(0), glm::vec3(1, 0, 0)).ok());
        REQUIRE(v3->add_key(2.0f, glm::vec3(1, 0, 0), glm::vec3(1, 0, 0), glm::vec3(0)).ok());
        CHECK(near(sample_typed<glm::vec3>(v3->track(), 1.0f, 2.0f), glm::vec3(0.5f, 0, 0)));
        // s=0.25: 0.140625*2 + 0.15625*1 - 0.046875*2 = 0.28125+0.15625-0.09375 = 0.34375
        CHECK(near(sample_typed<glm::vec3>(v3->track(), 0.5f, 2.0f), glm::vec3(0.34375f, 0, 0)));
    }
    SUBCASE("quat: slerp") {
        auto q = a.add_variant_track<glm::quat>("q");
        REQUIRE(q.ok());
        REQUIRE(q->add_key(0.0f, about_z(0.0f)).ok());
        REQUIRE(q->add_key(1.0f, about_z(90.0f)).ok());
        CHECK(same_rotation(sample_typed<glm::quat>(q->track(), 0.5f, 2.0f), about_z(45.0f)));
        // Looped: 90 deg at t=1 back to 0 deg at t=2 (== 0), t=1.5 -> 45 deg.
        CHECK(same_rotation(sample_typed<glm::quat>(q->track(), 1.5f, 2.0f, true), about_z(45.0f)));
    }
}

TEST_CASE("transform channel masks limit what is written") {
    anim::transform_track tr("node", anim::channel::position | anim::channel::scale);
    REQUIRE(tr.add_key({0.0f, {0, 0, 0}, about_z(0.0f), {1, 1, 1}}).ok());
    REQUIRE(tr.add_key({1.0f, {2, 0, 0}, about_z(90.0f), {3, 3, 3}}).ok());
    anim::transform_hint hint;
    anim::transform out;
    out.rotation = about_z(10.0f);
    tr.sample(0.5f, 1.0f, false, hint, out);
    CHECK(near(out.position, glm::vec3(1, 0, 0)));
    CHECK(near(out.scale, glm::vec3(2)));
    CHECK(out.rotation == about_z(10.0f));  // not in the track's mask: untouched

    anim::transform only_pos;
    only_pos.scale = glm::vec3(7);
    tr.sample(0.5f, 1.0f, false, hint, only_pos, anim::channel::position);
    CHECK(near(only_pos.position, glm::vec3(1, 0, 0)));
    CHECK(only_pos.scale == glm::vec3(7));  // not requested: untouched

    anim::transform_track empty("empty");
    anim::transform untouched;
    untouched.position = glm::vec3(5);
    empty.sample(0.5f, 1.0f, false, hint, untouched);
    CHECK(untouched.position == glm::vec3(5));
}

TEST_CASE("integer lerp rounds half away from zero without a round trip through double") {
    using anim::value_traits;
    // Half-way values on both sides of zero, in both directions of travel.
    CHECK(value_traits<int>::lerp(-1, 0, 0.5f) == -1);   // -0.5 -> -1
    CHECK(value_traits<int>::lerp(0, -1, 0.5f) == -1);   // -0.5 -> -1
    CHECK(value_traits<int>::lerp(1, 2, 0.5f) == 2);     // 1.5 -> 2
    CHECK(value_traits<int>::lerp(2, 1, 0.5f) == 2);     // 1.5 -> 2
    CHECK(value_traits<int>::lerp(-2, -1, 0.5f) == -2);  // -1.5 -> -2
    CHECK(value_traits<int>::lerp(1, -1, 0.5f) == 0);
    // The ends are the keys themselves, also across the whole range of the type.
    constexpr std::int64_t lo = std::numeric_limits<std::int64_t>::min();
    constexpr std::int64_t hi = std::numeric_limits<std::int64_t>::max();
    CHECK(value_traits<std::int64_t>::lerp(lo, hi, 1.0f) == hi);
    CHECK(value_traits<std::int64_t>::lerp(lo, hi, 0.0f) == lo);
    CHECK(value_traits<std::int64_t>::lerp(hi, lo, 1.0f) == lo);
    // -2^62 .. 2^62 at one half: the midpoint, 0.
    CHECK(value_traits<std::int64_t>::lerp(-(std::int64_t{1} << 62), std::int64_t{1} << 62, 0.5f) == 0);
    // 2^53 + 1 between equal keys stays 2^53 + 1 (a double holds only 2^53 or 2^53 + 2).
    constexpr std::int64_t big = (std::int64_t{1} << 53) + 1;  // 9,007,199,254,740,993
    CHECK(value_traits<std::int64_t>::lerp(big, big, 0.5f) == 9007199254740993);
    // Unsigned types: 250 + 5 * 0.5 = 252.5 -> 253.
    CHECK(value_traits<std::uint8_t>::lerp(250, 255, 0.5f) == 253);
    CHECK(value_traits<std::uint64_t>::lerp(0, std::numeric_limits<std::uint64_t>::max(), 1.0f) ==
          std::numeric_limits<std::uint64_t>::max());
}

TEST_CASE("integer additive blending saturates to the type's range and is exact at weight 1") {
    using anim::value_traits;
    // 2,147,483,637 + (50 - 0) * 1 saturates to 2,147,483,647 instead of wrapping.
    CHECK(value_traits<int>::add_difference(2147483637, 50, 0, 1.0f) == 2147483647);
    // -2,147,483,640 + (-50) saturates to -2,147,483,648.
    CHECK(value_traits<int>::add_difference(-2147483640, 0, 50, 1.0f) == std::numeric_limits<int>::min());
    // 10 + (3 - 0) * 0.5 = 11.5 -> 12; 10 + (0 - 3) * 0.5 = 8.5 -> 9.
    CHECK(value_traits<int>::add_difference(10, 3, 0, 0.5f) == 12);
    CHECK(value_traits<int>::add_difference(10, 0, 3, 0.5f) == 9);
    // -10 + (0 - 3) * 0.5 = -11.5 -> -12.
    CHECK(value_traits<int>::add_difference(-10, 0, 3, 0.5f) == -12);
    // int64: (2^53 + 1) + 2 = 2^53 + 3 exactly; (2^53 + 1) + 3 * 0.5 = 2^53 + 2.5 -> 2^53 + 3.
    constexpr std::int64_t big = (std::int64_t{1} << 53) + 1;
    CHECK(value_traits<std::int64_t>::add_difference(big, 2, 0, 1.0f) == 9007199254740995);
    CHECK(value_traits<std::int64_t>::add_difference(big, 3, 0, 0.5f) == 9007199254740995);
    constexpr std::int64_t hi = std::numeric_limits<std::int64_t>::max();
    constexpr std::int64_t lo = std::numeric_limits<std::int64_t>::min();
    CHECK(value_traits<std::int64_t>::add_difference(hi - 1, 10, 0, 1.0f) == hi);
    CHECK(value_traits<std::int64_t>::add_difference(hi - 1, 10, 0, 0.5f) == hi);
    // A difference of the whole range (hi - lo = 2^64 - 1) added to lo gives hi.
    CHECK(value_traits<std::int64_t>::add_difference(lo, hi, lo, 1.0f) == hi);
    CHECK(value_traits<std::int64_t>::add_difference(hi, lo, hi, 1.0f) == lo);
    // Unsigned: 250 + 10 saturates to 255, 5 - 10 to 0.
    CHECK(value_traits<std::uint8_t>::add_difference(250, 10, 0, 1.0f) == 255);
    CHECK(value_traits<std::uint8_t>::add_difference(5, 0, 10, 1.0f) == 0);
    // Integer vectors saturate per component.
    CHECK(value_traits<glm::ivec2>::add_difference(glm::ivec2(2147483637, 1), glm::ivec2(50, 50), glm::ivec2(0, 0),
                                                   1.0f) == glm::ivec2(2147483647, 51));
}

TEST_CASE("int64 tracks sample exactly above 2^53") {
    anim::animation a("a");
    REQUIRE(a.set_length(1.0f));
    constexpr std::int64_t big = (std::int64_t{1} << 53) + 1;  // 9,007,199,254,740,993
    auto constant = a.add_variant_track<std::int64_t>("constant");
    REQUIRE(constant->add_key(0.0f, big));
    REQUIRE(constant->add_key(1.0f, big));
    CHECK(sample_typed<std::int64_t>(constant->track(), 0.5f, 1.0f) == 9007199254740993);
    // (2^53 + 1) + 4 * 0.25 = 2^53 + 2 (through double it would be 2^53).
    auto ramp = a.add_variant_track<std::int64_t>("ramp");
    REQUIRE(ramp->add_key(0.0f, big));
    REQUIRE(ramp->add_key(1.0f, big + 4));
    CHECK(sample_typed<std::int64_t>(ramp->track(), 0.25f, 1.0f) == 9007199254740994);
}
