// Compact clips against float clips and ozz-animation 0.16 (docs/benchmarks.md, "Compact
// clips"; docs/compact_clips.md, "Against ozz-animation"): for 01_01.bvh (assimp-testmodels)
// and the crowd's walk and jog clips (crowd_data.hpp), the same measurement for every form:
//   bytes:     float keys as stored (4-byte time + 12 or 16 bytes of value), compact bytes(),
//              ozz's animation.size();
//   error:     model-space distance to the float clip as read, at 240 samples a second, of
//              every joint and of the three points one joint radius along its axes;
//   sampling:  64 instances at different phases playing forward at 60 Hz, every joint of the
//              skeleton sampled into local transforms, CPU time per joint-instance.
// Forms: "float" (transform_track::sample per track), "compact" (compact_animation::sample),
// "ozz" (AnimationOptimizer at the tolerance whose measured largest error matches the compact
// clip's, AnimationBuilder, SamplingJob; only with ANIM_OZZ_ROOT).
#include "crowd_data.hpp"
#include "ratio_report.hpp"

#include <anim/core/transform_math.hpp>
#include <anim/io/bvh.hpp>
#include <anim/resource/compact/compact_build.hpp>

#if defined(ANIM_BENCH_HAS_OZZ)
#include "compact_ozz.hpp"
#endif

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace {

constexpr std::size_t instances = 64;
constexpr float measure_rate = 240.0f;  // on every 120 Hz key and half-way between

struct bench_joint {
    std::string name;
    std::size_t parent = anim::npos;
    anim::transform rest;
};

struct error_stats {
    float max = 0.0f;
    double mean = 0.0;
};

struct bench_case {
    std::string name;
    anim::animation original;
    std::vector<bench_joint> joints;
    float tolerance = 0.0f, radius = 0.0f;
    std::vector<std::size_t> track_of_joint;  ///< float clip track per joint, npos: rest pose
    anim::compact_animation compact;
    std::vector<std::size_t> compact_track_of_joint;
#if defined(ANIM_BENCH_HAS_OZZ)
    std::unique_ptr<compact_ozz::form> ozz;
    float ozz_tolerance = 0.0f;
#endif
};

using sampler = std::function<void(float, std::vector<anim::transform>&)>;

/// Joint positions and the three radius points of every joint, in model space.
void model_points(const bench_case& c, const std::vector<anim::transform>& local, std::vector<glm::vec3>& points) {
    std::vector<anim::transform> world(c.joints.size());
    points.clear();
    for (std::size_t j = 0; j < c.joints.size(); ++j) {
        const std::size_t p = c.joints[j].parent;
        world[j] = p == anim::npos ? local[j] : anim::detail::compose(world[p], local[j]);
        points.push_back(world[j].position);
        for (int axis = 0; axis < 3; ++axis) {
            glm::vec3 offset(0.0f);
            offset[axis] = c.radius;
            points.push_back(world[j].position + world[j].rotation * (world[j].scale * offset));
        }
    }
}

void sample_float(const bench_case& c, float t, std::vector<anim::transform>& local) {
    local.resize(c.joints.size());
    for (std::size_t j = 0; j < c.joints.size(); ++j) {
        local[j] = c.joints[j].rest;
        if (c.track_of_joint[j] != anim::npos) {
            anim::transform_hint hint;
            c.original.transform_tracks()[c.track_of_joint[j]].sample(t, c.original.length(), false, hint, local[j]);
        }
    }
}

error_stats measure(const bench_case& c, const sampler& sample) {
    error_stats e;
    std::vector<anim::transform> reference, other;
    std::vector<glm::vec3> a, b;
    const int samples = std::max(1, static_cast<int>(std::lround(c.original.length() * measure_rate)));
    std::size_t count = 0;
    for (int i = 0; i <= samples; ++i) {
        const float t = c.original.length() * static_cast<float>(i) / static_cast<float>(samples);
        sample_float(c, t, reference);
        sample(t, other);
        model_points(c, reference, a);
        model_points(c, other, b);
        for (std::size_t p = 0; p < a.size(); ++p) {
            const float d = glm::length(a[p] - b[p]);
            e.max = std::max(e.max, d);
            e.mean += static_cast<double>(d);
            ++count;
        }
    }
    e.mean /= static_cast<double>(std::max<std::size_t>(count, 1));
    return e;
}

sampler compact_sampler(const bench_case& c) {
    return [&c](float t, std::vector<anim::transform>& local) {
        std::vector<anim::transform> tracks(c.compact.track_count());
        auto context = c.compact.make_context();
        if (!c.compact.sample(t, context, tracks)) std::abort();
        local.resize(c.joints.size());
        for (std::size_t j = 0; j < c.joints.size(); ++j) {
            local[j] = c.joints[j].rest;
            const std::size_t k = c.compact_track_of_joint[j];
            if (k == anim::npos) continue;
            const anim::compact_track& ct = c.compact.track(k);
            if (ct.position.count > 0) local[j].position = tracks[k].position;
            if (ct.rotation.count > 0) local[j].rotation = tracks[k].rotation;
            if (ct.scale.count > 0) local[j].scale = tracks[k].scale;
        }
    };
}

std::size_t float_bytes(const anim::animation& clip) {
    std::size_t n = 0;
    for (const auto& track : clip.transform_tracks())
        n += track.positions().size() * 16 + track.rotations().size() * 20 + track.scales().size() * 16;
    return n;
}
std::size_t float_keys(const anim::animation& clip) {
    std::size_t n = 0;
    for (const auto& track : clip.transform_tracks())
        n += track.positions().size() + track.rotations().size() + track.scales().size();
    return n;
}

void finish(bench_case& c, float frame_rate) {
    for (const bench_joint& j : c.joints) {
        std::size_t found = anim::npos;
        const auto& tracks = c.original.transform_tracks();
        for (std::size_t n = 0; n < tracks.size() && found == anim::npos; ++n)
            if (tracks[n].name() == j.name) found = n;
        c.track_of_joint.push_back(found);
    }
    anim::compact_settings settings;
    settings.tolerance = c.tolerance;
    settings.joint_radius = c.radius;
    settings.frame_rate = frame_rate;
    auto compact = anim::make_compact_animation(c.original, c.joints, settings);
    if (!compact) {
        std::fprintf(stderr, "compact_bench: %s\n", compact.error().message().c_str());
        std::exit(1);
    }
    c.compact = std::move(*compact);
    for (const bench_joint& j : c.joints) c.compact_track_of_joint.push_back(c.compact.find_track(j.name));
}

std::vector<bench_case>& cases() {
    static std::vector<bench_case> all = [] {
        std::vector<bench_case> out;
        {
            auto read = anim::io::read_bvh(std::string(ANIM_ASSIMP_MODELS_DIR) + "/BVH/01_01.bvh");
            if (!read) {
                std::fprintf(stderr, "compact_bench: %s\n", read.error().message().c_str());
                std::exit(1);
            }
            bench_case c;
            c.name = "01_01";
            c.original = *read->animations.at(0);
            for (const auto& n : read->skeleton.nodes) c.joints.push_back({n.name, n.parent, n.rest});
            c.tolerance = 0.1f;  // as tests/resource_compact_test.cpp: file units, hips ~17 high
            c.radius = 5.0f;
            const auto times = c.original.transform_tracks()[0].times(anim::channel::rotation);
            finish(c, 1.0f / (times[1] - times[0]));
            out.push_back(std::move(c));
        }
        for (int k = 0; k < 2; ++k) {
            bench_case c;
            c.name = k == 0 ? "walk" : "jog";
            c.original = *crowd_data::clips()[static_cast<std::size_t>(k)];
            for (const auto& j : crowd_data::joints())
                c.joints.push_back({j.name, j.parent < 0 ? anim::npos : static_cast<std::size_t>(j.parent), {}});
            c.tolerance = 0.01f;  // metres: 1 cm (15-bit rotations alone may err 2.5 mm on its 4 m chains)
            c.radius = 0.1f;
            finish(c, crowd_data::key_rate);
            out.push_back(std::move(c));
        }
        return out;
    }();
    return all;
}

#if defined(ANIM_BENCH_HAS_OZZ)
std::vector<compact_ozz::joint> ozz_joints(const bench_case& c) {
    std::vector<compact_ozz::joint> out;
    for (const bench_joint& j : c.joints) out.push_back({j.name, j.parent, j.rest});
    return out;
}
sampler ozz_sampler(compact_ozz::form& form) {
    return [&form](float t, std::vector<anim::transform>& local) { form.sample_local(t, local); };
}
#endif

void print_table(const std::string& only = {}) {
    std::printf("%-6s %-28s %9s %11s %9s %11s %11s\n", "clip", "form", "keys", "bytes", "B/key", "max error",
                "mean error");
    for (bench_case& c : cases()) {
        if (!only.empty() && c.name != only) continue;
        const std::size_t keys = float_keys(c.original);
        const auto row = [&](const std::string& form, std::size_t bytes, const error_stats& e) {
            std::printf("%-6s %-28s %9zu %11zu %9.2f %11.5f %11.6f\n", c.name.c_str(), form.c_str(), keys, bytes,
                        static_cast<double>(bytes) / static_cast<double>(keys), static_cast<double>(e.max), e.mean);
        };
        row("float", float_bytes(c.original), error_stats{});
        const error_stats ours = measure(c, compact_sampler(c));
        row("compact (bound " + std::to_string(c.compact.error_bound()).substr(0, 7) + ")", c.compact.bytes(), ours);
        std::printf("%-6s   compact: %zu keys kept, %zu frame groups, %zu frames stored\n", c.name.c_str(),
                    c.compact.key_count(), c.compact.group_count(), c.compact.parts().frames.size());
#if defined(ANIM_BENCH_HAS_OZZ)
        const auto joints = ozz_joints(c);
        error_stats ozz_same;
        {
            auto same = compact_ozz::make_form(c.original, joints, c.tolerance, c.radius, 0);
            ozz_same = measure(c, ozz_sampler(*same));
            row("ozz, same tolerance", same->bytes(), ozz_same);
        }
        // The largest ozz tolerance whose measured largest error stays within ours: bisection
        // on a log scale between 1/1000 and 10 times our tolerance. Below some tolerance ozz
        // keeps every key and its error is its quantisation's: then no tolerance matches.
        float lo = c.tolerance * 0.001f, hi = c.tolerance * 10.0f;
        bool matched = false;
        for (int step = 0; step < 14; ++step) {
            const float mid = std::sqrt(lo * hi);
            auto form = compact_ozz::make_form(c.original, joints, mid, c.radius, 0);
            if (measure(c, ozz_sampler(*form)).max <= ours.max) {
                lo = mid;
                matched = true;
            } else {
                hi = mid;
            }
        }
        c.ozz_tolerance = lo;
        c.ozz = compact_ozz::make_form(c.original, joints, lo, c.radius, instances);
        row("ozz, tolerance " + std::to_string(lo).substr(0, 8) + (matched ? " (max <= ours)" : " (its least error)"),
            c.ozz->bytes(), measure(c, ozz_sampler(*c.ozz)));
        // And the other way round: our largest tolerance whose measured error stays within
        // ozz's at the same tolerance, bisected between ours and 100 times ours.
        float ours_lo = c.tolerance, ours_hi = c.tolerance * 100.0f;
        bench_case coarse;
        for (int step = 0; step < 10; ++step) {
            const float mid = std::sqrt(ours_lo * ours_hi);
            bench_case trial;
            trial.name = c.name;
            trial.original = c.original;
            trial.joints = c.joints;
            trial.tolerance = mid;
            trial.radius = c.radius;
            finish(trial, c.compact.frame_rate());
            if (measure(trial, compact_sampler(trial)).max <= ozz_same.max) {
                ours_lo = mid;
                coarse = std::move(trial);
            } else {
                ours_hi = mid;
            }
        }
        if (!coarse.joints.empty())
            row("compact, tolerance " + std::to_string(ours_lo).substr(0, 6) + " (max <= ozz's)",
                coarse.compact.bytes(), measure(coarse, compact_sampler(coarse)));
#endif
    }
    std::fflush(stdout);
}

float phase(std::size_t i, float length) { return length * static_cast<float>(i) / static_cast<float>(instances); }
float wrapped(float t, std::size_t i, float length) {
    float at = t + phase(i, length);
    return at - length * static_cast<float>(static_cast<int>(at / length));
}

// One frame of every instance, per form: not inlined, so that callgrind can count the
// instructions of exactly this (--toggle-collect=frame_*, see docs/benchmarks.md).
struct float_state {
    std::vector<std::vector<anim::transform_hint>> hints;
    std::vector<anim::transform> out;
};
[[gnu::noinline]] void frame_float(const bench_case& c, float t, float_state& s) {
    const auto& tracks = c.original.transform_tracks();
    const float length = c.original.length();
    for (std::size_t i = 0; i < instances; ++i) {
        const float at = wrapped(t, i, length);
        for (std::size_t n = 0; n < tracks.size(); ++n) tracks[n].sample(at, length, true, s.hints[i][n], s.out[n]);
        benchmark::DoNotOptimize(s.out.data());
    }
}
float_state make_float_state(const bench_case& c) {
    const std::size_t n = c.original.transform_tracks().size();
    return {std::vector<std::vector<anim::transform_hint>>(instances, std::vector<anim::transform_hint>(n)),
            std::vector<anim::transform>(n)};
}

struct compact_state {
    std::vector<anim::compact_context> contexts;
    std::vector<anim::transform> out;
};
[[gnu::noinline]] bool frame_compact(const bench_case& c, float t, compact_state& s) {
    bool ok = true;
    for (std::size_t i = 0; i < instances; ++i) {
        ok = c.compact.sample(wrapped(t, i, c.compact.length()), s.contexts[i], s.out, true).ok() && ok;
        benchmark::DoNotOptimize(s.out.data());
    }
    return ok;
}
compact_state make_compact_state(const bench_case& c) {
    return {std::vector<anim::compact_context>(instances, c.compact.make_context()),
            std::vector<anim::transform>(c.compact.track_count())};
}

#if defined(ANIM_BENCH_HAS_OZZ)
[[gnu::noinline]] void frame_ozz(bench_case& c, float t) {
    for (std::size_t i = 0; i < instances; ++i) c.ozz->sample_instance(i, wrapped(t, i, c.original.length()));
}
#endif

void BM_float(benchmark::State& state, std::size_t k) {
    const bench_case& c = cases()[k];
    float_state s = make_float_state(c);
    float t = 0.0f;
    for (auto _ : state) frame_float(c, t += 1.0f / 60.0f, s);
    state.counters["items"] = static_cast<double>(instances * c.joints.size());
}

void BM_compact(benchmark::State& state, std::size_t k) {
    const bench_case& c = cases()[k];
    compact_state s = make_compact_state(c);
    float t = 0.0f;
    for (auto _ : state)
        if (!frame_compact(c, t += 1.0f / 60.0f, s)) state.SkipWithError("refused");
    state.counters["items"] = static_cast<double>(instances * c.joints.size());
}

#if defined(ANIM_BENCH_HAS_OZZ)
void BM_ozz(benchmark::State& state, std::size_t k) {
    bench_case& c = cases()[k];
    float t = 0.0f;
    for (auto _ : state) frame_ozz(c, t += 1.0f / 60.0f);
    state.counters["items"] = static_cast<double>(instances * c.joints.size());
}
#endif

/// --frames=N CLIP: instead of the benchmarks, N frames of every form of one clip (for callgrind).
void run_frames(int frames, const std::string& only) {
    for (bench_case& c : cases()) {
        if (c.name != only) continue;
        float_state fs = make_float_state(c);
        compact_state cs = make_compact_state(c);
        float t = 0.0f;
        for (int f = 0; f < frames; ++f) frame_float(c, t += 1.0f / 60.0f, fs);
        t = 0.0f;
        for (int f = 0; f < frames; ++f)
            if (!frame_compact(c, t += 1.0f / 60.0f, cs)) std::abort();
#if defined(ANIM_BENCH_HAS_OZZ)
        t = 0.0f;
        for (int f = 0; f < frames; ++f) frame_ozz(c, t += 1.0f / 60.0f);
#endif
        std::printf("%s: %d frames of %zu instances x %zu joints per form\n", c.name.c_str(), frames, instances,
                    c.joints.size());
    }
}

}  // namespace

int main(int argc, char** argv) {
    if (argc > 2 && std::string(argv[1]).rfind("--frames=", 0) == 0) {
        print_table(argv[2]);
        run_frames(std::atoi(argv[1] + 9), argv[2]);
        return 0;
    }
    print_table();
    for (std::size_t k = 0; k < cases().size(); ++k) {
        const std::string& name = cases()[k].name;
        benchmark::RegisterBenchmark(("float/" + name).c_str(), BM_float, k);
        benchmark::RegisterBenchmark(("compact/" + name).c_str(), BM_compact, k);
#if defined(ANIM_BENCH_HAS_OZZ)
        benchmark::RegisterBenchmark(("ozz/" + name).c_str(), BM_ozz, k);
#endif
    }
    return anim_bench::run_with_ratios(argc, argv, "float");
}
