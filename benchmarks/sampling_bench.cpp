// Cost of sampling one track, in ns per sample, next to a naive peer measured in the same run
// so that figures can be quoted as ratios (absolute numbers depend on the machine).
//
//   transform track: 30 keys, position + rotation + scale, linear, looped
//   float variant track: 30 keys, linear, looped
//
// Access patterns: forward playback (small dt, hint reused), random access over precomputed
// times with a fresh hint per sample or with one hint reused across the jumps.
//
// The naive peer is what one writes without a library: array-of-structs keys, std::upper_bound
// on every sample, glm::mix / glm::slerp, the same looping rule. It is checked against the
// library before measuring, so both compute the same values.

#include <anim/resource/animation.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

namespace {

constexpr int key_count = 30;
constexpr float length = 1.0f;
constexpr float dt = 1.0f / 600.0f;         // ~20 samples per key interval: forward playback
constexpr std::size_t random_count = 4096;  // power of two

/// Key times: roughly even, slightly irregular, last key before `length` so the wrap is used.
float key_time(int i) { return (static_cast<float>(i) + 0.3f * static_cast<float>(i % 2)) / (key_count + 0.5f); }

// --- naive peer ----------------------------------------------------------------------------

struct naive_transform_key {
    float time;
    glm::vec3 position;
    glm::quat rotation;
    glm::vec3 scale;
};

struct naive_transform_track {
    std::vector<naive_transform_key> keys;

    anim::transform sample(float t, bool looped) const {
        t = std::clamp(t, 0.0f, length);
        const auto it = std::upper_bound(keys.begin(), keys.end(), t,
                                         [](float v, const naive_transform_key& k) { return v < k.time; });
        const naive_transform_key *a, *b;
        float f;
        if (it == keys.begin() || it == keys.end()) {
            // Before the first or after the last key: hold, or wrap last -> first when looped.
            if (!looped) {
                const auto& k = it == keys.begin() ? keys.front() : keys.back();
                return {k.position, k.rotation, k.scale};
            }
            a = &keys.back();
            b = &keys.front();
            const float span = length - a->time + b->time;
            const float elapsed = it == keys.end() ? t - a->time : t + (length - a->time);
            f = elapsed / span;
        } else {
            b = &*it;
            a = b - 1;
            f = (t - a->time) / (b->time - a->time);
        }
        return {glm::mix(a->position, b->position, f), glm::slerp(a->rotation, b->rotation, f),
                glm::mix(a->scale, b->scale, f)};
    }
};

struct naive_float_track {
    std::vector<std::pair<float, float>> keys;

    float sample(float t, bool looped) const {
        t = std::clamp(t, 0.0f, length);
        const auto it = std::upper_bound(keys.begin(), keys.end(), t,
                                         [](float v, const std::pair<float, float>& k) { return v < k.first; });
        if (it == keys.begin() || it == keys.end()) {
            if (!looped) return it == keys.begin() ? keys.front().second : keys.back().second;
            const auto& a = keys.back();
            const auto& b = keys.front();
            const float elapsed = it == keys.end() ? t - a.first : t + (length - a.first);
            return a.second + (b.second - a.second) * (elapsed / (length - a.first + b.first));
        }
        const auto& b = *it;
        const auto& a = *(it - 1);
        return a.second + (b.second - a.second) * ((t - a.first) / (b.first - a.first));
    }
};

// --- data ----------------------------------------------------------------------------------

struct fixture {
    anim::animation animation{"bench"};
    anim::transform_track* transform = nullptr;
    const anim::animation::variant_track* floats = nullptr;
    naive_transform_track naive_transform;
    naive_float_track naive_floats;
    std::vector<float> random_times;

    fixture() {
        if (!animation.set_length(length).ok()) std::abort();
        transform = &animation.add_transform_track("bone");
        auto f = animation.add_variant_track<float>("value");
        if (!f.ok()) std::abort();
        std::mt19937 rng(2024);
        std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
        for (int i = 0; i < key_count; ++i) {
            const float t = key_time(i);
            const glm::vec3 p(unit(rng), unit(rng), unit(rng));
            const glm::quat r = glm::angleAxis(3.0f * unit(rng), glm::normalize(glm::vec3(unit(rng), unit(rng), 1.0f)));
            const glm::vec3 s(1.0f + 0.5f * unit(rng));
            const float v = unit(rng);
            if (!transform->add_key({t, p, r, s}).ok() || !f->add_key(t, v).ok()) std::abort();
            naive_transform.keys.push_back({t, p, glm::normalize(r), s});
            naive_floats.keys.emplace_back(t, v);
        }
        floats = &f->track();
        std::uniform_real_distribution<float> time(0.0f, length);
        for (std::size_t i = 0; i < random_count; ++i) random_times.push_back(time(rng));
        check();
    }

