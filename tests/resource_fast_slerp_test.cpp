// The accuracy contract of fast_slerp, the default rotation interpolation: within 0.05
// degrees of exact slerp for any pair of unit quaternions and any factor in [0, 1]. The
// reference is slerp evaluated in double precision; the error is the angle of the rotation
// between the two results.

#include <anim/resource/fast_slerp.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <random>

namespace {

struct dquat {
    double w, x, y, z;
};

dquat to_d(const glm::quat& q) { return {q.w, q.x, q.y, q.z}; }
double dot(const dquat& a, const dquat& b) { return a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z; }
dquat normalised(const dquat& q) {
    const double n = std::sqrt(dot(q, q));
    return {q.w / n, q.x / n, q.y / n, q.z / n};
}

/// Exact shortest-path slerp in double: sin((1-t) th) a + sin(t th) b over sin th.
dquat exact_slerp(dquat a, dquat b, double t) {
    a = normalised(a);
    b = normalised(b);
    double d = dot(a, b);
    if (d < 0) {
        b = {-b.w, -b.x, -b.y, -b.z};
        d = -d;
    }
    if (d > 1.0 - 1e-15) return a;
    const double th = std::acos(d);
    const double wa = std::sin((1 - t) * th) / std::sin(th), wb = std::sin(t * th) / std::sin(th);
    return {wa * a.w + wb * b.w, wa * a.x + wb * b.x, wa * a.y + wb * b.y, wa * a.z + wb * b.z};
}

/// Angle in degrees of the rotation taking q to p (q and -q are the same rotation).
double rotation_error_degrees(const dquat& p, const dquat& q) {
    // Relative rotation r = conj(q) * p; its angle is 2 atan2(|r.xyz|, |r.w|), accurate for
    // tiny angles where acos of the dot product is not.
    const dquat r = {q.w * p.w + q.x * p.x + q.y * p.y + q.z * p.z, q.w * p.x - q.x * p.w - q.y * p.z + q.z * p.y,
                     q.w * p.y + q.x * p.z - q.y * p.w - q.z * p.x, q.w * p.z - q.x * p.y + q.y * p.x - q.z * p.w};
    const double v = std::sqrt(r.x * r.x + r.y * r.y + r.z * r.z);
    return 2.0 * std::atan2(v, std::fabs(r.w)) * 180.0 / 3.14159265358979323846;
}

glm::quat random_unit(std::mt19937& rng) {
    std::normal_distribution<float> n(0.0f, 1.0f);
    return glm::normalize(glm::quat(n(rng), n(rng), n(rng), n(rng)));
}

/// A unit quaternion at quaternion-space angle `half` (radians) from a, in a random direction.
glm::quat at_angle(const glm::quat& a, double half, std::mt19937& rng) {
    // Gram-Schmidt a random quaternion against a, then rotate a towards it by `half`.
    glm::quat p = random_unit(rng);
    p = glm::normalize(p - a * glm::dot(a, p));
    return glm::normalize(a * static_cast<float>(std::cos(half)) + p * static_cast<float>(std::sin(half)));
}

double max_error(const glm::quat& a, const glm::quat& b, int steps) {
    double worst = 0.0;
    for (int i = 0; i <= steps; ++i) {
        const float t = static_cast<float>(i) / static_cast<float>(steps);
        const double e = rotation_error_degrees(to_d(anim::fast_slerp(a, b, t)), exact_slerp(to_d(a), to_d(b), t));
        if (e > worst) worst = e;
    }
    return worst;
}

}  // namespace

