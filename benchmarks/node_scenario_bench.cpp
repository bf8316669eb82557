// Node scenario (docs/benchmarks.md): anim's controller against Ogre 1.12 and osgAnimation 3.6
// on the same keys and node count, in the same run. The peers live in their own translation
// units (node_scenario_ogre.cpp, node_scenario_osg.cpp), built only when found; the summary
// printed at the end gives ns per track-instance and each peer's ratio to anim.

#include "node_scenario.hpp"
#include "ratio_report.hpp"

#include <anim/anim.hpp>

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

namespace {

using namespace node_scenario;

std::shared_ptr<anim::animation> make_animation(int a) {
    auto anim_res = std::make_shared<anim::animation>(animation_name(a));
    anim_res->set_length(length).ignore();
    for (int n = 0; n < nodes; ++n) {
        auto& track = anim_res->add_transform_track(node_name(n), anim::channel::position | anim::channel::rotation);
        for (int k = 0; k < keys; ++k) {
            const key in = make_key(a, n, k);
            track
                .add_key({in.time, glm::vec3(in.position[0], in.position[1], in.position[2]),
                          glm::quat(in.rotation[0], in.rotation[1], in.rotation[2], in.rotation[3])})
                .ignore();
        }
    }
    return anim_res;
}

struct anim_scene {
    anim::scene scene;
    std::vector<std::shared_ptr<anim::animation>> clips;
    std::vector<std::unique_ptr<anim::animation_controller>> controllers;
    anim::scene_node* probe = nullptr;

    anim_scene() {
        for (int a = 0; a < animations; ++a) clips.push_back(make_animation(a));
        for (int c = 0; c < characters; ++c) {
            auto& actor = scene.root().create_child(character_name(c));
            for (int n = 0; n < nodes; ++n) probe = &actor.create_child(node_name(n));
            auto& ctrl = *controllers.emplace_back(std::make_unique<anim::animation_controller>(scene, actor));
            for (int a = 0; a < animations; ++a)
                ctrl.play_new(anim::animation_parameters(clips[static_cast<std::size_t>(a)])
                                  .set_looped()
                                  .set_weight(weights[static_cast<std::size_t>(a)]));
        }
        // Binds the tracks outside the measured frames; after the last character was added,
        // since every new node changes the scene's structure and so asks for a new binding.
        for (auto& ctrl : controllers) ctrl->update(0.0f).ignore();
    }
};

[[gnu::noipa]] void measured_frame_anim(anim_scene& s) {
    for (auto& ctrl : s.controllers) ctrl->update(dt).ignore();
}

void anim_node_scenario(benchmark::State& state) {
    anim_scene s;
    for (auto _ : state) {
        measured_frame_anim(s);
        benchmark::DoNotOptimize(s.probe->local_transform());
    }
    state.counters["items"] = track_instances;
}

}  // namespace

void node_scenario::run_frames_anim(int frames) {
    anim_scene s;
    for (int f = 0; f < frames; ++f) measured_frame_anim(s);
    benchmark::DoNotOptimize(s.probe->local_transform());
}

BENCHMARK(anim_node_scenario)->Name("anim/node_scenario");

using node_scenario::track_instances;

int main(int argc, char** argv) {
#if !defined(ANIM_BENCH_HAS_OGRE)
    std::printf("node_scenario_bench: Ogre 1.12 not found at configure time, its peer is skipped\n");
#endif
#if !defined(ANIM_BENCH_HAS_OSG)
    std::printf("node_scenario_bench: osgAnimation not found at configure time, its peer is skipped\n");
#endif
    // --frames=N: no timing, N frames of each library for callgrind (docs/benchmarks.md).
    if (argc == 2 && std::strncmp(argv[1], "--frames=", 9) == 0) {
        const int frames = std::atoi(argv[1] + 9);
        node_scenario::run_frames_anim(frames);
#if defined(ANIM_BENCH_HAS_OGRE)
        node_scenario::run_frames_ogre(frames);
#endif
#if defined(ANIM_BENCH_HAS_OSG)
        node_scenario::run_frames_osg(frames);
#endif
        std::printf("%d frames x %d track-instances per library\n", frames, track_instances);
        return 0;
    }
    return anim_bench::run_with_ratios(argc, argv, "anim");
}
