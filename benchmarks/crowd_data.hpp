#pragma once
// The crowd scenario's data (docs/benchmarks.md, "Crowd"): a 67-joint humanoid skeleton and
// two looped clips of dense 30 Hz keys, shared by the anim variants and any peer fixture so
// that every variant samples exactly the same keys.

#include <anim/anim.hpp>

#include <array>
#include <cmath>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace crowd_data {

// --- skeleton and clips ----------------------------------------------------------------------

struct joint_def {
    const char* name;
    int parent;  ///< index into the table, -1 for the root
};

/// A humanoid skeleton: spine and head, two arms with five three-segment fingers and end
/// joints, two legs. Built once from the table below.
inline std::vector<joint_def> make_skeleton() {
    std::vector<joint_def> j = {{"Hips", -1}, {"Spine", 0},       {"Spine1", 1},  {"Spine2", 2},  {"Neck", 3},
                                {"Head", 4},  {"HeadTop_End", 5}, {"LeftEye", 5}, {"RightEye", 5}};
    static const char* const sides[] = {"Left", "Right"};
    static const char* const fingers[] = {"Thumb", "Index", "Middle", "Ring", "Pinky"};
    static std::vector<std::string> names;  // the table points into these
    names.reserve(80);
    const auto add = [&](std::string name, int parent) {
        names.push_back(std::move(name));
        j.push_back({names.back().c_str(), parent});
        return static_cast<int>(j.size()) - 1;
    };
    for (const char* side : sides) {
        const std::string s(side);
        const int shoulder = add(s + "Shoulder", 3);
        const int arm = add(s + "Arm", shoulder);
        const int fore = add(s + "ForeArm", arm);
        const int hand = add(s + "Hand", fore);
        for (const char* finger : fingers) {
            int parent = hand;
            for (int seg = 1; seg <= 4; ++seg) parent = add(s + "Hand" + finger + std::to_string(seg), parent);
        }
    }
    for (const char* side : sides) {
        const std::string s(side);
        const int up = add(s + "UpLeg", 0);
        const int leg = add(s + "Leg", up);
        const int foot = add(s + "Foot", leg);
        const int toe = add(s + "ToeBase", foot);
        add(s + "Toe_End", toe);
    }
    return j;
}

inline const std::vector<joint_def>& joints() {
    static const std::vector<joint_def> s = make_skeleton();
    return s;
}
constexpr std::size_t joint_count = 67;
constexpr int clip_keys[2] = {41, 25};
constexpr float key_rate = 30.0f;
constexpr float dt = 1.0f / 60.0f;

inline float clip_length(int clip) { return static_cast<float>(clip_keys[clip] - 1) / key_rate; }

/// Key k of joint j in clip c: a bone offset with a small sway, a rotation of up to 0.6 rad
/// about a per-joint axis, a scale near 1. The last key repeats the first (seamless loop).
inline anim::transform clip_key(int c, std::size_t j, int k) {
    const int kk = k == clip_keys[c] - 1 ? 0 : k;
    const float phase = 6.2831853f * static_cast<float>(kk) / static_cast<float>(clip_keys[c] - 1);
    const float fj = static_cast<float>(j), fc = static_cast<float>(c);
    const glm::vec3 axis = glm::normalize(glm::vec3(std::sin(fj), 1.0f + fc, std::cos(0.7f * fj)));
    return {glm::vec3(0.02f * std::sin(phase + fj), 0.1f + 0.01f * fj, 0.03f * std::cos(phase + fc)),
            glm::angleAxis(0.6f * std::sin(phase + 0.3f * fj + fc), axis),
            glm::vec3(1.0f + 0.01f * std::sin(phase + fj))};
}

inline std::shared_ptr<anim::animation> make_clip(int c) {
    auto clip = std::make_shared<anim::animation>(c == 0 ? "walk" : "run");
    clip->set_length(clip_length(c)).ignore();
    for (std::size_t j = 0; j < joint_count; ++j) {
        auto& track = clip->add_transform_track(joints()[j].name);
        for (int k = 0; k < clip_keys[c]; ++k) {
            const anim::transform t = clip_key(c, j, k);
            track.add_key({static_cast<float>(k) / key_rate, t.position, t.rotation, t.scale}).ignore();
        }
    }
    return clip;
}

inline const std::array<std::shared_ptr<anim::animation>, 2>& clips() {
    static const std::array<std::shared_ptr<anim::animation>, 2> c{make_clip(0), make_clip(1)};
    return c;
}

/// Character i's start time in clip c: spread over the clip so characters differ.
inline float start_time(std::size_t i, int c) {
    return clip_length(c) * static_cast<float>((i * 7919u + static_cast<std::size_t>(c) * 104729u) % 1000u) / 1000.0f;
}

}  // namespace crowd_data
