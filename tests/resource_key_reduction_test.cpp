// Key reduction (docs/compact_clips.md, "Key reduction"): which keys go, the error bound in
// model space, and bad settings refused without change.
#include "io_test_support.hpp"

#include <anim/io/bvh.hpp>
#include <anim/resource/key_reduction.hpp>
#include <anim/core/transform_math.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <vector>

namespace {

struct reduction_joint {
    std::string name;
    std::size_t parent = anim::npos;
    anim::transform rest;
};

// x = t on 31 keys at 30 Hz: a straight line the two end keys reproduce exactly.
void reduction_straight_line(anim::transform_track& track) {
    for (int k = 0; k <= 30; ++k) {
        const float t = static_cast<float>(k) / 30.0f;
        REQUIRE(track.add_position_key(t, glm::vec3(t, 0.0f, 0.0f)));
    }
}

// Model-space position of every joint, and of the points one radius along each of its axes.
std::vector<glm::vec3> reduction_points(const anim::animation& clip, const std::vector<anim::io::skeleton_node>& nodes,
                                        float t, float radius) {
    std::vector<anim::transform> world(nodes.size());
    std::vector<glm::vec3> points;
    for (std::size_t j = 0; j < nodes.size(); ++j) {
        anim::transform local = nodes[j].rest;
        if (const auto* track = clip.find_transform_track(nodes[j].name)) {
            anim::transform_hint hint;
            const anim::transform s = track->sample(t, clip.length(), false, hint);
            if (track->size(anim::channel::position) > 0) local.position = s.position;
            if (track->size(anim::channel::rotation) > 0) local.rotation = s.rotation;
            if (track->size(anim::channel::scale) > 0) local.scale = s.scale;
        }
        world[j] = nodes[j].parent == anim::npos ? local : anim::detail::compose(world[nodes[j].parent], local);
        points.push_back(world[j].position);
        for (int axis = 0; axis < 3; ++axis) {
            glm::vec3 offset(0.0f);
            offset[axis] = radius;
            points.push_back(world[j].position + world[j].rotation * (world[j].scale * offset));
        }
    }
    return points;
}

}  // namespace

TEST_CASE("key reduction: a straight line keeps its two ends, a constant channel one key") {
    anim::animation clip("line");
    REQUIRE(clip.set_length(1.0f));
    auto& track = clip.add_transform_track("Hips", anim::channel::position | anim::channel::rotation);
    reduction_straight_line(track);
    for (int k = 0; k <= 30; ++k)
        REQUIRE(track.add_rotation_key(static_cast<float>(k) / 30.0f, glm::quat(1.0f, 0.0f, 0.0f, 0.0f)));
    const std::vector<reduction_joint> joints{{"Hips", anim::npos, {}}};

    const auto report = anim::reduce_keys(clip, joints);
    REQUIRE(report);
    const auto& reduced = *clip.find_transform_track("Hips");
    REQUIRE(reduced.size(anim::channel::position) == 2);
    CHECK(reduced.position_times()[0] == 0.0f);
    CHECK(reduced.position_times()[1] == 1.0f);
    CHECK(reduced.positions()[1] == glm::vec3(1.0f, 0.0f, 0.0f));
    CHECK(reduced.size(anim::channel::rotation) == 1);
    // 62 keys before (31 + 31), 3 after.
    CHECK(report->keys_before == 62);
    CHECK(report->keys_after == 3);
    REQUIRE(report->tracks.size() == 1);
    CHECK(report->tracks[0].keys_before[0] == 31);
    CHECK(report->tracks[0].keys_after[0] == 2);
    CHECK(report->tracks[0].keys_after[1] == 1);
    CHECK_FALSE(report->tracks[0].unmatched);
    // Sampling between the kept keys gives the line: x(0.4) = 0.4.
    anim::transform_hint hint;
    CHECK(reduced.sample(0.4f, 1.0f, false, hint).position.x == doctest::Approx(0.4f).epsilon(1e-6));
}

