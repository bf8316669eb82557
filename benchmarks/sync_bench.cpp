// Cost of a sync group (docs/sync.md, docs/benchmarks.md "Sync groups"): the crowd of
// crowd_bench.cpp (67-joint characters on the embedded scene graph, a walk and a run clip of
// dense 30 Hz keys blended 50/50, bones evaluated in update_and_evaluate_bones) measured twice
// in the same run, the two clips of each character playing independently ("unsynced", the
// reference) and in one sync group ("synced"). Interleaved repetitions keep the machine's
// noise common to both; the summary prints ns per joint-instance and the ratio.

#include "crowd_data.hpp"
#include "ratio_report.hpp"

#include <anim/anim.hpp>

#include <benchmark/benchmark.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace {

using namespace crowd_data;

struct deferred_bones : anim::default_policies {
    static constexpr bool defer_bone_evaluation = true;
};
using controller = anim::basic_embedded_controller<anim::default_value_types, deferred_bones>;

struct sync_crowd {
    anim::scene scene;
    std::vector<std::unique_ptr<controller>> controllers;
    anim::scene_node* last = nullptr;

    sync_crowd(std::size_t count, bool synced) {
        for (std::size_t i = 0; i < count; ++i) {
            auto& actor = scene.root().create_child(std::string("character").append(std::to_string(i)));
            auto& model = actor.add_animated_model();
            std::vector<anim::scene_node*> nodes;
            for (const joint_def& j : joints()) {
                anim::scene_node& parent = j.parent < 0 ? actor : *nodes[static_cast<std::size_t>(j.parent)];
                nodes.push_back(&parent.create_child(j.name));
                model.add_bone(*nodes.back());
            }
            last = nodes.back();
            auto& ctrl = *controllers.emplace_back(std::make_unique<controller>(scene, actor));
            for (int c = 0; c < 2; ++c)
                ctrl.play_new(anim::animation_parameters(clips()[static_cast<std::size_t>(c)])
                                  .set_looped()
                                  .set_weight(0.5f)
                                  .set_time(start_time(i, c))
                                  .set_sync_group(synced ? "legs" : ""));
        }
        frame();  // binds outside the timed loop
    }
    void frame() {
        const anim::update_report report = anim::update_and_evaluate_bones(controllers, dt);
        if (!report) std::fprintf(stderr, "sync_bench: %s\n", report.first_error().message().c_str());
    }
};

void run(benchmark::State& state, bool synced) {
    const auto count = static_cast<std::size_t>(state.range(0));
    sync_crowd crowd(count, synced);
    for (auto _ : state) {
        crowd.frame();
        benchmark::DoNotOptimize(crowd.last->local_transform());
    }
    state.counters["items"] = static_cast<double>(count * joint_count * 2);
}

/// The synced crowd must really be in step: both clips of a character at one phase.
bool synced_in_step() {
    sync_crowd crowd(4, true);
    for (int f = 0; f < 30; ++f) crowd.frame();
    for (const auto& c : crowd.controllers) {
        const auto a = c->get_animation_parameters(0), b = c->get_animation_parameters(1);
        const double pa = a->get_time_precise() / a->time_max(), pb = b->get_time_precise() / b->time_max();
        if (pa - pb > 1e-5 || pb - pa > 1e-5) {
            std::fprintf(stderr, "sync_bench: phases %f and %f differ\n", pa, pb);
            return false;
        }
    }
    return true;
}

}  // namespace

int main(int argc, char** argv) {
    if (!synced_in_step()) return 1;
    for (int count : {100, 1000}) {
        benchmark::RegisterBenchmark("unsynced", run, false)
            ->ArgName("chars")
            ->Arg(count)
            ->Unit(benchmark::kMicrosecond);
        benchmark::RegisterBenchmark("synced", run, true)->ArgName("chars")->Arg(count)->Unit(benchmark::kMicrosecond);
    }
    return anim_bench::run_with_ratios(argc, argv, "unsynced");
}
