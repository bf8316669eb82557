// Blend spaces (docs/blend_spaces.md, "Cost"; docs/benchmarks.md, "Blend spaces"): what
// set_parameter adds to a frame. 100 characters on one embedded scene, each a chain of 20
// joints under its own controller playing 4 looped clips (position and rotation keys at 30 Hz
// on every joint). Variants of the case "frame", measured in the same run:
//   plain     the 4 instances with fixed instance weights (0, 1, 0.5, 0): two clips blended;
//             one frame is update(dt) per character
//   by_hand   plain, plus the weights the blend space would set, set by hand each frame with
//             update_animation_weight on the 4 clips (what a user does without blend spaces)
//   blend_1d  a blend_space_1d over the 4 clips at 0, 1, 2.5, 4, the parameter moving in
//             [1, 2.5] (always the same two clips blended): set_parameter then update(dt)
//   set_1d    set_parameter alone, as in blend_1d, without update
//   set_2d    set_parameter alone on a blend_space_2d over the 4 clips (idle/forward/right/left)
// The ratio of blend_1d to by_hand is the cost of the blend space itself;
// set_1d and set_2d give set_parameter's share of a frame. The "weights" case times the weight
// maths alone (per call, no controller).

#include "ratio_report.hpp"

#include <anim/anim.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

namespace {

constexpr int characters = 100;
constexpr int joints = 20;
constexpr int clip_count = 4;
constexpr float dt = 1.0f / 60.0f;

std::shared_ptr<const anim::animation> make_clip(int which) {
    auto a = std::make_shared<anim::animation>(std::string("clip").append(std::to_string(which)));
    const float length = 0.8f + 0.2f * static_cast<float>(which);
    if (!a->set_length(length)) std::abort();
    const int keys = static_cast<int>(length * 30.0f) + 1;
    for (int j = 0; j < joints; ++j) {
        auto& t = a->add_transform_track(std::string("j").append(std::to_string(j)));
        for (int k = 0; k < keys; ++k) {
            const float time = std::min(length, static_cast<float>(k) / 30.0f);
            const float phase = time / length * 6.2831853f + static_cast<float>(which);
            if (!t.add_key({time, glm::vec3(std::sin(phase), std::cos(phase), 0.1f * static_cast<float>(j)),
                            glm::angleAxis(0.3f * std::sin(phase), glm::vec3(0, 0, 1))}))
                std::abort();
        }
    }
    return a;
}

enum class variant { plain, by_hand, blend_1d, set_1d, set_2d };

struct crowd {
    anim::scene scene;
    std::array<std::shared_ptr<const anim::animation>, clip_count> clips;
    std::vector<std::unique_ptr<anim::animation_controller>> controllers;
    std::vector<anim::blend_space_1d<anim::animation_controller>> spaces_1d;
    std::vector<anim::blend_space_2d<anim::animation_controller>> spaces_2d;

    explicit crowd(variant v) {
        for (int c = 0; c < clip_count; ++c) clips[static_cast<std::size_t>(c)] = make_clip(c);
        for (int i = 0; i < characters; ++i) {
            auto& actor = scene.root().create_child(std::string("actor").append(std::to_string(i)));
            anim::scene_node* parent = &actor;
            for (int j = 0; j < joints; ++j) parent = &parent->create_child(std::string("j").append(std::to_string(j)));
            auto& controller = *controllers.emplace_back(std::make_unique<anim::animation_controller>(scene, actor));
            if (v == variant::plain || v == variant::by_hand) {
                const std::array<float, clip_count> weights{0.0f, 1.0f, 0.5f, 0.0f};
                for (std::size_t c = 0; c < clips.size(); ++c)
                    if (controller.play_new(
                            anim::animation_parameters(clips[c]).set_looped().set_keep_on_zero_weight().set_weight(
                                weights[c])) == anim::npos)
                        std::abort();
            } else if (v != variant::set_2d) {
                auto& s = spaces_1d.emplace_back();
                if (!s.set_samples({{clips[0], 0.0f}, {clips[1], 1.0f}, {clips[2], 2.5f}, {clips[3], 4.0f}}) ||
                    !s.start(controller, 1.0f))
                    std::abort();
            } else {
                auto& s = spaces_2d.emplace_back();
                if (!s.set_samples({{clips[0], {0, 0}}, {clips[1], {0, 1}}, {clips[2], {1, 0}}, {clips[3], {-1, 0}}}) ||
                    !s.start(controller, {0.0f, 0.0f}))
                    std::abort();
            }
        }
    }