TEST_CASE("key reduction: a corner is kept, and a bump stays or goes by the tolerance") {
    // Up from x = 0 to x = 1 at t = 0.5, back down to 0 at t = 1: keys 0, 15 and 30 remain.
    anim::animation corner("corner");
    REQUIRE(corner.set_length(1.0f));
    auto& up_down = corner.add_transform_track("Hips", anim::channel::position);
    for (int k = 0; k <= 30; ++k) {
        const float t = static_cast<float>(k) / 30.0f;
        const float x = k <= 15 ? static_cast<float>(k) / 15.0f : static_cast<float>(30 - k) / 15.0f;
        REQUIRE(up_down.add_position_key(t, glm::vec3(x, 0.0f, 0.0f)));
    }
    const std::vector<reduction_joint> one{{"Hips", anim::npos, {}}};
    REQUIRE(anim::reduce_keys(corner, one));
    const auto kept = corner.find_transform_track("Hips")->position_times();
    REQUIRE(kept.size() == 3);
    CHECK(kept[1] == doctest::Approx(0.5f));

    // One key of a flat line raised by 0.6 mm: with 1 mm for the only animated joint it goes;
    // with a parent that is animated too each joint gets half (0.5 mm), so it must stay.
    const auto bumped = [](float bump) {
        anim::animation clip("bump");
        REQUIRE(clip.set_length(1.0f));
        auto& track = clip.add_transform_track("Leg", anim::channel::position);
        for (int k = 0; k <= 10; ++k)
            REQUIRE(track.add_position_key(static_cast<float>(k) / 10.0f, glm::vec3(0.0f, k == 5 ? bump : 0.0f, 0.0f)));
        return clip;
    };
    anim::animation alone = bumped(0.0006f);
    REQUIRE(anim::reduce_keys(alone, one));  // "Leg" matches no joint: a leaf at the root
    CHECK(alone.find_transform_track("Leg")->size(anim::channel::position) == 1);

    anim::animation chained = bumped(0.0006f);
    auto& hips = chained.add_transform_track("Hips", anim::channel::position);
    REQUIRE(hips.add_position_key(0.0f, glm::vec3(0.0f)));
    REQUIRE(hips.add_position_key(1.0f, glm::vec3(0.0f, 0.0f, 1.0f)));
    const std::vector<reduction_joint> two{{"Hips", anim::npos, {}}, {"Leg", 0, {}}};
    const auto report = anim::reduce_keys(chained, two);
    REQUIRE(report);
    CHECK(report->chain_length == 2);
    // Budget 0.5 mm each. From key 0 the line to key 5 is off by at most 0.6 * 4/5 = 0.48 mm
    // (key 4) and 0.54 - 0.3 = 0.24 mm half-way between keys 4 and 5; to key 6 it misses the
    // raised key by 0.6 mm: key 5 stays. From key 5 the line to key 10 is off by 0.6 * 4/5 =
    // 0.48 mm at key 6 and 0.54 - 0.3 = 0.24 mm half-way between keys 5 and 6: keys 0, 5, 10.
    const auto leg = chained.find_transform_track("Leg")->position_times();
    REQUIRE(leg.size() == 3);
    CHECK(leg[1] == 0.5f);
    CHECK(chained.find_transform_track("Leg")->positions()[1].y == 0.0006f);
}

