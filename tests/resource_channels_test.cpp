// Per-channel keys of transform tracks and the bulk key paths: each channel samples its own
// segment with its own hint, the bulk setters sort once and are atomic. Expected values are
// worked out by hand next to each check.

#include <anim/resource/animation.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace {

using anim::channel;
using anim::errc;
using anim::interpolation;

const glm::quat identity(1.0f, 0.0f, 0.0f, 0.0f);
const float nan_f = std::numeric_limits<float>::quiet_NaN();

glm::quat about_z(float degrees) { return glm::angleAxis(glm::radians(degrees), glm::vec3(0, 0, 1)); }
bool same_rotation(const glm::quat& a, const glm::quat& b, float tol = 1e-5f) {
    return std::fabs(std::fabs(glm::dot(a, b)) - 1.0f) <= tol;
}
bool near(const glm::vec3& a, const glm::vec3& b, float tol = 1e-5f) {
    return std::fabs(a.x - b.x) <= tol && std::fabs(a.y - b.y) <= tol && std::fabs(a.z - b.z) <= tol;
}
bool mentions(const anim::status& s, const std::string& text) { return s.message().find(text) != std::string::npos; }
template <class T>
std::vector<T> vec(std::span<const T> s) {
    return {s.begin(), s.end()};
}

}  // namespace

TEST_CASE("per-channel keys: every channel interpolates between its own keys") {
    // position (0,(0,0,0)) (1,(2,0,0)); rotation (0,0deg) (0.5,90deg); scale one key (0.25,(3,3,3)).
    anim::transform_track tr("node");
    REQUIRE(tr.add_position_key(0.0f, {0, 0, 0}).ok());
    REQUIRE(tr.add_position_key(1.0f, {2, 0, 0}).ok());
    REQUIRE(tr.add_rotation_key(0.0f, about_z(0.0f)).ok());
    REQUIRE(tr.add_rotation_key(0.5f, about_z(90.0f)).ok());
    REQUIRE(tr.add_scale_key(0.25f, {3, 3, 3}).ok());
    anim::transform_hint hint;
    // t=0.25: position 2*0.25 = 0.5; rotation 90*0.5 = 45 deg; scale its only key.
    anim::transform s = tr.sample(0.25f, 2.0f, false, hint);
    CHECK(near(s.position, {0.5f, 0, 0}));
    CHECK(same_rotation(s.rotation, about_z(45.0f)));
    CHECK(s.scale == glm::vec3(3));
    // t=0.75: position 1.5; rotation holds its last key (0.5) when not looped.
    s = tr.sample(0.75f, 2.0f, false, hint);
    CHECK(near(s.position, {1.5f, 0, 0}));
    CHECK(same_rotation(s.rotation, about_z(90.0f)));
    // Each channel's hint sits on its own key: position segment 0-1 (index 0), rotation past
    // its last key (index 1), scale on its single key.
    CHECK(hint.position.index == 0);
    CHECK(hint.rotation.index == 1);
    CHECK(hint.scale.index == 0);
}

TEST_CASE("per-channel keys: the looped wrap runs from each channel's last key to its first") {
    // length 2. position (0.5,(10,0,0)) (1.5,(20,0,0)): wrap 1.5 -> 2 -> 0.5, 1 s.
    // rotation (0,0deg) (1,90deg): wrap 1 -> 2 -> 0, duration 2-1+0 = 1 s.
    anim::transform_track tr("node", channel::position | channel::rotation);
    REQUIRE(tr.add_position_key(0.5f, {10, 0, 0}).ok());
    REQUIRE(tr.add_position_key(1.5f, {20, 0, 0}).ok());
    REQUIRE(tr.add_rotation_key(0.0f, about_z(0.0f)).ok());
    REQUIRE(tr.add_rotation_key(1.0f, about_z(90.0f)).ok());
    anim::transform_hint hint;
    // t=1.75: position elapsed 0.25 of 1 -> 20 - 10*0.25 = 17.5; rotation elapsed 0.75 of 1
    // -> 90 - 90*0.75 = 22.5 deg.
    anim::transform s = tr.sample(1.75f, 2.0f, true, hint);
    CHECK(near(s.position, {17.5f, 0, 0}));
    CHECK(same_rotation(s.rotation, about_z(22.5f)));
    // t=0.25: position before its first key, elapsed 0.25 + 0.5 = 0.75 -> 12.5; rotation in
    // its ordinary segment: 22.5 deg.
    s = tr.sample(0.25f, 2.0f, true, hint);
    CHECK(near(s.position, {12.5f, 0, 0}));
    CHECK(same_rotation(s.rotation, about_z(22.5f)));
    // Not looped: position holds its first key before it, rotation holds its last after it.
    s = tr.sample(0.25f, 2.0f, false, hint);
    CHECK(near(s.position, {10, 0, 0}));
    s = tr.sample(1.75f, 2.0f, false, hint);
    CHECK(same_rotation(s.rotation, about_z(90.0f)));
    // Scale is not in the mask and has no keys: untouched.
    CHECK(s.scale == glm::vec3(1));
}

