// Sampling cost of a compact clip against float clips of the same motion, per joint-instance
// (docs/compact_clips.md, "Sampling cost"): 01_01.bvh (assimp-testmodels), 64 instances at
// different phases playing forward at 60 Hz, every track sampled into local transforms.
//   float_original: the BVH clip as read, transform_track::sample per track;
//   float_reduced:  the same keys the compact clip keeps, as floats;
//   compact:        compact_animation::sample, decoding the 16-bit codes directly.
#include <anim/io/bvh.hpp>
#include <anim/resource/compact/compact_build.hpp>

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

constexpr std::size_t instances = 64;

struct clips {
    anim::animation original, reduced;
    anim::compact_animation compact;
};

const clips& the_clips() {
    static const clips c = [] {
        auto read = anim::io::read_bvh(std::string(ANIM_ASSIMP_MODELS_DIR) + "/BVH/01_01.bvh");
        if (!read) {
            std::fprintf(stderr, "compact_bench: %s\n", read.error().message().c_str());
            std::exit(1);
        }
        clips out;
        out.original = *read->animations.at(0);
        const auto times = out.original.transform_tracks()[0].times(anim::channel::rotation);
        anim::compact_settings settings;  // as tests/resource_compact_test.cpp
        settings.tolerance = 0.1f;
        settings.joint_radius = 5.0f;
        settings.frame_rate = 1.0f / (times[1] - times[0]);
        auto compact = anim::make_compact_animation(out.original, read->skeleton.nodes, settings);
        if (!compact) {
            std::fprintf(stderr, "compact_bench: %s\n", compact.error().message().c_str());
            std::exit(1);
        }
        out.compact = std::move(*compact);
        // The builder's own reduction: the same kept keys, as floats.
        out.reduced = out.original;
        anim::key_reduction_settings reduction;
        reduction.tolerance = out.compact.error_bound() - out.compact.quantisation_error();
        reduction.joint_radius = settings.joint_radius;
        if (!anim::reduce_keys(out.reduced, read->skeleton.nodes, reduction)) std::exit(1);
        return out;
    }();
    return c;
}

float phase(std::size_t i, float length) { return length * static_cast<float>(i) / static_cast<float>(instances); }

void float_clip(benchmark::State& state, const anim::animation& clip) {
    const auto& tracks = clip.transform_tracks();
    std::vector<std::vector<anim::transform_hint>> hints(instances, std::vector<anim::transform_hint>(tracks.size()));
    std::vector<anim::transform> out(tracks.size());
    float t = 0.0f;
    for (auto _ : state) {
        t += 1.0f / 60.0f;
        for (std::size_t i = 0; i < instances; ++i) {
            float at = t + phase(i, clip.length());
            at -= clip.length() * static_cast<float>(static_cast<int>(at / clip.length()));
            for (std::size_t k = 0; k < tracks.size(); ++k)
                tracks[k].sample(at, clip.length(), true, hints[i][k], out[k]);
            benchmark::DoNotOptimize(out.data());
        }
    }
    state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(instances * tracks.size()));
}

void BM_compact_float_original(benchmark::State& state) { float_clip(state, the_clips().original); }
void BM_compact_float_reduced(benchmark::State& state) { float_clip(state, the_clips().reduced); }

void BM_compact_compact(benchmark::State& state) {
    const anim::compact_animation& clip = the_clips().compact;
    std::vector<std::vector<anim::transform_hint>> hints(instances, clip.make_hints());
    std::vector<anim::transform> out(clip.track_count());
    float t = 0.0f;
    for (auto _ : state) {
        t += 1.0f / 60.0f;
        for (std::size_t i = 0; i < instances; ++i) {
            float at = t + phase(i, clip.length());
            at -= clip.length() * static_cast<float>(static_cast<int>(at / clip.length()));
            if (!clip.sample(at, hints[i], out, true)) state.SkipWithError("sample refused");
            benchmark::DoNotOptimize(out.data());
        }
    }
    state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(instances * clip.track_count()));
}

}  // namespace

BENCHMARK(BM_compact_float_original);
BENCHMARK(BM_compact_float_reduced);
BENCHMARK(BM_compact_compact);