    /// Both sides compute the same thing, or the comparison means nothing.
    void check() const {
        anim::transform_hint th;
        anim::frame_hint fh;
        const auto close = [](float a, float b) { return std::fabs(a - b) <= 1e-4f; };
        for (float t = -0.1f; t <= length + 0.1f; t += dt) {
            for (bool looped : {false, true}) {
                const anim::transform a = transform->sample(t, length, looped, th);
                const anim::transform b = naive_transform.sample(t, looped);
                const float fa = floats->sample_as<float>(t, length, looped, fh);
                const float fb = naive_floats.sample(t, looped);
                if (!close(a.position.x, b.position.x) || !close(a.scale.y, b.scale.y) ||
                    !(std::fabs(std::fabs(glm::dot(a.rotation, b.rotation)) - 1.0f) <= 1e-4f) || !close(fa, fb)) {
                    std::fprintf(stderr, "sampling_bench: library and naive peer disagree at t=%g\n", double(t));
                    std::abort();
                }
            }
        }
    }
};

const fixture& data() {
    static const fixture f;
    return f;
}

// --- transform track -----------------------------------------------------------------------

void BM_transform_forward_hinted(benchmark::State& state) {
    const auto& d = data();
    anim::transform_hint hint;
    anim::transform out;
    float t = 0.0f;
    for (auto _ : state) {
        t += dt;
        if (t >= length) t -= length;
        d.transform->sample(t, length, true, hint, out);
        benchmark::DoNotOptimize(out);
    }
}
BENCHMARK(BM_transform_forward_hinted);

void BM_transform_forward_naive(benchmark::State& state) {
    const auto& d = data();
    float t = 0.0f;
    for (auto _ : state) {
        t += dt;
        if (t >= length) t -= length;
        anim::transform out = d.naive_transform.sample(t, true);
        benchmark::DoNotOptimize(out);
    }
}
BENCHMARK(BM_transform_forward_naive);

void BM_transform_random_fresh_hint(benchmark::State& state) {
    const auto& d = data();
    anim::transform out;
    std::size_t i = 0;
    for (auto _ : state) {
        anim::transform_hint hint;
        d.transform->sample(d.random_times[i], length, true, hint, out);
        benchmark::DoNotOptimize(out);
        i = (i + 1) & (random_count - 1);
    }
}
BENCHMARK(BM_transform_random_fresh_hint);

void BM_transform_random_reused_hint(benchmark::State& state) {
    const auto& d = data();
    anim::transform_hint hint;
    anim::transform out;
    std::size_t i = 0;
    for (auto _ : state) {
        d.transform->sample(d.random_times[i], length, true, hint, out);
        benchmark::DoNotOptimize(out);
        i = (i + 1) & (random_count - 1);
    }
}
BENCHMARK(BM_transform_random_reused_hint);

void BM_transform_random_naive(benchmark::State& state) {
    const auto& d = data();
    std::size_t i = 0;
    for (auto _ : state) {
        anim::transform out = d.naive_transform.sample(d.random_times[i], true);
        benchmark::DoNotOptimize(out);
        i = (i + 1) & (random_count - 1);
    }
}
BENCHMARK(BM_transform_random_naive);

// --- float variant track -------------------------------------------------------------------

void BM_float_forward_hinted(benchmark::State& state) {
    const auto& d = data();
    anim::frame_hint hint;
    float t = 0.0f;
    for (auto _ : state) {
        t += dt;
        if (t >= length) t -= length;
        float v = d.floats->sample_as<float>(t, length, true, hint);
        benchmark::DoNotOptimize(v);
    }
}
BENCHMARK(BM_float_forward_hinted);

/// Through the type-erased entry point (std::variant out value, as the controller uses).
void BM_float_forward_hinted_variant(benchmark::State& state) {
    const auto& d = data();
    anim::frame_hint hint;
    anim::animation::value_type out = 0.0f;
    float t = 0.0f;
    for (auto _ : state) {
        t += dt;
        if (t >= length) t -= length;
        d.floats->sample(t, length, true, hint, out);
        benchmark::DoNotOptimize(out);
    }
}
BENCHMARK(BM_float_forward_hinted_variant);

void BM_float_forward_naive(benchmark::State& state) {
    const auto& d = data();
    float t = 0.0f;
    for (auto _ : state) {
        t += dt;
        if (t >= length) t -= length;
        float v = d.naive_floats.sample(t, true);
        benchmark::DoNotOptimize(v);
    }
}
BENCHMARK(BM_float_forward_naive);

void BM_float_random_fresh_hint(benchmark::State& state) {
    const auto& d = data();
    std::size_t i = 0;
    for (auto _ : state) {
        anim::frame_hint hint;
        float v = d.floats->sample_as<float>(d.random_times[i], length, true, hint);
        benchmark::DoNotOptimize(v);
        i = (i + 1) & (random_count - 1);
    }
}
BENCHMARK(BM_float_random_fresh_hint);

void BM_float_random_reused_hint(benchmark::State& state) {
    const auto& d = data();
    anim::frame_hint hint;
    std::size_t i = 0;
    for (auto _ : state) {
        float v = d.floats->sample_as<float>(d.random_times[i], length, true, hint);
        benchmark::DoNotOptimize(v);
        i = (i + 1) & (random_count - 1);
    }
}
BENCHMARK(BM_float_random_reused_hint);

void BM_float_random_naive(benchmark::State& state) {
    const auto& d = data();
    std::size_t i = 0;
    for (auto _ : state) {
        float v = d.naive_floats.sample(d.random_times[i], true);
        benchmark::DoNotOptimize(v);
        i = (i + 1) & (random_count - 1);
    }
}
BENCHMARK(BM_float_random_naive);

// --- rotation interpolation: fast_slerp (default) against exact slerp -------------------------

/// Random unit quaternion pairs and factors, the same for both functions.
struct rotation_pairs {
    std::vector<glm::quat> a, b;
    std::vector<float> t;
    rotation_pairs() {
        std::mt19937 rng(7);
        std::normal_distribution<float> n(0.0f, 1.0f);
        std::uniform_real_distribution<float> f(0.0f, 1.0f);
        for (std::size_t i = 0; i < random_count; ++i) {
            a.push_back(glm::normalize(glm::quat(n(rng), n(rng), n(rng), n(rng))));
            b.push_back(glm::normalize(glm::quat(n(rng), n(rng), n(rng), n(rng))));
            t.push_back(f(rng));
        }
    }
};

const rotation_pairs& pairs() {
    static const rotation_pairs p;
    return p;
}

void BM_rotation_exact_slerp(benchmark::State& state) {
    const auto& p = pairs();
    std::size_t i = 0;
    for (auto _ : state) {
        glm::quat q = anim::slerp_shortest(p.a[i], p.b[i], p.t[i]);
        benchmark::DoNotOptimize(q);
        i = (i + 1) & (random_count - 1);
    }
}
BENCHMARK(BM_rotation_exact_slerp);

void BM_rotation_fast_slerp(benchmark::State& state) {
    const auto& p = pairs();
    std::size_t i = 0;
    for (auto _ : state) {
        glm::quat q = anim::fast_slerp(p.a[i], p.b[i], p.t[i]);
        benchmark::DoNotOptimize(q);
        i = (i + 1) & (random_count - 1);
    }
}
BENCHMARK(BM_rotation_fast_slerp);

/// The transform track of BM_transform_forward_hinted with exact slerp on its rotation channel.
void BM_transform_forward_hinted_exact_slerp(benchmark::State& state) {
    static const anim::transform_track exact = [] {
        anim::transform_track t = *data().transform;
        t.set_interpolation(anim::channel::rotation, anim::interpolation::linear_exact);
        return t;
    }();
    anim::transform_hint hint;
    anim::transform out;
    float t = 0.0f;
    for (auto _ : state) {
        t += dt;
        if (t >= length) t -= length;
        exact.sample(t, length, true, hint, out);
        benchmark::DoNotOptimize(out);
    }
}
BENCHMARK(BM_transform_forward_hinted_exact_slerp);

}  // namespace