TEST_CASE("per-channel keys: forward playback keeps each hint moving by at most a key") {
    // position keys every 0.1 s, rotation keys every 0.5 s, over 2 s; step 1/60 s.
    anim::transform_track tr("node");
    for (int i = 0; i <= 20; ++i)
        REQUIRE(tr.add_position_key(0.1f * static_cast<float>(i), {static_cast<float>(i), 0, 0}).ok());
    for (int i = 0; i <= 4; ++i)
        REQUIRE(tr.add_rotation_key(0.5f * static_cast<float>(i), about_z(10.0f * static_cast<float>(i))).ok());
    anim::transform_hint hint;
    std::uint32_t last_p = 0, last_r = 0;
    for (int frame = 0; frame <= 120; ++frame) {
        const float t = static_cast<float>(frame) / 60.0f;
        CAPTURE(t);
        anim::transform fresh_out, hinted_out;
        anim::transform_hint fresh;
        tr.sample(t, 2.0f, false, hint, hinted_out);
        tr.sample(t, 2.0f, false, fresh, fresh_out);
        CHECK(hinted_out == fresh_out);  // the hint never changes the result
        // A 1/60 s step crosses at most one 0.1 s key and at most one 0.5 s key.
        CHECK(hint.position.index - last_p <= 1);
        CHECK(hint.rotation.index - last_r <= 1);
        last_p = hint.position.index;
        last_r = hint.rotation.index;
        // Each hint is its own channel's last key at or before t.
        const auto last_at_or_before = [t](std::span<const float> times) {
            std::uint32_t k = 0;
            for (std::uint32_t i = 0; i < times.size(); ++i)
                if (times[i] <= t) k = i;
            return k;
        };
        CHECK(hint.position.index == last_at_or_before(tr.position_times()));
        CHECK(hint.rotation.index == last_at_or_before(tr.rotation_times()));
    }
}

TEST_CASE("per-channel interpolation modes and tension-spline tangents per channel") {
    anim::transform_track tr("node");
    // Position: tension spline on keys x = 0,2,3,1 at t = 0,1,3,4 (tension 0.5, open).
    // At t=2 (segment 1-3, s=0.5): m1 = 0.5*(3-0) = 1.5, m2 = 0.5*(1-2) = -0.5,
    //   x = 0.5*2 + 0.125*1.5 + 0.5*3 - 0.125*(-0.5) = 1 + 0.1875 + 1.5 + 0.0625 = 2.75.
    const float xs[] = {0, 2, 3, 1};
    const float ts[] = {0, 1, 3, 4};
    for (int i = 0; i < 4; ++i) REQUIRE(tr.add_position_key(ts[i], {xs[i], 0, 0}).ok());
    // Rotation: two keys at other times, linear: at t=2, 0 -> 80 deg over 0..4: 40 deg.
    REQUIRE(tr.add_rotation_key(0.0f, about_z(0.0f)).ok());
    REQUIRE(tr.add_rotation_key(4.0f, about_z(80.0f)).ok());
    // Scale: cubic with per-second tangents: (0,1,out 1) (2,1): dt 2, s=0.5 -> 1 + 0.125*2*1 = 1.25.
    REQUIRE(tr.add_scale_key(0.0f, glm::vec3(1), glm::vec3(0), glm::vec3(1)).ok());
    REQUIRE(tr.add_scale_key(2.0f, glm::vec3(1), glm::vec3(0), glm::vec3(0)).ok());
    tr.set_interpolation(channel::position, interpolation::tension_spline);
    tr.set_interpolation(channel::scale, interpolation::cubic);
    anim::transform_hint hint;
    anim::transform s = tr.sample(2.0f, 4.0f, false, hint);
    CHECK(s.position.x == doctest::Approx(2.75f));
    CHECK(same_rotation(s.rotation, about_z(40.0f)));
    s = tr.sample(1.0f, 4.0f, false, hint);
    CHECK(s.scale.x == doctest::Approx(1.25f));
    // Switching only the position channel to linear: t=2 -> 2 + (3-2)*0.5 = 2.5; scale stays cubic.
    tr.set_interpolation(channel::position, interpolation::linear);
    CHECK(tr.sample(2.0f, 4.0f, false, hint).position.x == doctest::Approx(2.5f));
    CHECK(tr.sample(1.0f, 4.0f, false, hint).scale.x == doctest::Approx(1.25f));
}

