// Root motion's per-frame cost (docs/root_motion.md, "Cost"; docs/benchmarks.md, "Root
// motion"): the crowd of crowd_bench (67-joint characters, two looped clips at weight 0.5,
// embedded scene, bones evaluated in the pose step) with root motion on the "Hips" track
// against the same crowd without it, in the same run. Variants:
//   off        no root motion (the reference)
//   on         ground-plane translation + yaw, root kept in place
//   on_moving  the same, root left moving in the pose (no keep-in-place rewrite)
// Frames are serial (one thread), so the ratio is the feature's cost, not scheduling noise.
//
//   root_motion_bench --benchmark_repetitions=9 --benchmark_report_aggregates_only=true
// Instructions (deterministic), N serial frames of 100 characters per variant:
//   valgrind --tool=callgrind --toggle-collect='*measured_frame*' root_motion_bench --frames=N
//   callgrind_annotate --inclusive=yes callgrind.out.<pid> | grep measured_frame

#include "crowd_data.hpp"
#include "ratio_report.hpp"

#include <anim/anim.hpp>
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace {

using namespace crowd_data;

struct deferred_bones : anim::default_policies {
    static constexpr bool defer_bone_evaluation = true;
};
using controller = anim::basic_embedded_controller<anim::default_value_types, deferred_bones>;

struct root_motion_crowd {
    anim::scene scene;
    std::vector<std::unique_ptr<controller>> controllers;
    anim::transform character;  // what a game would move with the deltas (of character 0)

    root_motion_crowd(std::size_t count, const std::string& variant) {
        for (std::size_t i = 0; i < count; ++i) {
            auto& actor = scene.root().create_child("character" + std::to_string(i));
            auto& model = actor.add_animated_model();
            std::vector<anim::scene_node*> nodes;
            for (const joint_def& j : joints()) {
                anim::scene_node& parent = j.parent < 0 ? actor : *nodes[static_cast<std::size_t>(j.parent)];
                nodes.push_back(&parent.create_child(j.name));
                model.add_bone(*nodes.back());
            }
            auto& c = *controllers.emplace_back(std::make_unique<controller>(scene, actor));
            if (variant != "off") {
                anim::root_motion_settings s;
                s.bone = "Hips";
                s.mode = anim::root_motion_mode::ground_translation | anim::root_motion_mode::yaw;
                s.keep_root_in_place = variant == "on";
                if (const auto st = c.set_root_motion(s); !st)
                    std::fprintf(stderr, "root_motion_bench: %s\n", st.message().c_str());
            }
            for (int k = 0; k < 2; ++k)
                c.play_new(anim::animation_parameters(clips()[static_cast<std::size_t>(k)])
                               .set_looped()
                               .set_weight(0.5f)
                               .set_time(start_time(i, k)));
        }
        frame();  // binds outside the timed loop
    }
    void frame() {
        const anim::update_report report = anim::update_and_evaluate_bones(controllers, dt);
        if (!report) std::fprintf(stderr, "root_motion_bench: %s\n", report.first_error().message().c_str());
        anim::apply_root_motion(character, controllers.front()->root_motion());
    }
};

root_motion_crowd& fixture(const std::string& variant, std::size_t count) {
    static std::map<std::pair<std::string, std::size_t>, std::unique_ptr<root_motion_crowd>> all;
    auto& f = all[{variant, count}];
    if (!f) f = std::make_unique<root_motion_crowd>(count, variant);
    return *f;
}

void run(benchmark::State& state, std::string variant) {
    const auto count = static_cast<std::size_t>(state.range(0));
    root_motion_crowd& c = fixture(variant, count);
    for (auto _ : state) {
        c.frame();
        benchmark::DoNotOptimize(c.character);
    }
    state.counters["items"] = static_cast<double>(count);  // characters per frame
}

// One function per variant (noipa: identical bodies must not fold into one symbol), so that
// callgrind's --toggle-collect counts exactly one variant's frames.
[[gnu::noipa]] void measured_frame_off(root_motion_crowd& c) { c.frame(); }
[[gnu::noipa]] void measured_frame_on(root_motion_crowd& c) { c.frame(); }
[[gnu::noipa]] void measured_frame_on_moving(root_motion_crowd& c) { c.frame(); }

}  // namespace

int main(int argc, char** argv) {
    if (argc >= 2 && std::strncmp(argv[1], "--frames=", 9) == 0) {
        const int frames = std::atoi(argv[1] + 9);
        root_motion_crowd off(100, "off"), on(100, "on"), moving(100, "on_moving");
        for (int f = 0; f < frames; ++f) {
            measured_frame_off(off);
            measured_frame_on(on);
            measured_frame_on_moving(moving);
        }
        std::printf("character 0 travelled %.4f (x) with root motion on\n",
                    static_cast<double>(on.character.position.x));
        return 0;
    }
    for (int count : {100, 1000})
        for (const char* variant : {"off", "on", "on_moving"})
            benchmark::RegisterBenchmark(variant, run, std::string(variant))
                ->ArgNames({"chars"})
                ->Arg(count)
                ->Unit(benchmark::kMicrosecond);
    return anim_bench::run_with_ratios(argc, argv, "off");
}