    void frame(variant v, float t) {
        for (std::size_t i = 0; i < controllers.size(); ++i) {
            const float phase = t + 0.1f * static_cast<float>(i);
            if (v == variant::blend_1d || v == variant::set_1d) {
                if (!spaces_1d[i].set_parameter(*controllers[i], 1.75f + 0.75f * std::sin(phase))) std::abort();
            } else if (v == variant::by_hand) {
                // The weights of the 1D space at the same parameter: f = (x - 1) / 1.5 between
                // the clips at 1 and 2.5, instance weights (0, 1, f, 0) (docs/blend_spaces.md).
                const float f = (1.75f + 0.75f * std::sin(phase) - 1.0f) / 1.5f;
                const std::array<float, clip_count> weights{0.0f, 1.0f, f, 0.0f};
                for (std::size_t c = 0; c < clips.size(); ++c)
                    if (!controllers[i]->update_animation_weight(clips[c], weights[c])) std::abort();
            } else if (v == variant::set_2d) {
                if (!spaces_2d[i].set_parameter(*controllers[i], {std::sin(phase), std::cos(phase)})) std::abort();
            }
            if (v == variant::plain || v == variant::by_hand || v == variant::blend_1d)
                if (!controllers[i]->update(dt)) std::abort();
        }
    }
};

void run_frames(benchmark::State& state, variant v) {
    crowd c(v);
    float t = 0.0f;
    for (auto _ : state) {
        c.frame(v, t);
        t += dt;
        benchmark::ClobberMemory();
    }
    state.counters["items"] = characters;
}

void weights_1d(benchmark::State& state) {
    const std::array<float, clip_count> positions{0.0f, 1.0f, 2.5f, 4.0f};
    std::array<float, clip_count> out{};
    float x = 0.0f;
    for (auto _ : state) {
        anim::blend_weights_1d(positions, x, out);
        benchmark::DoNotOptimize(out);
        x = x > 4.0f ? 0.0f : x + 0.01f;
    }
}

void weights_2d(benchmark::State& state) {
    const std::array<glm::vec2, clip_count> positions{glm::vec2(0, 0), glm::vec2(0, 1), glm::vec2(1, 0),
                                                      glm::vec2(-1, 0)};
    std::array<float, clip_count> out{};
    float t = 0.0f;
    for (auto _ : state) {
        anim::gradient_band_weights(positions, {std::sin(t), std::cos(t)}, out);
        benchmark::DoNotOptimize(out);
        t += 0.01f;
    }
}

}  // namespace

int main(int argc, char** argv) {
    benchmark::RegisterBenchmark("plain/frame", run_frames, variant::plain);
    benchmark::RegisterBenchmark("blend_1d/frame", run_frames, variant::blend_1d);
    benchmark::RegisterBenchmark("by_hand/frame", run_frames, variant::by_hand);
    benchmark::RegisterBenchmark("set_1d/frame", run_frames, variant::set_1d);
    benchmark::RegisterBenchmark("set_2d/frame", run_frames, variant::set_2d);
    benchmark::RegisterBenchmark("weights_1d/weights", weights_1d);
    benchmark::RegisterBenchmark("weights_2d/weights", weights_2d);
    return anim_bench::run_with_ratios(argc, argv, "plain");
}