TEST_CASE("per-channel adders validate and name the channel and key; nothing changes on error") {
    anim::transform_track tr("arm");
    REQUIRE(tr.add_rotation_key(0.0f, identity).ok());
    const auto s = tr.add_rotation_key(0.5f, glm::quat(0, 0, 0, 0));
    CHECK(s.code() == errc::invalid_argument);
    CHECK(mentions(s, "transform track 'arm': rotation key #1 (time 0.500000) has a zero rotation quaternion"));
    CHECK(tr.size(channel::rotation) == 1);
    const auto p = tr.add_position_key(nan_f, {0, 0, 0});
    CHECK(p.code() == errc::non_finite);
    CHECK(mentions(p, "position key #0 has a non-finite time"));
    const auto t = tr.add_scale_key(0.0f, glm::vec3(1), glm::vec3(nan_f), glm::vec3(0));
    CHECK(t.code() == errc::non_finite);
    CHECK(mentions(t, "scale key #0 (time 0.000000) has a non-finite tangent"));
    CHECK(tr.size(channel::position) == 0);
    CHECK(tr.size(channel::scale) == 0);
    CHECK_FALSE(tr.has_tangents());
}

TEST_CASE("bulk: 100,000 position keys in reverse time order end sorted, values with their times") {
    constexpr std::size_t n = 100000;
    std::vector<float> times(n);
    std::vector<glm::vec3> values(n);
    for (std::size_t i = 0; i < n; ++i) {
        const float k = static_cast<float>(n - 1 - i);  // n-1, n-2, ..., 0
        times[i] = k * 0.01f;
        values[i] = {k, 0, 0};
    }
    anim::transform_track tr("long");
    REQUIRE(tr.set_position_keys(times, values).ok());
    REQUIRE(tr.size(channel::position) == n);
    const auto t = tr.position_times();
    const auto v = tr.positions();
    bool sorted = true, matched = true;
    for (std::size_t i = 0; i < n; ++i) {
        if (i > 0 && !(t[i - 1] <= t[i])) sorted = false;
        if (v[i].x != static_cast<float>(i) || t[i] != static_cast<float>(i) * 0.01f) matched = false;
    }
    CHECK(sorted);
    CHECK(matched);
    // Sampling works on the result: halfway between keys 500 and 501.
    anim::transform_hint hint;
    CHECK(tr.sample(5.005f, 1000.0f, false, hint).position.x == doctest::Approx(500.5f).epsilon(1e-4));
    // The same for rotations and scales.
    std::vector<glm::quat> rotations(n, identity);
    REQUIRE(tr.set_rotation_keys(times, rotations).ok());
    REQUIRE(tr.set_scale_keys(times, values).ok());
    CHECK(tr.rotation_times()[n - 1] == times[0]);
    CHECK(tr.scales()[n - 1].x == static_cast<float>(n - 1));
}

