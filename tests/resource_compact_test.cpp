// Compact clips (docs/compact_clips.md, "Quantised storage", "Sampling", "Binary form"):
// hand-worked quantisation, frame-index times, the model-space bound on 01_01.bvh, bytes,
// no allocation in sample(), the binary form's round trip and refusals.
#include "../benchmarks/crowd_data.hpp"
#include "allocation_counter.hpp"
#include "io_test_support.hpp"

#include <anim/core/transform_math.hpp>
#include <anim/io/bvh.hpp>
#include <anim/io/compact.hpp>
#include <anim/resource/compact/compact_build.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace {

struct compact_joint {
    std::string name;
    std::size_t parent = anim::npos;
    anim::transform rest;
};

// "line": x = t on 31 keys at 30 Hz and a constant identity rotation on "Hips".
anim::animation compact_line() {
    anim::animation clip("line");
    REQUIRE(clip.set_length(1.0f));
    auto& track = clip.add_transform_track("Hips", anim::channel::position | anim::channel::rotation);
    for (int k = 0; k <= 30; ++k) {
        const float t = static_cast<float>(k) / 30.0f;
        REQUIRE(track.add_position_key(t, glm::vec3(t, 0.0f, 0.0f)));
        REQUIRE(track.add_rotation_key(t, glm::quat(1.0f, 0.0f, 0.0f, 0.0f)));
    }
    return clip;
}

const std::vector<compact_joint>& compact_hips() {
    static const std::vector<compact_joint> joints{{"Hips", anim::npos, {}}};
    return joints;
}

// Model-space points (each joint and one radius along each of its axes) from local poses.
std::vector<glm::vec3> compact_points(const std::vector<anim::io::skeleton_node>& nodes,
                                      const std::vector<anim::transform>& local, float radius) {
    std::vector<anim::transform> world(nodes.size());
    std::vector<glm::vec3> points;
    for (std::size_t j = 0; j < nodes.size(); ++j) {
        world[j] = nodes[j].parent == anim::npos ? local[j] : anim::detail::compose(world[nodes[j].parent], local[j]);
        points.push_back(world[j].position);
        for (int axis = 0; axis < 3; ++axis) {
            glm::vec3 offset(0.0f);
            offset[axis] = radius;
            points.push_back(world[j].position + world[j].rotation * (world[j].scale * offset));
        }
    }
    return points;
}

struct compact_error {
    float max = 0.0f;
    double mean = 0.0;
};

// The largest and mean model-space distance between `original` and `compact` over `nodes`
// (every joint and its three radius points), at 240 samples a second (on every key of a 120 Hz
// clip and half-way between, as benchmarks/compact_bench.cpp measures); a joint without a track
// or channel stays at its rest pose in both.
compact_error compact_measure(const anim::animation& original, const anim::compact_animation& compact,
                              const std::vector<anim::io::skeleton_node>& nodes, float radius) {
    std::vector<anim::transform> local(nodes.size()), packed(nodes.size());
    std::vector<anim::transform> sampled(compact.track_count());
    auto context = compact.make_context();
    compact_error e;
    std::size_t count = 0;
    const int samples = std::max(1, static_cast<int>(std::lround(original.length() * 240.0f)));
    for (int i = 0; i <= samples; ++i) {
        const float t = original.length() * static_cast<float>(i) / static_cast<float>(samples);
        REQUIRE(compact.sample(t, context, sampled));
        for (std::size_t j = 0; j < nodes.size(); ++j) {
            local[j] = packed[j] = nodes[j].rest;
            if (const auto* track = original.find_transform_track(nodes[j].name)) {
                anim::transform_hint hint;
                track->sample(t, original.length(), false, hint, local[j]);
            }
            const std::size_t c = compact.find_track(nodes[j].name);
            if (c != anim::npos) {
                const anim::compact_track& ct = compact.track(c);
                if (ct.position.count > 0) packed[j].position = sampled[c].position;
                if (ct.rotation.count > 0) packed[j].rotation = sampled[c].rotation;
                if (ct.scale.count > 0) packed[j].scale = sampled[c].scale;
            }
        }
        const auto a = compact_points(nodes, local, radius);
        const auto b = compact_points(nodes, packed, radius);
        for (std::size_t p = 0; p < a.size(); ++p) {
            const float d = glm::length(a[p] - b[p]);
            e.max = std::max(e.max, d);
            e.mean += static_cast<double>(d);
            ++count;
        }
    }
    e.mean /= static_cast<double>(count);
    return e;
}

}  // namespace

