// Bone masks (docs/masks.md, docs/benchmarks.md "Bone masks"): the crowd of crowd_bench.cpp
// (67-joint characters blending a walk and a run 50/50 on the embedded scene, deferred bone
// evaluation) with and without a mask on the run, measured in the same run. Variants:
//   unmasked     the crowd as crowd_bench measures it (the reference)
//   upper_body   the run masked to Spine1 and below (weight 1) and 0 elsewhere: the legs'
//                lanes of the run are skipped
//   half_lower   the run at 1 from Spine1 down and 0.5 elsewhere: every track still blends,
//                through the masked loops (the mask's cost without any skipped work)
// One iteration is one serial frame (anim::update_and_evaluate_bones). The summary prints ns
// per joint-instance (characters x 67 joints x 2 clip instances) and the ratio to unmasked.

#include "crowd_data.hpp"
#include "ratio_report.hpp"

#include <anim/anim.hpp>

#include <benchmark/benchmark.h>

#include <cstdio>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace {

using namespace crowd_data;

struct deferred_bones : anim::default_policies {
    static constexpr bool defer_bone_evaluation = true;
};

using controller = anim::basic_embedded_controller<anim::default_value_types, deferred_bones>;

anim::bone_mask_ref mask_of(std::string_view variant) {
    if (variant == "upper_body") return anim::bone_mask(0.0f).set_subtree("Spine1", 1.0f);
    if (variant == "half_lower") return anim::bone_mask(0.5f).set_subtree("Spine1", 1.0f);
    return {};
}

struct masked_crowd {
    anim::scene scene;
    std::vector<std::unique_ptr<controller>> controllers;
    anim::scene_node* last = nullptr;

    masked_crowd(std::size_t count, const anim::bone_mask_ref& mask) {
        for (std::size_t i = 0; i < count; ++i) {
            auto& actor = scene.root().create_child(std::string("character").append(std::to_string(i)));
            auto& model = actor.add_animated_model();
            std::vector<anim::scene_node*> nodes;
            for (const joint_def& j : joints()) {
                anim::scene_node& parent = j.parent < 0 ? actor : *nodes[static_cast<std::size_t>(j.parent)];
                nodes.push_back(&parent.create_child(j.name));
                model.add_bone(*nodes.back());
            }
            last = nodes.front();  // Hips: masked out in upper_body, halved in half_lower
            auto& c = *controllers.emplace_back(std::make_unique<controller>(scene, actor));
            for (int clip = 0; clip < 2; ++clip) {
                auto p = anim::animation_parameters(clips()[static_cast<std::size_t>(clip)])
                             .set_looped()
                             .set_weight(0.5f)
                             .set_time(start_time(i, clip));
                if (clip == 1) p.set_mask(mask);  // the run
                if (c.play_new(p) == anim::npos)
                    std::fprintf(stderr, "mask_bench: %s\n", c.last_error().message().c_str());
            }
        }
        frame();  // binds outside the timed loop
        for (const auto& c : controllers)
            if (!c->binding_errors().empty())
                std::fprintf(stderr, "mask_bench: %s\n", c->binding_errors()[0].message().c_str());
    }
    void frame() {
        const anim::update_report report = anim::update_and_evaluate_bones(controllers, dt);
        if (!report) std::fprintf(stderr, "mask_bench: %s\n", report.first_error().message().c_str());
    }
};

masked_crowd& fixture(const std::string& variant, std::size_t count) {
    static std::unique_ptr<masked_crowd> current;
    static std::string current_variant;
    static std::size_t current_count = 0;
    if (!current || current_variant != variant || current_count != count) {
        current.reset();
        current = std::make_unique<masked_crowd>(count, mask_of(variant));
        current_variant = variant;
        current_count = count;
    }
    return *current;
}

void run(benchmark::State& state, std::string variant) {
    const auto count = static_cast<std::size_t>(state.range(0));
    masked_crowd& c = fixture(variant, count);
    for (auto _ : state) {
        c.frame();
        benchmark::DoNotOptimize(c.last->local_transform());
    }
    state.counters["items"] = static_cast<double>(count * joint_count * 2);
}

// Instruction counting (callgrind, deterministic on a loaded machine): one function per
// variant, so that --toggle-collect='*measured_frame*' counts only the frames.
[[gnu::noipa]] void measured_frame_unmasked(masked_crowd& c) { c.frame(); }
[[gnu::noipa]] void measured_frame_upper_body(masked_crowd& c) { c.frame(); }
[[gnu::noipa]] void measured_frame_half_lower(masked_crowd& c) { c.frame(); }

void run_frames(std::size_t count, int frames) {
    for (const char* variant : {"unmasked", "upper_body", "half_lower"}) {
        masked_crowd c(count, mask_of(variant));
        const std::string_view v(variant);
        for (int f = 0; f < frames; ++f) {
            if (v == "unmasked")
                measured_frame_unmasked(c);
            else if (v == "upper_body")
                measured_frame_upper_body(c);
            else
                measured_frame_half_lower(c);
        }
        benchmark::DoNotOptimize(c.last->local_transform());
    }
    std::printf("%d frames x %zu joint-instances per variant\n", frames, count * joint_count * 2);
}

}  // namespace

int main(int argc, char** argv) {
    // --frames=N [--chars=C]: no timing, N serial frames of each variant for callgrind.
    if (argc >= 2 && std::string_view(argv[1]).substr(0, 9) == "--frames=") {
        const bool chars_given = argc >= 3 && std::string_view(argv[2]).substr(0, 8) == "--chars=";
        run_frames(chars_given ? static_cast<std::size_t>(std::stoul(argv[2] + 8)) : 100,
                   std::stoi(std::string(argv[1] + 9)));
        return 0;
    }
    for (int count : {100, 1000})
        for (const char* variant : {"unmasked", "upper_body", "half_lower"})
            benchmark::RegisterBenchmark(variant, run, std::string(variant))
                ->ArgNames({"chars"})
                ->Arg(count)
                ->Unit(benchmark::kMicrosecond);
    return anim_bench::run_with_ratios(argc, argv, "unmasked");
}