TEST_CASE("bulk: stable for equal times, tangents follow their keys, rotations normalised") {
    anim::transform_track tr("node");
    const std::vector<float> times = {1.0f, 0.0f, 1.0f, 0.5f};
    const std::vector<glm::vec3> values = {{10, 0, 0}, {0, 0, 0}, {11, 0, 0}, {5, 0, 0}};
    const std::vector<glm::vec3> outs = {{1, 0, 0}, {2, 0, 0}, {3, 0, 0}, {4, 0, 0}};
    REQUIRE(tr.set_position_keys(times, values, {}, outs).ok());
    CHECK(vec(tr.position_times()) == std::vector<float>{0.0f, 0.5f, 1.0f, 1.0f});
    std::vector<float> xs, out_x, in_x;
    for (const auto& p : tr.positions()) xs.push_back(p.x);
    for (const auto& p : tr.position_keys().out_tangents) out_x.push_back(p.x);
    for (const auto& p : tr.position_keys().in_tangents) in_x.push_back(p.x);
    CHECK(xs == std::vector<float>{0, 5, 10, 11});  // 10 before 11: input order kept at t=1
    CHECK(out_x == std::vector<float>{2, 4, 1, 3});
    CHECK(in_x == std::vector<float>{0, 0, 0, 0});  // absent in-tangents are zeros

    const std::vector<float> rt = {1.0f, 0.0f};
    const std::vector<glm::quat> rq = {glm::quat(0, 0, 0, 4), glm::quat(2, 0, 0, 0)};
    REQUIRE(tr.set_rotation_keys(rt, rq).ok());
    CHECK(tr.rotations()[0] == identity);
    CHECK(tr.rotations()[1] == glm::quat(0, 0, 0, 1));
    CHECK_FALSE(tr.has_tangents(channel::rotation));

    // Replacing keys drops the old ones and the old tangents.
    REQUIRE(tr.set_position_keys(std::vector<float>{2.0f}, std::vector<glm::vec3>{{7, 7, 7}}).ok());
    CHECK(vec(tr.position_times()) == std::vector<float>{2.0f});
    CHECK_FALSE(tr.has_tangents(channel::position));
    // The mode set before survives a bulk replace.
    tr.set_interpolation(channel::scale, interpolation::step);
    REQUIRE(tr.set_scale_keys(std::vector<float>{0.0f}, std::vector<glm::vec3>{glm::vec3(1)}).ok());
    CHECK(tr.mode(channel::scale) == interpolation::step);
}

TEST_CASE("bulk: an error in the middle leaves the channel unchanged and names the input key") {
    anim::transform_track tr("spine");
    REQUIRE(tr.add_position_key(0.0f, {1, 2, 3}).ok());
    REQUIRE(tr.add_position_key(1.0f, {4, 5, 6}, {1, 0, 0}, {0, 1, 0}).ok());
    const auto times_before = vec(tr.position_times());
    const auto values_before = vec(tr.positions());
    const auto outs_before = vec(tr.position_keys().out_tangents);
    const auto unchanged = [&] {
        CHECK(vec(tr.position_times()) == times_before);
        CHECK(vec(tr.positions()) == values_before);
        CHECK(vec(tr.position_keys().out_tangents) == outs_before);
    };

    std::vector<float> times(1000);
    std::vector<glm::vec3> values(1000);
    for (std::size_t i = 0; i < times.size(); ++i) times[i] = 10.0f - 0.01f * static_cast<float>(i);
    SUBCASE("non-finite value") {
        values[500].y = nan_f;
        const auto s = tr.set_position_keys(times, values);
        CHECK(s.code() == errc::non_finite);
        CHECK(mentions(s, "transform track 'spine': position key #500 (time 5.000000) has a non-finite position"));
        unchanged();
    }
    SUBCASE("non-finite time") {
        times[999] = nan_f;
        const auto s = tr.set_position_keys(times, values);
        CHECK(s.code() == errc::non_finite);
        CHECK(mentions(s, "position key #999 has a non-finite time"));
        unchanged();
    }
    SUBCASE("non-finite tangent") {
        std::vector<glm::vec3> ins(1000);
        ins[3].z = std::numeric_limits<float>::infinity();
        const auto s = tr.set_position_keys(times, values, ins);
        CHECK(s.code() == errc::non_finite);
        CHECK(mentions(s, "position key #3"));
        CHECK(mentions(s, "non-finite tangent"));
        unchanged();
    }
    SUBCASE("mismatched lengths") {
        values.pop_back();
        const auto s = tr.set_position_keys(times, values);
        CHECK(s.code() == errc::invalid_argument);
        CHECK(mentions(s, "transform track 'spine': position keys: 1000 times, 999 values"));
        unchanged();
        std::vector<glm::vec3> short_tangents(10);
        values.emplace_back();
        CHECK(tr.set_position_keys(times, values, short_tangents).code() == errc::invalid_argument);
        unchanged();
    }
    SUBCASE("zero rotation in the middle of a rotation bulk") {
        REQUIRE(tr.add_rotation_key(0.0f, about_z(30.0f)).ok());
        const glm::quat stored = tr.rotations()[0];
        std::vector<glm::quat> rotations(1000, identity);
        rotations[700] = glm::quat(0, 0, 0, 0);
        const auto s = tr.set_rotation_keys(times, rotations);
        CHECK(s.code() == errc::invalid_argument);
        CHECK(mentions(s, "rotation key #700"));
        CHECK(mentions(s, "zero rotation"));
        REQUIRE(tr.size(channel::rotation) == 1);
        CHECK(tr.rotations()[0] == stored);
        unchanged();
    }
}