TEST_CASE("compact: 16-bit vectors quantise against the range, within half a step") {
    // Range [-2, 6]: extent 8, step 8 / 65535 = 1.2207e-4. 1.0 sits at (1 + 2) / 8 * 65535 =
    // 24575.625 steps: code 24576, decoding to -2 + 24576 * 8 / 65535 = -2 + 3 + 3 / 65535 =
    // 1.0000458, off by 0.375 steps = 4.58e-5 <= step / 2 = 6.1e-5. The ends are exact:
    // -2 -> 0, 6 -> 65535.
    const std::uint16_t code = anim::compact::encode_unit(1.0f, -2.0f, 8.0f, 65535);
    CHECK(code == 24576);
    const float back = anim::compact::decode_unit(code, -2.0f, 8.0f, 65535);
    CHECK(back == doctest::Approx(1.0000458f).epsilon(1e-6));
    CHECK(std::abs(back - 1.0f) <= 0.5f * 8.0f / 65535.0f);
    CHECK(anim::compact::encode_unit(-2.0f, -2.0f, 8.0f, 65535) == 0);
    CHECK(anim::compact::encode_unit(6.0f, -2.0f, 8.0f, 65535) == 65535);
    CHECK(anim::compact::decode_unit(65535, -2.0f, 8.0f, 65535) == 6.0f);
    // Out of range and NaN land on the ends; an empty range decodes to its minimum.
    CHECK(anim::compact::encode_unit(100.0f, -2.0f, 8.0f, 65535) == 65535);
    CHECK(anim::compact::encode_unit(std::nanf(""), -2.0f, 8.0f, 65535) == 0);
    CHECK(anim::compact::decode_unit(0, 3.0f, 0.0f, 65535) == 3.0f);
}

