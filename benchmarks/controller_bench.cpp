// Cost of one controller update (time, weights, sampling, blending, writing the scene) next
// to the same work written by hand, measured in the same run: the ratio is the controller's
// overhead. 20 nodes, two looped animations of 30 keys per track blended at weight 0.5.

#include <anim/anim.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace {

constexpr int nodes = 20;
constexpr int keys = 30;
constexpr float dt = 1.0f / 60.0f;

// Appending instead of "j" + std::to_string(n): g++ 12 reports a false -Wrestrict for that at -O2+.
std::string joint_name(int n) { return std::string("j").append(std::to_string(n)); }

std::shared_ptr<anim::animation> make(const char* name, float phase) {
    auto a = std::make_shared<anim::animation>(name);
    a->set_length(1.0f).ignore();
    for (int n = 0; n < nodes; ++n) {
        auto& track = a->add_transform_track(joint_name(n));
        for (int k = 0; k < keys; ++k) {
            const float t = static_cast<float>(k) / keys;
            const float angle = std::sin(6.2831853f * t + phase + 0.3f * static_cast<float>(n));
            track.add_key({t, glm::vec3(angle, 1.0f, 0.0f), glm::angleAxis(angle, glm::vec3(0, 0, 1)), glm::vec3(1.0f)})
                .ignore();
        }
    }
    return a;
}

struct fixture {
    anim::scene scene;
    anim::scene_node& actor = scene.root().create_child("actor");
    std::vector<anim::scene_node*> joints;
    std::shared_ptr<anim::animation> walk = make("walk", 0.0f), run = make("run", 1.0f);

    fixture() {
        for (int n = 0; n < nodes; ++n) joints.push_back(&actor.create_child(joint_name(n)));
    }
};

void BM_controller_update(benchmark::State& state) {
    fixture f;
    anim::animation_controller controller(f.scene, f.actor);
    controller.play_new(anim::animation_parameters(f.walk).set_looped());
    controller.play_new(anim::animation_parameters(f.run).set_looped().set_weight(0.5f));
    controller.update(0.0f).ignore();
    for (auto _ : state) {
        controller.update(dt).ignore();
        benchmark::DoNotOptimize(f.joints[0]->local_transform());
    }
    state.SetItemsProcessed(state.iterations() * nodes);
}
BENCHMARK(BM_controller_update);

/// The peer: what a hand-written player does for the same result, without scheduling,
/// fading, binding or a second pass over targets.
void BM_hand_written(benchmark::State& state) {
    fixture f;
    std::vector<const anim::transform_track*> walk_tracks, run_tracks;
    for (int n = 0; n < nodes; ++n) {
        walk_tracks.push_back(&f.walk->transform_tracks()[static_cast<std::size_t>(n)]);
        run_tracks.push_back(&f.run->transform_tracks()[static_cast<std::size_t>(n)]);
    }
    std::vector<anim::transform_hint> walk_hints(nodes), run_hints(nodes);
    float time = 0.0f;
    for (auto _ : state) {
        time = std::fmod(time + dt, 1.0f);
        for (std::size_t n = 0; n < nodes; ++n) {
            const anim::transform a = walk_tracks[n]->sample(time, 1.0f, true, walk_hints[n]);
            const anim::transform b = run_tracks[n]->sample(time, 1.0f, true, run_hints[n]);
            f.joints[n]->set_local_transform({glm::mix(a.position, b.position, 0.5f),
                                              anim::slerp_shortest(a.rotation, b.rotation, 0.5f),
                                              glm::mix(a.scale, b.scale, 0.5f)});
        }
        benchmark::DoNotOptimize(f.joints[0]->local_transform());
    }
    state.SetItemsProcessed(state.iterations() * nodes);
}
BENCHMARK(BM_hand_written);

}  // namespace