TEST_CASE("fast_slerp: ends, midpoint and unit length") {
    const glm::quat a = glm::angleAxis(0.3f, glm::normalize(glm::vec3(1, 2, 3)));
    const glm::quat b = glm::angleAxis(2.9f, glm::normalize(glm::vec3(-1, 0, 2)));
    CHECK(rotation_error_degrees(to_d(anim::fast_slerp(a, b, 0.0f)), to_d(a)) < 1e-4);
    CHECK(rotation_error_degrees(to_d(anim::fast_slerp(a, b, 1.0f)), to_d(b)) < 1e-4);
    // t = 1/2 needs no correction: nlerp's midpoint is slerp's.
    CHECK(rotation_error_degrees(to_d(anim::fast_slerp(a, b, 0.5f)), exact_slerp(to_d(a), to_d(b), 0.5)) < 1e-4);
    // Shortest path: b and -b give the same curve.
    for (float t : {0.1f, 0.37f, 0.8f})
        CHECK(rotation_error_degrees(to_d(anim::fast_slerp(a, b, t)), to_d(anim::fast_slerp(a, -b, t))) < 1e-4);
    CHECK(glm::length(anim::fast_slerp(a, b, 0.3f)) == doctest::Approx(1.0f).epsilon(1e-6));
}

TEST_CASE("fast_slerp: the plain nlerp used for close keys stays within the bound at its threshold") {
    // Below a quaternion-space angle of acos(0.995) (5.73 degrees) fast_slerp skips its
    // correction; plain nlerp's error grows with the angle, so the threshold is the worst case:
    // sweep angles just below and above it, densely in the factor.
    std::mt19937 rng(7);
    double worst = 0.0;
    const double threshold = std::acos(0.995);
    for (int i = -50; i <= 50; ++i) {
        const double half = threshold * (1.0 + static_cast<double>(i) * 1e-3);
        const glm::quat a = random_unit(rng);
        worst = std::max(worst, max_error(a, at_angle(a, half, rng), 512));
    }
    MESSAGE("fast_slerp max error around the nlerp threshold: " << worst << " degrees");
    CHECK(worst <= anim::fast_slerp_max_error_degrees);
    CHECK(worst > 0.0005);  // plain nlerp's own error there (0.0018 degrees), so the sweep hit it
}

TEST_CASE("fast_slerp: within the documented bound of exact slerp for any pair and factor") {
    std::mt19937 rng(20261214);
    double worst = 0.0;
    // Every quaternion-space angle from 0 to 90 degrees (rotations 0..180 degrees apart,
    // after the shortest-path flip), densely near the widest (near-opposite rotations).
    for (int i = 0; i <= 900; ++i) {
        const double half = (3.14159265358979323846 / 2.0) * static_cast<double>(i) / 900.0;
        const glm::quat a = random_unit(rng);
        const glm::quat b = at_angle(a, half, rng);
        worst = std::max(worst, max_error(a, b, 256));
        worst = std::max(worst, max_error(a, -b, 64));  // the other hemisphere
    }
    // Random pairs and random factors.
    std::uniform_real_distribution<float> f(0.0f, 1.0f);
    for (int i = 0; i < 20000; ++i) {
        const glm::quat a = random_unit(rng), b = random_unit(rng);
        const float t = f(rng);
        worst =
            std::max(worst, rotation_error_degrees(to_d(anim::fast_slerp(a, b, t)), exact_slerp(to_d(a), to_d(b), t)));
    }
    // Exactly opposite rotations (180 degrees apart, dot 0) and identical ones.
    const glm::quat id(1, 0, 0, 0), half_turn(0, 0, 0, 1);
    worst = std::max(worst, max_error(id, half_turn, 1024));
    worst = std::max(worst, max_error(half_turn, half_turn, 16));
    MESSAGE("fast_slerp max error against exact slerp: " << worst << " degrees");
    CHECK(worst <= anim::fast_slerp_max_error_degrees);
    CHECK(worst <= 0.05);  // the accuracy contract
}