TEST_CASE("compact: smallest-three rotations in 48 bits, within the worked angle bound") {
    // Identity: the largest component is w (index 3 = binary 11, one bit in words 0 and 1);
    // x, y, z = 0 sit at 0.7071 / 1.4142 * 32766 = 16383 steps: words 16383 + 32768 = 49151,
    // 49151 and 16383, and 0 decodes exactly (32766 is even).
    const auto identity = anim::compact::encode_rotation(glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
    CHECK(identity[0] == 49151);
    CHECK(identity[1] == 49151);
    CHECK(identity[2] == 16383);
    const glm::quat back = anim::compact::decode_rotation(identity.data());
    CHECK(back.w == doctest::Approx(1.0f).epsilon(1e-7));
    CHECK(std::abs(back.x) < 1e-6f);
    // The bound: each stored component is off by at most half a step,
    // e = (1.4142 / 32766) / 2 = 1 / (sqrt2 * 32766) = 2.158e-5. The largest, rebuilt as
    // w = sqrt(1 - a^2 - b^2 - c^2) with w >= 1/2, moves by |a da + b db + c dc| / w <=
    // e * sqrt(3 (1 - w^2)) / w <= 3e. So |q' - q| <= sqrt(3 e^2 + 9 e^2) = 2 sqrt3 e and the
    // rotation angle, twice the 4D angle, is at most 4 sqrt3 e = 1.495e-4 rad (first order).
    const float bound = 4.0f * std::sqrt(3.0f) / (std::sqrt(2.0f) * 32766.0f);
    CHECK(bound == doctest::Approx(1.495e-4f).epsilon(1e-3));
    float worst = 0.0f;
    for (int i = 0; i < 400; ++i) {
        // Axes spread over the sphere, angles over (0, 2 pi), negative w included.
        const float u = static_cast<float>(i) * 0.61803399f;
        const glm::vec3 axis =
            glm::normalize(glm::vec3(std::sin(u * 7.0f), std::cos(u * 3.0f), std::sin(u * 5.0f + 1.0f)));
        const glm::quat q = glm::angleAxis(static_cast<float>(i) * 0.0157f, axis);
        const auto words = anim::compact::encode_rotation(q);
        CHECK((words[2] & 0x8000u) == 0);
        const glm::quat d = anim::compact::decode_rotation(words.data());
        worst = std::max(worst, anim::compact::rotation_error(d, q));
    }
    MESSAGE("largest smallest-three angle error: ", worst, " rad, bound ", bound);
    CHECK(worst <= bound);
    // Any three words decode to a unit quaternion (all 15-bit codes at the top: the sum of
    // squares 1.5 exceeds 1, the largest becomes 0, then normalised).
    const std::uint16_t damaged[3] = {0xffff, 0xffff, 0x7fff};
    const glm::quat any = anim::compact::decode_rotation(damaged);
    CHECK(glm::dot(any, any) == doctest::Approx(1.0f));
}

TEST_CASE("compact: key times as frame indices, bytes and error bound reported") {
    const anim::animation clip = compact_line();
    anim::compact_settings settings;  // 1 mm, radius 0.1, 30 Hz
    anim::key_reduction_report report;
    const auto compact = anim::make_compact_animation(clip, compact_hips(), settings, &report);
    REQUIRE(compact);
    // The line keeps its two ends (frames 0 and 30), the constant rotation one key (frame 0):
    // two frame lists, so two groups.
    CHECK(report.keys_after == 3);
    const auto& parts = compact->parts();
    REQUIRE(parts.groups.size() == 2);
    const anim::compact_track& hips = compact->track(0);
    REQUIRE(hips.position.group == 0);
    REQUIRE(hips.rotation.group == 1);
    CHECK(hips.scale.group == anim::compact_no_group);
    CHECK(hips.position.count == 2);
    CHECK(hips.rotation.count == 1);
    REQUIRE(parts.frames.size() == 3);
    CHECK(parts.frames[parts.groups[0].first] == 0);
    CHECK(parts.frames[parts.groups[0].first + 1] == 30);
    CHECK(parts.frames[parts.groups[1].first] == 0);
    CHECK(compact->key_count() == 3);
    // 56 header + 4 ("line") + 79 per track + 4 ("Hips") + 8 per group * 2 + 2 per frame * 3
    // + 6 per key * 3 = 56 + 4 + 83 + 16 + 6 + 18 = 183 bytes.
    CHECK(compact->bytes() == 183);
    // Quantisation: x in [0, 1] is exact at both ends and y, z have an empty range, identity
    // decodes exactly: no error, so the reduction had the whole 1 mm.
    CHECK(compact->quantisation_error() == doctest::Approx(0.0f));
    CHECK(compact->error_bound() == doctest::Approx(0.001f));
    // Sampling between the frames: x(0.4) = 0.4 (0 and 1 decode exactly).
    const auto s = compact->sample_track(0, 0.4f);
    REQUIRE(s);
    CHECK(s->position.x == doctest::Approx(0.4f).epsilon(1e-6));
    CHECK(s->rotation.w == doctest::Approx(1.0f));
    // Through sample(), looped at t = 1: the wrap segment from the last key (frame 30)
    // through the length (frame 30) to the first is empty, so the last key holds: x = 1.
    auto context = compact->make_context();
    std::vector<anim::transform> out(1);
    REQUIRE(compact->sample(1.0f, context, out, true));
    CHECK(out[0].position.x == doctest::Approx(1.0f));
    REQUIRE(compact->sample(0.5f, context, out));
    CHECK(out[0].position.x == doctest::Approx(0.5f).epsilon(1e-6));
}

TEST_CASE("compact: channels that keep the same frames share one frame group") {
    // Position x = 2t and a rotation about z of angle t (rad) on keys at frames 0, 15 and 30
    // (30 Hz): both are linear in t (the slerp of a single-axis rotation is linear in its
    // angle), so each keeps its two ends, frames {0, 30}: one group for both channels.
    anim::animation clip("pair");
    REQUIRE(clip.set_length(1.0f));
    auto& track = clip.add_transform_track("Hips", anim::channel::position | anim::channel::rotation);
    for (int k = 0; k <= 2; ++k) {
        const float t = 0.5f * static_cast<float>(k);
        REQUIRE(track.add_position_key(t, glm::vec3(2.0f * t, 0.0f, 0.0f)));
        REQUIRE(track.add_rotation_key(t, glm::angleAxis(t, glm::vec3(0.0f, 0.0f, 1.0f))));
    }
    const auto compact = anim::make_compact_animation(clip, compact_hips());
    REQUIRE(compact);
    REQUIRE(compact->group_count() == 1);
    CHECK(compact->track(0).position.group == 0);
    CHECK(compact->track(0).rotation.group == 0);
    REQUIRE(compact->parts().frames.size() == 2);
    CHECK(compact->parts().frames[0] == 0);
    CHECK(compact->parts().frames[1] == 30);
    // 56 + 4 ("pair") + 79 + 4 ("Hips") + 8 (one group) + 2 * 2 (its frames) + 6 * 4 keys = 179.
    CHECK(compact->bytes() == 179);
    // One search serves both: at t = 0.25 (frame 7.5 of 30, a quarter) x = 0.5 and the
    // angle 0.25 rad, w = cos(0.125) = 0.992198.
    auto context = compact->make_context();
    std::vector<anim::transform> out(1);
    REQUIRE(compact->sample(0.25f, context, out));
    CHECK(out[0].position.x == doctest::Approx(0.5f).epsilon(1e-4));
    CHECK(std::abs(out[0].rotation.w) == doctest::Approx(0.992198f).epsilon(1e-4));
    CHECK(context.cursors[0].a == 0);
    CHECK(context.cursors[0].b == 1);
    CHECK(context.cursors[0].factor == doctest::Approx(0.25f));
    CHECK(context.cursors[0].fresh);  // the first sample decodes
    // A later sample in the same segment reuses the decoded keys: t = 0.5 (frame 15), x = 1.
    REQUIRE(compact->sample(0.5f, context, out));
    CHECK_FALSE(context.cursors[0].fresh);
    CHECK(out[0].position.x == doctest::Approx(1.0f).epsilon(1e-4));
    CHECK(context.cursors[0].factor == doctest::Approx(0.5f));
}

TEST_CASE("compact: the channels of a block of four tracks keep the same frames, within the same bound") {
    // Two root tracks on keys at frames 0, 15 and 30 (30 Hz), one run of the sampling plan and
    // so one block: A's x = 0, 0.5, 1 is a line (alone it keeps frames {0, 30}); B's x = 0, 1,
    // 0 peaks (it keeps all three). Together they keep {0, 15, 30}: one frame group.
    anim::animation clip("ab");
    REQUIRE(clip.set_length(1.0f));
    auto& a = clip.add_transform_track("A", anim::channel::position);
    auto& b = clip.add_transform_track("B", anim::channel::position);
    for (int k = 0; k <= 2; ++k) {
        const float t = 0.5f * static_cast<float>(k);
        REQUIRE(a.add_position_key(t, glm::vec3(t, 0.0f, 0.0f)));
        REQUIRE(b.add_position_key(t, glm::vec3(k == 1 ? 1.0f : 0.0f, 0.0f, 0.0f)));
    }
    const std::vector<compact_joint> joints{{"A", anim::npos, {}}, {"B", anim::npos, {}}};
    anim::compact_settings settings;  // 1 mm
    settings.share_block_frames = false;
    anim::key_reduction_report report;
    const auto apart = anim::make_compact_animation(clip, joints, settings, &report);
    REQUIRE(apart);
    CHECK(report.keys_after == 5);
    REQUIRE(apart->group_count() == 2);
    CHECK(apart->track(0).position.count == 2);
    CHECK(apart->track(1).position.count == 3);
    // 56 + 2 ("ab") + (79 + 1) * 2 + 8 * 2 groups + 2 * 5 frames + 6 * 5 keys = 274 bytes.
    CHECK(apart->bytes() == 274);

    settings.share_block_frames = true;
    const auto shared = anim::make_compact_animation(clip, joints, settings, &report);
    REQUIRE(shared);
    CHECK(report.keys_after == 6);
    CHECK(report.tracks[0].keys_after[0] == 3);
    REQUIRE(shared->group_count() == 1);
    CHECK(shared->track(0).position.group == 0);
    CHECK(shared->track(1).position.group == 0);
    REQUIRE(shared->parts().frames.size() == 3);
    CHECK(shared->parts().frames[1] == 15);
    // 56 + 2 + 160 + 8 * 1 group + 2 * 3 frames + 6 * 6 keys = 268 bytes.
    CHECK(shared->bytes() == 268);
    // The same bound: A's middle key quantises to 32768 / 65535 = 0.5000076 (half a step off),
    // the rest exactly, so the reduction had 1 mm less that.
    CHECK(shared->error_bound() == apart->error_bound());
    CHECK(shared->quantisation_error() == doctest::Approx(0.5f / 65535.0f).epsilon(1e-3));
    // At t = 0.25 (frame 7.5): A's x half-way to its middle key, 0.2500038; B's 0.5.
    const auto sa = shared->sample_track(0, 0.25f);
    const auto sb = shared->sample_track(1, 0.25f);
    REQUIRE(sa);
    REQUIRE(sb);
    CHECK(sa->position.x == doctest::Approx(0.2500038f).epsilon(1e-6));
    CHECK(sb->position.x == doctest::Approx(0.5f).epsilon(1e-6));
    // The block's one group for sample_lanes (compact_context::block_groups): track 0 and 1
    // as one block share group 0; apart, the pair has none, A alone has its own.
    anim::detail::soa_block pair;
    pair.first_track = 0;
    pair.lanes = 2;
    std::vector<std::uint32_t> groups;
    shared->block_groups(&pair, 1, groups);
    REQUIRE(groups.size() == 1);
    CHECK(groups[0] == 0);
    apart->block_groups(&pair, 1, groups);
    CHECK(groups[0] == anim::compact_no_group);
    anim::detail::soa_block first = pair;
    first.lanes = 1;
    apart->block_groups(&first, 1, groups);
    CHECK(groups[0] == apart->track(0).position.group);
}

TEST_CASE("compact: looped sampling wraps from the last frame to the first") {
    // Keys at frames 0 and 15 (x = 0 and 1) of a 30-frame clip at 30 Hz, looped: the wrap
    // segment runs 15 frames from x = 1 back to x = 0, so at frame 20 (t = 2/3) it is a third
    // of the way: x = 1 - 5/15 = 0.6667. Not looped, frame 20 holds the last key: x = 1.
    anim::animation clip("wrap");
    REQUIRE(clip.set_length(1.0f));
    auto& track = clip.add_transform_track("Hips", anim::channel::position);
    REQUIRE(track.add_position_key(0.0f, glm::vec3(0.0f)));
    REQUIRE(track.add_position_key(0.5f, glm::vec3(1.0f, 0.0f, 0.0f)));
    const auto compact = anim::make_compact_animation(clip, compact_hips());
    REQUIRE(compact);
    const auto looped = compact->sample_track(0, 2.0f / 3.0f, true);
    REQUIRE(looped);
    CHECK(looped->position.x == doctest::Approx(2.0f / 3.0f).epsilon(1e-5));
    const auto held = compact->sample_track(0, 2.0f / 3.0f, false);
    REQUIRE(held);
    CHECK(held->position.x == doctest::Approx(1.0f));
    // One context through both modes (found by compact_fuzz): the held last key's shortcut
    // must not serve the looped sample, which wraps.
    auto context = compact->make_context();
    std::vector<anim::transform> out(1);
    REQUIRE(compact->sample(2.0f / 3.0f, context, out, false));
    CHECK(out[0].position.x == doctest::Approx(1.0f));
    REQUIRE(compact->sample(2.0f / 3.0f, context, out, true));
    CHECK(out[0].position.x == doctest::Approx(2.0f / 3.0f).epsilon(1e-5));
    REQUIRE(compact->sample(0.7f, context, out, false));
    CHECK(out[0].position.x == doctest::Approx(1.0f));
    // The float track agrees at both.
    anim::transform_hint float_hint;
    CHECK(track.sample(2.0f / 3.0f, 1.0f, true, float_hint).position.x == doctest::Approx(2.0f / 3.0f).epsilon(1e-5));
}

TEST_CASE("compact: bad settings, clips and calls are refused with what and where") {
    const anim::animation clip = compact_line();
    anim::compact_settings nan;
    nan.tolerance = std::nanf("");
    auto r = anim::make_compact_animation(clip, compact_hips(), nan);
    REQUIRE_FALSE(r);
    CHECK(r.error().message().find("tolerance") != std::string::npos);
    anim::compact_settings zero_rate;
    zero_rate.frame_rate = 0.0f;
    CHECK_FALSE(anim::make_compact_animation(clip, compact_hips(), zero_rate));

    const anim::animation empty("empty");
    r = anim::make_compact_animation(empty, compact_hips());
    REQUIRE_FALSE(r);
    CHECK(r.error().message().find("no transform tracks") != std::string::npos);

    // 3000 s at 30 Hz = 90000 frames: beyond the 16-bit frame index.
    anim::animation long_clip("long");
    REQUIRE(long_clip.set_length(3000.0f));
    auto& long_track = long_clip.add_transform_track("Hips", anim::channel::position);
    REQUIRE(long_track.add_position_key(0.0f, glm::vec3(0.0f)));
    r = anim::make_compact_animation(long_clip, compact_hips());
    REQUIRE_FALSE(r);
    CHECK(r.error().message().find("65535") != std::string::npos);

    // A key at 0.01 s is 0.3 frames at 30 Hz: off the grid.
    anim::animation off("off");
    REQUIRE(off.set_length(1.0f));
    auto& off_track = off.add_transform_track("Hips", anim::channel::position);
    REQUIRE(off_track.add_position_key(0.0f, glm::vec3(0.0f)));
    REQUIRE(off_track.add_position_key(0.01f, glm::vec3(1.0f)));
    r = anim::make_compact_animation(off, compact_hips());
    REQUIRE_FALSE(r);
    CHECK(r.error().message().find("track 'Hips' position key 1") != std::string::npos);

    // Cubic channels are not compacted.
    anim::animation cubic_clip("cubic");
    REQUIRE(cubic_clip.set_length(1.0f));
    auto& cubic_track = cubic_clip.add_transform_track("Hips", anim::channel::position);
    REQUIRE(cubic_track.add_position_key(0.0f, glm::vec3(0.0f)));
    REQUIRE(cubic_track.add_position_key(1.0f, glm::vec3(1.0f)));
    cubic_track.set_interpolation(anim::interpolation::cubic);
    r = anim::make_compact_animation(cubic_clip, compact_hips());
    REQUIRE_FALSE(r);
    CHECK(r.error().message().find("only linear and step") != std::string::npos);

    // A tolerance below what 16 bits can give: x in [0, 1000] steps 1000 / 65535 = 0.0153;
    // 333.3 is 21842.7 steps, code 21843 decodes to 333.3028, off by 0.0028 > 0.001.
    anim::animation wide("wide");
    REQUIRE(wide.set_length(1.0f));
    auto& wide_track = wide.add_transform_track("Hips", anim::channel::position);
    REQUIRE(wide_track.add_position_key(0.0f, glm::vec3(0.0f)));
    REQUIRE(wide_track.add_position_key(0.5f, glm::vec3(333.3f, 0.0f, 0.0f)));
    REQUIRE(wide_track.add_position_key(1.0f, glm::vec3(1000.0f, 0.0f, 0.0f)));
    r = anim::make_compact_animation(wide, compact_hips());
    REQUIRE_FALSE(r);
    CHECK(r.error().message().find("quantisation alone") != std::string::npos);

    // Calls: spans of the wrong size, a track index out of range.
    const auto compact = anim::make_compact_animation(clip, compact_hips());
    REQUIRE(compact);
    anim::compact_context wrong;
    wrong.cursors.resize(3);
    std::vector<anim::transform> out(1, anim::transform{});
    const anim::status s = compact->sample(0.5f, wrong, out);
    REQUIRE_FALSE(s);
    CHECK(s.message().find("a context of 3 cursors and 0 tracks and 1 transforms for 2 frame groups and 1 tracks") !=
          std::string::npos);
    CHECK(out[0].position.x == 0.0f);  // unchanged
    const auto one = compact->sample_track(1, 0.5f);
    REQUIRE_FALSE(one);
    CHECK(one.error().message().find("track 1 of 1") != std::string::npos);
}

TEST_CASE("compact: sample() allocates nothing") {
    const auto compact = anim::make_compact_animation(compact_line(), compact_hips());
    REQUIRE(compact);
    auto context = compact->make_context();
    std::vector<anim::transform> out(compact->track_count());
    anim_test::allocation_count() = 0;
    anim_test::counting_allocations() = true;
    bool ok = true;
    for (int frame = 0; frame < 120; ++frame)
        ok = ok && compact->sample(static_cast<float>(frame) / 60.0f, context, out, true).ok();
    anim_test::counting_allocations() = false;
    CHECK(ok);
    CHECK(anim_test::allocation_count() == 0);

    // The crowd's walk (133 frame groups, every path of the context: shortcuts, moves by one
    // key, jumps, wraps), 64 instances for two loops forward, then backward and looped off.
    std::vector<anim::io::skeleton_node> nodes;
    for (const auto& j : crowd_data::joints()) {
        anim::io::skeleton_node n;
        n.name = j.name;
        n.parent = j.parent < 0 ? anim::npos : static_cast<std::size_t>(j.parent);
        nodes.push_back(n);
    }
    anim::compact_settings settings;
    settings.tolerance = 0.01f;
    settings.frame_rate = crowd_data::key_rate;
    const auto walk = anim::make_compact_animation(*crowd_data::clips()[0], nodes, settings);
    REQUIRE(walk);
    std::vector<anim::compact_context> contexts(64, walk->make_context());
    std::vector<anim::transform> pose(walk->track_count());
    anim_test::allocation_count() = 0;
    anim_test::counting_allocations() = true;
    for (int frame = 0; frame < 160; ++frame)
        for (std::size_t i = 0; i < contexts.size(); ++i) {
            const float t = static_cast<float>(frame) / 60.0f + 0.02f * static_cast<float>(i);
            ok = walk->sample(std::fmod(t, walk->length()), contexts[i], pose, true).ok() && ok;
            ok = walk->sample(walk->length() - std::fmod(t, walk->length()), contexts[i], pose, false).ok() && ok;
        }
    anim_test::counting_allocations() = false;
    CHECK(ok);
    CHECK(anim_test::allocation_count() == 0);
}

TEST_CASE("compact: the binary form round-trips byte for byte and refuses bad input") {
    const auto compact = anim::make_compact_animation(compact_line(), compact_hips());
    REQUIRE(compact);
    const auto bytes = anim::io::write_compact_binary(*compact);
    REQUIRE(bytes);
    CHECK(bytes->size() == compact->bytes());
    CHECK(bytes->substr(0, 8) == "ANIMCOMP");
    const auto back = anim::io::read_compact_binary(*bytes);
    REQUIRE(back);
    const auto again = anim::io::write_compact_binary(*back);
    REQUIRE(again);
    CHECK(*again == *bytes);
    CHECK(back->name() == "line");
    CHECK(back->error_bound() == compact->error_bound());

    // Every truncation is refused.
    for (std::size_t n = 0; n < bytes->size(); ++n) CHECK_FALSE(anim::io::read_compact_binary(bytes->substr(0, n)));
    // Offsets: magic 8, version 4, four floats 16, name length 4 and "line" 4: the counts
    // start at 36 (tracks), 40 (groups), 44 (frames), 48, 52, 56 (keys); the two groups at
    // 60..75; the track's name length at 76, "Hips" at 80, its position channel's group at
    // 84 and first key at 88.
    // The frame count claiming 4 billion frames in 183 bytes: a bad count, not an allocation.
    std::string huge = *bytes;
    huge[44] = huge[45] = huge[46] = huge[47] = static_cast<char>(0xff);
    auto r = anim::io::read_compact_binary(huge);
    REQUIRE_FALSE(r);
    CHECK(r.error().message().find("bad count") != std::string::npos);
    // The track's position channel starting at key 5 of 2.
    std::string index = *bytes;
    index[88] = 5;
    r = anim::io::read_compact_binary(index);
    REQUIRE_FALSE(r);
    CHECK(r.error().message().find("track 0 ('Hips') position: keys 5..7 beyond the 2 stored") != std::string::npos);
    // Its frame group 7 of 2.
    std::string group = *bytes;
    group[84] = 7;
    r = anim::io::read_compact_binary(group);
    REQUIRE_FALSE(r);
    CHECK(r.error().message().find("track 0 ('Hips') position: frame group 7 of 2") != std::string::npos);
    // The first group's frames 0..2 moved to start at frame 2: 2..4 beyond the 3 stored.
    std::string frames = *bytes;
    frames[60] = 2;
    r = anim::io::read_compact_binary(frames);
    REQUIRE_FALSE(r);
    CHECK(r.error().message().find("frame group 0: frames 2..4 beyond the 3 stored") != std::string::npos);
    // A length of 1e38 s (offset 12) would make frame positions infinite and samples NaN
    // (found by compact_fuzz): refused, as is a length past frame 65535 (2185 s at 30 Hz).
    for (float length : {1e38f, 2185.0f}) {
        std::string longer = *bytes;
        std::memcpy(longer.data() + 12, &length, 4);
        r = anim::io::read_compact_binary(longer);
        REQUIRE_FALSE(r);
        CHECK(r.error().message().find("exceeds frame index 65535") != std::string::npos);
    }
    // Version 3 is unknown; version 1 (before frame groups) is refused, saying so.
    std::string version = *bytes;
    version[8] = 3;
    r = anim::io::read_compact_binary(version);
    REQUIRE_FALSE(r);
    CHECK(r.error().message().find("version 3") != std::string::npos);
    version[8] = 1;
    r = anim::io::read_compact_binary(version);
    REQUIRE_FALSE(r);
    CHECK(r.error().message().find("version 1 (before frame groups) is no longer read") != std::string::npos);
}

#if defined(ANIM_ASSIMP_MODELS_DIR)
TEST_CASE("compact: 01_01.bvh within error_bound() everywhere on the skeleton, in fewer bytes") {
    auto read = anim::io::read_bvh(io_test::models_dir() + "/BVH/01_01.bvh");
    REQUIRE(read);
    const anim::animation& original = *read->animations.at(0);
    const auto& nodes = read->skeleton.nodes;
    // The keys' own rate: 1 / the first key interval (120 Hz frames of 0.0083333 s).
    const auto times = original.transform_tracks()[0].times(anim::channel::rotation);
    REQUIRE(times.size() > 1);
    anim::compact_settings settings;
    settings.tolerance = 0.1f;  // units of the file (hips ~ 17 units high), as the reduction test
    settings.joint_radius = 5.0f;
    settings.frame_rate = 1.0f / (times[1] - times[0]);
    anim::key_reduction_report report;
    const auto compact = anim::make_compact_animation(original, nodes, settings, &report);
    REQUIRE(compact);

    // Bytes of the float clip: per key a float time and 12 (position, scale) or 16 (rotation).
    std::size_t float_bytes = 0;
    for (const auto& track : original.transform_tracks())
        float_bytes += track.positions().size() * 16 + track.rotations().size() * 20 + track.scales().size() * 16;
    MESSAGE("01_01.bvh: ", report.keys_before, " keys, ", float_bytes, " bytes as floats; compact ",
            compact->key_count(), " keys, ", compact->bytes(), " bytes (",
            static_cast<double>(float_bytes) / static_cast<double>(compact->bytes()), "x smaller, ",
            static_cast<double>(compact->bytes()) / static_cast<double>(compact->key_count()),
            " bytes per key); bound ", compact->error_bound(), " of which quantisation ",
            compact->quantisation_error());
    CHECK(compact->bytes() < float_bytes);

    // The bound, measured at 240 samples a second over every joint and radius point. The
    // stated bound is the tolerance: error_bound() = 0.1 (the reduction gets 0.1 minus the
    // quantisation's share), and no point may move further than that.
    CHECK(compact->error_bound() <= settings.tolerance);
    const compact_error e = compact_measure(original, *compact, nodes, settings.joint_radius);
    MESSAGE("largest position error ", e.max, ", mean ", e.mean);
    CHECK(e.max <= compact->error_bound() * 1.001f);
}
#endif

TEST_CASE("compact: the crowd's walk and jog clips within error_bound() everywhere on the skeleton") {
    // The crowd's 67-joint skeleton (benchmarks/crowd_data.hpp) in metres, 30 Hz keys: at
    // 1 cm with 10 cm of skin. Its chains run 12 animated joints from the hips to a finger tip,
    // over bones of 0.1 + 0.01 j m (up to 0.76 m), so a 15-bit rotation error of 1.5e-4 rad
    // on the hips alone moves a finger tip (some 4 m of bones away) by about 0.6 mm: 1 mm leaves
    // the reduction nothing (the builder refuses it, below), 1 cm leaves it most of the budget.
    std::vector<anim::io::skeleton_node> nodes;
    for (const auto& j : crowd_data::joints()) {
        anim::io::skeleton_node n;
        n.name = j.name;
        n.parent = j.parent < 0 ? anim::npos : static_cast<std::size_t>(j.parent);
        nodes.push_back(n);
    }
    anim::compact_settings settings;
    settings.tolerance = 0.01f;
    settings.joint_radius = 0.1f;
    settings.frame_rate = crowd_data::key_rate;
    for (int run = 0; run < 4; ++run) {
        const int c = run % 2;
        settings.share_block_frames = run < 2;
        const anim::animation& original = *crowd_data::clips()[static_cast<std::size_t>(c)];
        CAPTURE(c);
        CAPTURE(settings.share_block_frames);
        const auto compact = anim::make_compact_animation(original, nodes, settings);
        REQUIRE(compact);
        // Block frames: at most a group per block of four tracks, and one for the constant channels.
        if (settings.share_block_frames) CHECK(compact->group_count() <= (compact->track_count() + 3) / 4 + 1);
        CHECK(compact->error_bound() <= settings.tolerance);
        const compact_error e = compact_measure(original, *compact, nodes, settings.joint_radius);
        MESSAGE(original.name(), ": ", compact->key_count(), " keys in ", compact->group_count(), " frame groups, ",
                compact->bytes(), " bytes; largest error ", e.max, ", mean ", e.mean, ", bound ",
                compact->error_bound());
        CHECK(e.max <= compact->error_bound() * 1.001f);
        CHECK(e.max > 0.0f);  // the measurement sees the quantisation at least
    }
    // 1 mm is below what the 15-bit rotations alone guarantee on these chains: refused.
    settings.tolerance = 0.001f;
    const auto refused = anim::make_compact_animation(*crowd_data::clips()[0], nodes, settings);
    REQUIRE_FALSE(refused);
    CHECK(refused.error().message().find("quantisation alone") != std::string::npos);
}

TEST_CASE("compact: a context kept across samples gives what a fresh one gives, in any order") {
    // The context's shortcut (same segment: no search, no decoding) must not change a single
    // bit: every sample through one long-lived context equals a sample from a fresh context and
    // sample_track() (which searches and decodes from scratch), forward at 60 Hz over two
    // loops, backward, in jumps, past both ends, looped and not.
    std::vector<anim::io::skeleton_node> nodes;
    for (const auto& j : crowd_data::joints()) {
        anim::io::skeleton_node n;
        n.name = j.name;
        n.parent = j.parent < 0 ? anim::npos : static_cast<std::size_t>(j.parent);
        nodes.push_back(n);
    }
    anim::compact_settings settings;
    settings.tolerance = 0.01f;
    settings.frame_rate = crowd_data::key_rate;
    const auto compact = anim::make_compact_animation(*crowd_data::clips()[0], nodes, settings);
    REQUIRE(compact);
    const float length = compact->length();
    std::vector<float> times;
    for (int i = 0; i < 200; ++i) times.push_back(std::fmod(static_cast<float>(i) / 60.0f, length));
    for (int i = 80; i >= 0; --i) times.push_back(static_cast<float>(i) / 60.0f);
    for (int i = 0; i < 40; ++i) times.push_back(std::fmod(static_cast<float>(i) * 0.377f, length));
    for (float t : {-1.0f, length, 2.0f * length, 0.0f, length - 0.001f}) times.push_back(t);
    auto context = compact->make_context();
    std::vector<anim::transform> kept(compact->track_count()), fresh(compact->track_count());
    std::size_t mismatches = 0, reused = 0;
    for (bool looped : {true, false})
        for (float t : times) {
            REQUIRE(compact->sample(t, context, kept, looped));
            for (const anim::compact_cursor& c : context.cursors) reused += c.fresh ? 0 : 1;
            auto once = compact->make_context();
            REQUIRE(compact->sample(t, once, fresh, looped));
            for (std::size_t k = 0; k < kept.size(); ++k) {
                const auto one = compact->sample_track(k, t, looped);
                REQUIRE(one);
                const bool same = kept[k].position == fresh[k].position && kept[k].rotation == fresh[k].rotation &&
                                  kept[k].scale == fresh[k].scale && one->position == fresh[k].position &&
                                  one->rotation == fresh[k].rotation && one->scale == fresh[k].scale;
                mismatches += same ? 0 : 1;
            }
        }
    CHECK(mismatches == 0);
    CHECK(reused > 0);  // the shortcut was taken
}
