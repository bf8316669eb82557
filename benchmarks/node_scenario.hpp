#pragma once
// The node scenario shared by anim and its peers (Ogre, osgAnimation) so that all of them
// animate the same nodes with the same keys: 10 characters, 60 nodes each, 4 looped
// animations of 1 s, position + rotation, 31 keys per track (the last equal to the first, so
// loops are seamless), weights 1, .5, .33, .25, advanced by 1/60 s per frame.
// See docs/benchmarks.md.

#include <array>
#include <cmath>
#include <cstddef>
#include <string>

namespace node_scenario {

constexpr int characters = 10;
constexpr int nodes = 60;
constexpr int animations = 4;
constexpr int keys = 31;
constexpr float length = 1.0f;
constexpr float dt = 1.0f / 60.0f;
constexpr std::array<float, animations> weights{1.0f, 0.5f, 0.33f, 0.25f};
/// Track-instances evaluated per frame: the unit of "ns per item".
constexpr int track_instances = characters * nodes * animations;

struct key {
    float time;
    float position[3];
    float rotation[4];  ///< w, x, y, z; unit length
};

inline float key_time(int k) { return length * static_cast<float>(k) / static_cast<float>(keys - 1); }

/// Key k of node n in animation a: deterministic and smooth, with rotations of up to about
/// 0.8 rad about an axis that differs per node and animation.
inline key make_key(int a, int n, int k) {
    const int kk = k == keys - 1 ? 0 : k;  // the last key repeats the first
    const float phase = 6.2831853f * static_cast<float>(kk) / static_cast<float>(keys - 1);
    const float fa = static_cast<float>(a), fn = static_cast<float>(n);
    const float angle = 0.8f * std::sin(phase + 0.9f * fa + 0.37f * fn);
    float axis[3] = {std::sin(0.5f * fn + fa), 1.0f, std::cos(0.3f * fn - fa)};
    const float len = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
    const float s = std::sin(0.5f * angle) / len;
    return key{key_time(k),
               {std::sin(phase + fn), 1.0f + 0.5f * std::cos(phase + fa), 0.1f * fa},
               {std::cos(0.5f * angle), axis[0] * s, axis[1] * s, axis[2] * s}};
}

/// Instruction counting (callgrind): build the scenario, then run `frames` frames, each through
/// a function named measured_frame_* so that `--toggle-collect='*measured_frame*'` counts
/// exactly the per-frame work. One per library; the peers' only when built.
void run_frames_anim(int frames);
void run_frames_ogre(int frames);
void run_frames_osg(int frames);

inline std::string node_name(int n) { return std::string("n").append(std::to_string(n)); }
inline std::string character_name(int c) { return std::string("character").append(std::to_string(c)); }
inline std::string animation_name(int a) { return std::string("anim").append(std::to_string(a)); }

}  // namespace node_scenario