TEST_CASE("fast_slerp: the SIMD form agrees with the scalar fallback, which keeps the bound too") {
    // On x86-64 fast_slerp runs on SSE2; other targets use detail::fast_slerp_scalar. Both
    // do the same arithmetic, summed in another order, so they agree to a few float ulps.
    std::mt19937 rng(151);
    std::uniform_real_distribution<float> f(0.0f, 1.0f);
    float worst_difference = 0.0f;
    double worst_error = 0.0;
    for (int i = 0; i < 20000; ++i) {
        const glm::quat a = random_unit(rng);
        const glm::quat b = i % 2 ? random_unit(rng) : at_angle(a, 0.1 * f(rng), rng);  // also close keys
        const float t = f(rng);
        const glm::quat v = anim::fast_slerp(a, b, t), s = anim::detail::fast_slerp_scalar(a, b, t);
        for (int c = 0; c < 4; ++c) worst_difference = std::max(worst_difference, std::fabs(v[c] - s[c]));
        worst_error = std::max(worst_error, rotation_error_degrees(to_d(s), exact_slerp(to_d(a), to_d(b), t)));
    }
    CHECK(worst_difference < 1e-6f);
    CHECK(worst_error <= anim::fast_slerp_max_error_degrees);
}

#include <anim/policies/blending.hpp>
#include <anim/resource/animation.hpp>

TEST_CASE("exact slerp stays selectable: interpolation::linear_exact and exact_rotation_blending") {
    const glm::quat a = glm::angleAxis(0.2f, glm::vec3(0, 0, 1));
    const glm::quat b = glm::angleAxis(2.7f, glm::normalize(glm::vec3(1, 1, 0)));
    // Blending: the default uses fast_slerp, the exact policy uses slerp_shortest.
    glm::quat fast = a, exact = a;
    anim::default_blending::lerp(fast, b, 0.3f, false, anim::rotation_tag{});
    anim::exact_rotation_blending::lerp(exact, b, 0.3f, false, anim::rotation_tag{});
    CHECK(fast == anim::fast_slerp(a, b, 0.3f));
    CHECK(exact == anim::slerp_shortest(a, b, 0.3f));
    // Non-rotation values blend as with the default.
    glm::vec3 v(0), w(0);
    anim::exact_rotation_blending::lerp(v, glm::vec3(2), 0.25f, false, anim::position_tag{});
    anim::default_blending::lerp(w, glm::vec3(2), 0.25f, false, anim::position_tag{});
    CHECK(v == w);
    // Additive: exact = normalize(slerp(identity, sample * inverse(reference), w) * base).
    glm::quat base = a;
    anim::exact_rotation_blending::add(base, b, glm::quat(1, 0, 0, 0), 0.5f, anim::rotation_tag{});
    CHECK(base == glm::normalize(anim::slerp_shortest(glm::quat(1, 0, 0, 0), b, 0.5f) * a));

    // Sampling: a quat variant track in linear_exact samples slerp_shortest; other types
    // treat linear_exact as linear.
    anim::animation anim_("a");
    REQUIRE(anim_.set_length(1.0f).ok());
    auto q = anim_.add_variant_track<glm::quat>("q", anim::interpolation::linear_exact);
    REQUIRE(q.ok());
    REQUIRE(q->add_key(0.0f, a).ok());
    REQUIRE(q->add_key(1.0f, b).ok());
    anim::frame_hint hint;
    const glm::quat stored_a = q->track().values<glm::quat>()[0], stored_b = q->track().values<glm::quat>()[1];
    CHECK(q->track().sample_as<glm::quat>(0.3f, 1.0f, false, hint) == anim::slerp_shortest(stored_a, stored_b, 0.3f));
    q->track().set_interpolation(anim::interpolation::linear);
    CHECK(q->track().sample_as<glm::quat>(0.3f, 1.0f, false, hint) == anim::fast_slerp(stored_a, stored_b, 0.3f));
    auto f = anim_.add_variant_track<float>("f", anim::interpolation::linear_exact);
    REQUIRE(f.ok());
    CHECK(f->track().effective_mode() == anim::interpolation::linear);
    CHECK(std::string(anim::to_string(anim::interpolation::linear_exact)) == "linear_exact");
}