TEST_CASE("key reduction: a rotation error counts as the distance it moves the skin") {
    // A leaf with radius 0.1 and a 1 mm tolerance may be off by 0.001 / 0.1 = 0.01 rad. One
    // key turned 0.008 rad off a constant rotation goes; 0.02 rad stays.
    const auto turned = [](float angle) {
        anim::animation clip("turn");
        REQUIRE(clip.set_length(1.0f));
        auto& track = clip.add_transform_track("Hand", anim::channel::rotation);
        for (int k = 0; k <= 10; ++k)
            REQUIRE(track.add_rotation_key(static_cast<float>(k) / 10.0f,
                                           glm::angleAxis(k == 5 ? angle : 0.0f, glm::vec3(0.0f, 0.0f, 1.0f))));
        return clip;
    };
    const std::vector<reduction_joint> hand{{"Hand", anim::npos, {}}};
    anim::animation small = turned(0.008f);
    REQUIRE(anim::reduce_keys(small, hand));
    CHECK(small.find_transform_track("Hand")->size(anim::channel::rotation) == 1);
    anim::animation large = turned(0.02f);
    REQUIRE(anim::reduce_keys(large, hand));
    CHECK(large.find_transform_track("Hand")->size(anim::channel::rotation) > 1);

    // With a child 1 unit away the reach is 1 + 0.1: the 0.008 rad key moves the child's skin
    // by 0.0088 > 0.001 (chain of one animated joint), so it must stay.
    anim::animation with_child = turned(0.008f);
    anim::transform child_rest;
    child_rest.position = glm::vec3(1.0f, 0.0f, 0.0f);
    const std::vector<reduction_joint> arm{{"Hand", anim::npos, {}}, {"Finger", 0, child_rest}};
    REQUIRE(anim::reduce_keys(with_child, arm));
    CHECK(with_child.find_transform_track("Hand")->size(anim::channel::rotation) > 1);
}

TEST_CASE("key reduction: bad settings and skeletons are refused and change nothing") {
    anim::animation clip("line");
    REQUIRE(clip.set_length(1.0f));
    reduction_straight_line(clip.add_transform_track("Hips", anim::channel::position));
    const std::vector<reduction_joint> joints{{"Hips", anim::npos, {}}};
    anim::key_reduction_settings nan;
    nan.tolerance = std::nanf("");
    auto r = anim::reduce_keys(clip, joints, nan);
    REQUIRE_FALSE(r);
    CHECK(r.error().message().find("tolerance") != std::string::npos);
    anim::key_reduction_settings negative;
    negative.joint_radius = -1.0f;
    CHECK_FALSE(anim::reduce_keys(clip, joints, negative));
    const std::vector<reduction_joint> cycle{{"Hips", 1, {}}, {"Leg", 0, {}}};
    r = anim::reduce_keys(clip, cycle);
    REQUIRE_FALSE(r);
    CHECK(r.error().message().find("joint 0 ('Hips')") != std::string::npos);
    CHECK(clip.find_transform_track("Hips")->size(anim::channel::position) == 31);
}

#if defined(ANIM_ASSIMP_MODELS_DIR)
TEST_CASE("key reduction: 01_01.bvh reduced within the tolerance everywhere on the skeleton") {
    auto read = anim::io::read_bvh(io_test::models_dir() + "/BVH/01_01.bvh");
    REQUIRE(read);
    const anim::animation original = *read->animations.at(0);
    anim::animation reduced = original;
    // The file is in centimetres-like units (the hips ~ 17 units high): allow 0.1 unit.
    anim::key_reduction_settings settings;
    settings.tolerance = 0.1f;
    settings.joint_radius = 5.0f;
    const auto report = anim::reduce_keys(reduced, read->skeleton.nodes, settings);
    REQUIRE(report);
    MESSAGE("01_01.bvh: ", report->keys_after, " of ", report->keys_before, " keys kept, chain of ",
            report->chain_length);
    CHECK(report->keys_after < report->keys_before);
    // The bound, measured: every joint and every point one radius from it, at 120 samples a
    // second, within the tolerance of the original (float rounding aside).
    float worst = 0.0f;
    const int samples = static_cast<int>(original.length() * 120.0f);
    for (int i = 0; i <= samples; ++i) {
        const float t = original.length() * static_cast<float>(i) / static_cast<float>(samples);
        const auto a = reduction_points(original, read->skeleton.nodes, t, settings.joint_radius);
        const auto b = reduction_points(reduced, read->skeleton.nodes, t, settings.joint_radius);
        for (std::size_t p = 0; p < a.size(); ++p) worst = std::max(worst, glm::length(a[p] - b[p]));
    }
    MESSAGE("largest position error: ", worst);
    CHECK(worst <= settings.tolerance * 1.001f);
}
#endif