TEST_CASE("variant bulk set_keys: any order in, sorted once, atomic") {
    anim::animation a("a");
    REQUIRE(a.set_length(1000.0f).ok());
    auto f = a.add_variant_track<float>("@/Variables/Speed");
    REQUIRE(f.ok());
    constexpr std::size_t n = 100000;
    std::vector<float> times(n), values(n);
    for (std::size_t i = 0; i < n; ++i) {
        times[i] = static_cast<float>(n - 1 - i) * 0.01f;
        values[i] = static_cast<float>(n - 1 - i);
    }
    REQUIRE(f->set_keys(times, values).ok());
    const auto& track = f->track();
    REQUIRE(track.size() == n);
    bool ok = true;
    for (std::size_t i = 0; i < n; ++i)
        if (track.times()[i] != static_cast<float>(i) * 0.01f || track.values<float>()[i] != static_cast<float>(i))
            ok = false;
    CHECK(ok);

    // Error in the middle: nothing changes.
    values[n / 2] = nan_f;
    const auto s = f->set_keys(std::span<const float>(times).first(n), std::span<const float>(values));
    CHECK(s.code() == errc::non_finite);
    CHECK(mentions(s, "variant track '@/Variables/Speed': key #50000"));
    CHECK(track.size() == n);
    CHECK(track.values<float>()[n / 2] == static_cast<float>(n / 2));

    // Equal times keep input order; tangents follow; the wrong type is a type mismatch.
    auto v = a.add_variant_track<glm::vec3>("v", interpolation::cubic);
    REQUIRE(v.ok());
    const std::vector<float> vt = {1.0f, 0.0f, 1.0f};
    const std::vector<glm::vec3> vv = {{1, 0, 0}, {0, 0, 0}, {2, 0, 0}};
    const std::vector<glm::vec3> vout = {{10, 0, 0}, {20, 0, 0}, {30, 0, 0}};
    REQUIRE(v->set_keys(vt, vv, {}, vout).ok());
    CHECK(v->track().values<glm::vec3>()[1].x == 1.0f);
    CHECK(v->track().values<glm::vec3>()[2].x == 2.0f);
    anim::frame_hint hint;
    // Cubic segment 0 -> 1 s, key 0 out tangent 20: s=0.5 -> 0.5*0 + 0.125*1*20 + 0.5*1 + 0 = 3.
    CHECK(v->track().sample_as<glm::vec3>(0.5f, 2.0f, false, hint).x == doctest::Approx(3.0f));
    const auto mismatch = v->track().set_keys<float>(vt, std::vector<float>{1, 2, 3});
    CHECK(mismatch.code() == errc::type_mismatch);
    CHECK(v->track().size() == 3);

    // Strings and bools go through the same path.
    auto str = a.add_variant_track<std::string>("s");
    REQUIRE(str.ok());
    const std::vector<std::string> words = {"b", "a"};
    REQUIRE(str->set_keys(std::vector<float>{1.0f, 0.0f}, words).ok());
    CHECK(std::get<std::string>(str->track().value(0)) == "a");
    auto b = a.add_variant_track<bool>("b");
    REQUIRE(b.ok());
    const bool flags[] = {true, false};
    REQUIRE(b->set_keys(std::vector<float>{1.0f, 0.0f}, std::span<const bool>(flags)).ok());
    CHECK(b->track().values<bool>()[0] == false);
    CHECK(b->track().values<bool>()[1] == true);
}
