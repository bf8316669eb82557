// Crowd (docs/benchmarks.md): characters with a 67-joint human skeleton, each sampling two
// looped clips of dense 30 Hz keys (41 and 25 keys per track) at its own time and blending
// them 50/50 into its local pose. 100, 1,000 and 10,000 characters, 1 and 2 threads. Three
// variants (four with ozz) measured in the same run:
//   embedded       anim controllers on the embedded scene graph (one node per joint)
//   pose_array     anim controllers on a minimal adapter whose skeletons are flat pose arrays
//   reference_loop a hand-written loop: clip keys in per-channel arrays, one cursor per clip
//                  and character, lerp/nlerp, blend into a pose array (the in-run peer,
//                  standing in for ozz-animation where ozz is not built)
//   ozz            ozz-animation's SamplingJob and BlendingJob (crowd_ozz.cpp), only when
//                  CMake finds ozz (ANIM_OZZ_ROOT, docs/benchmarks.md)
//   embedded_compact, pose_array_compact
//                  the same two crowds with both clips in compact form (attach_compact, the
//                  compact bench's 1 cm tolerance; docs/benchmarks.md, "Crowd with compact clips")
// One iteration is one frame: anim::update_and_evaluate_bones, i.e. update() and then the
// deferred bone evaluation of each character as one job, serially or through a thread-pool
// executor. The summary prints ns per
// joint-instance (characters x 67 joints x 2 clip instances) and ms per frame.

#include "crowd_data.hpp"
#ifdef ANIM_BENCH_HAS_OZZ
#include "crowd_ozz.hpp"
#endif
#include "ratio_report.hpp"

#include <anim/anim.hpp>
#include <anim/executors/thread_pool.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <time.h>

namespace {

using namespace crowd_data;

struct deferred_bones : anim::default_policies {
    static constexpr bool defer_bone_evaluation = true;
};

// --- a minimal adapter: skeletons are flat pose arrays ---------------------------------------

struct pose_character {
    std::array<anim::transform, joint_count> pose{};
};

/// Each character is a root node (joint -1) with the skeleton's joints below it; a joint's
/// pose lives in its character's array. No per-node objects, no names stored per character.
class pose_array_adapter {
public:
    struct node_handle {
        pose_character* character = nullptr;
        int joint = -1;
        friend bool operator==(const node_handle&, const node_handle&) = default;
    };
    using skeleton_handle = pose_character*;
    using attribute_handle = int;
    using value_types = anim::default_value_types;

    std::string_view name(node_handle n) const noexcept {
        return n.joint < 0 ? std::string_view("character")
                           : std::string_view(joints()[static_cast<std::size_t>(n.joint)].name);
    }
    node_handle parent(node_handle n) const noexcept {
        if (n.joint < 0) return {};
        return {n.character, joints()[static_cast<std::size_t>(n.joint)].parent};
    }
    std::size_t child_count(node_handle n) const noexcept { return children()[index(n)].size(); }
    node_handle child(node_handle n, std::size_t i) const noexcept { return {n.character, children()[index(n)][i]}; }
    anim::transform local_transform(node_handle n) const noexcept {
        return n.joint < 0 ? anim::transform{} : n.character->pose[static_cast<std::size_t>(n.joint)];
    }
    void set_local_transform(node_handle n, const anim::transform& t) const noexcept {
        if (n.joint >= 0) n.character->pose[static_cast<std::size_t>(n.joint)] = t;
    }
    skeleton_handle skeleton(node_handle n) const noexcept { return n.joint < 0 ? n.character : nullptr; }
    std::size_t bone_count(skeleton_handle) const noexcept { return joint_count; }
    node_handle bone_node(skeleton_handle s, std::size_t i) const noexcept { return {s, static_cast<int>(i)}; }
    anim::transform bone_pose(skeleton_handle s, std::size_t i) const noexcept { return s->pose[i]; }
    void set_bone_pose(skeleton_handle s, std::size_t i, const anim::transform& t) const noexcept { s->pose[i] = t; }
    anim::result<attribute_handle> resolve_attribute(node_handle, const anim::attribute_path&, std::size_t) const {
        return anim::status{anim::errc::unresolved_binding, "the pose-array adapter has no attributes"};
    }
    void write_attribute(attribute_handle, const value_types::variant&) const noexcept {}
    std::uint64_t structure_version() const noexcept { return 0; }

private:
    /// Children per joint (index 0 is the character root, joint j is index j + 1).
    static const std::vector<std::vector<int>>& children() {
        static const std::vector<std::vector<int>> c = [] {
            std::vector<std::vector<int>> out(joint_count + 1);
            for (std::size_t j = 0; j < joint_count; ++j)
                out[static_cast<std::size_t>(joints()[j].parent + 1)].push_back(static_cast<int>(j));
            return out;
        }();
        return c;
    }
    static std::size_t index(node_handle n) noexcept { return static_cast<std::size_t>(n.joint + 1); }
};
static_assert(anim::scene_adapter<pose_array_adapter>);

// --- fixtures (one kept alive at a time: building 10,000 characters is not free) -------------

struct crowd {
    virtual ~crowd() = default;
    virtual void frame(const anim::thread_pool_executor* pool) = 0;
    virtual const anim::transform& probe() const = 0;
};

// --- compact cells: both clips with a compact form attached ------------------------------------

/// The compact bench's settings for the crowd's clips (benchmarks/compact_bench.cpp): 1 cm in
/// model space, a skin radius of 10 cm, the keys' own 30 Hz.
constexpr float compact_tolerance = 0.01f, compact_radius = 0.1f;

/// Copies of clips() with their compact forms attached; the largest error bound of the two.
struct compact_set {
    std::array<std::shared_ptr<anim::animation>, 2> clips;
    float bound = 0.0f;
};
const compact_set& compact_clips() {
    static const compact_set set = [] {
        compact_set out;
        std::vector<anim::io::skeleton_node> nodes;
        for (const joint_def& j : joints()) {
            anim::io::skeleton_node n;
            n.name = j.name;
            n.parent = j.parent < 0 ? anim::npos : static_cast<std::size_t>(j.parent);
            nodes.push_back(n);
        }
        anim::compact_settings settings;
        settings.tolerance = compact_tolerance;
        settings.joint_radius = compact_radius;
        settings.frame_rate = key_rate;
        for (std::size_t c = 0; c < 2; ++c) {
            auto compact = anim::make_compact_animation(*clips()[c], nodes, settings);
            out.clips[c] = std::make_shared<anim::animation>(*clips()[c]);
            if (!compact || !anim::attach_compact(*out.clips[c], std::move(*compact))) {
                std::fprintf(stderr, "crowd_bench: the compact form of clip %zu failed\n", c);
                std::exit(1);
            }
            out.bound = std::max(out.bound, out.clips[c]->compact_form()->error_bound());
        }
        return out;
    }();
    return set;
}

template <class Controller>
void play_both(Controller& ctrl, std::size_t i, bool compact = false) {
    const auto& set = compact ? compact_clips().clips : clips();
    for (int c = 0; c < 2; ++c)
        ctrl.play_new(anim::animation_parameters(set[static_cast<std::size_t>(c)])
                          .set_looped()
                          .set_weight(0.5f)
                          .set_time(start_time(i, c)));
}

/// One frame: each character is one job, update() and then its bones, on the calling thread
/// (serial executor) or spread over the pool in chunks of characters.
template <class Controllers>
void step_frame(Controllers& controllers, const anim::thread_pool_executor* pool) {
    const anim::update_report report = pool ? anim::update_and_evaluate_bones(controllers, dt, *pool)
                                            : anim::update_and_evaluate_bones(controllers, dt);
    if (!report) std::fprintf(stderr, "crowd_bench: %s\n", report.first_error().message().c_str());
}

struct embedded_crowd final : crowd {
    using controller = anim::basic_embedded_controller<anim::default_value_types, deferred_bones>;
    anim::scene scene;
    std::vector<std::unique_ptr<controller>> controllers;
    std::vector<anim::scene_node*> actors;
    anim::scene_node* last = nullptr;

    explicit embedded_crowd(std::size_t count, bool compact = false) {
        for (std::size_t i = 0; i < count; ++i) {
            auto& actor = *actors.emplace_back(&scene.root().create_child("character" + std::to_string(i)));
            auto& model = actor.add_animated_model();
            std::vector<anim::scene_node*> nodes;
            for (const joint_def& j : joints()) {
                anim::scene_node& parent = j.parent < 0 ? actor : *nodes[static_cast<std::size_t>(j.parent)];
                nodes.push_back(&parent.create_child(j.name));
                model.add_bone(*nodes.back());
            }
            last = nodes.back();
            play_both(*controllers.emplace_back(std::make_unique<controller>(scene, actor)), i, compact);
        }
        step_frame(controllers, nullptr);  // binds outside the timed loop
    }
    void frame(const anim::thread_pool_executor* pool) override { step_frame(controllers, pool); }
    const anim::transform& probe() const override { return last->local_transform(); }
};

struct pose_array_crowd final : crowd {
    using controller = anim::basic_animation_controller<pose_array_adapter, deferred_bones>;
    std::vector<pose_character> characters;
    std::vector<std::unique_ptr<controller>> controllers;

    explicit pose_array_crowd(std::size_t count, bool compact = false) : characters(count) {
        for (std::size_t i = 0; i < count; ++i)
            play_both(*controllers.emplace_back(std::make_unique<controller>(
                          pose_array_adapter{}, pose_array_adapter::node_handle{&characters[i], -1})),
                      i, compact);
        step_frame(controllers, nullptr);
    }
    void frame(const anim::thread_pool_executor* pool) override { step_frame(controllers, pool); }
    const anim::transform& probe() const override { return characters.back().pose[joint_count - 1]; }
};

/// The hand-written peer. Keys of a clip: one time array (all tracks share it) and, per
/// channel, values laid out joint-major; a forward cursor per clip and character.
struct reference_crowd final : crowd {
    struct clip_data {
        std::vector<float> times;
        std::vector<glm::vec3> positions, scales;  // [joint * keys + key]
        std::vector<glm::quat> rotations;
        float length = 0.0f;
        std::size_t keys = 0;
    };
    struct cursor {
        double time = 0.0;
        std::size_t key = 0;  ///< times[key] <= time < times[key + 1]
    };
    std::array<clip_data, 2> data;
    std::vector<std::array<cursor, 2>> cursors;
    std::vector<pose_character> characters;

    explicit reference_crowd(std::size_t count) : cursors(count), characters(count) {
        for (int c = 0; c < 2; ++c) {
            clip_data& d = data[static_cast<std::size_t>(c)];
            d.keys = static_cast<std::size_t>(clip_keys[c]);
            d.length = clip_length(c);
            for (std::size_t k = 0; k < d.keys; ++k) d.times.push_back(static_cast<float>(k) / key_rate);
            for (std::size_t j = 0; j < joint_count; ++j)
                for (int k = 0; k < clip_keys[c]; ++k) {
                    const anim::transform t = clip_key(c, j, k);
                    d.positions.push_back(t.position);
                    d.rotations.push_back(t.rotation);
                    d.scales.push_back(t.scale);
                }
        }
        for (std::size_t i = 0; i < count; ++i)
            for (int c = 0; c < 2; ++c) cursors[i][static_cast<std::size_t>(c)].time = start_time(i, c);
        frame(nullptr);
    }

    static float advance_cursor(const clip_data& d, cursor& cur) {
        cur.time += dt;
        if (cur.time >= d.length) cur.time -= d.length;
        const float t = static_cast<float>(cur.time);
        if (t < d.times[cur.key]) cur.key = 0;  // wrapped
        while (cur.key + 2 < d.keys && d.times[cur.key + 1] <= t) ++cur.key;
        return (t - d.times[cur.key]) / (d.times[cur.key + 1] - d.times[cur.key]);
    }

    static glm::quat nlerp(const glm::quat& a, const glm::quat& b, float f) {
        const float sign = glm::dot(a, b) < 0.0f ? -1.0f : 1.0f;
        return glm::normalize(a * (1.0f - f) + b * (sign * f));
    }

    void character(std::size_t i) {
        float f[2];
        std::size_t base[2];
        for (std::size_t c = 0; c < 2; ++c) {
            f[c] = advance_cursor(data[c], cursors[i][c]);
            base[c] = cursors[i][c].key;
        }
        anim::transform* pose = characters[i].pose.data();
        for (std::size_t j = 0; j < joint_count; ++j) {
            anim::transform s[2];
            for (std::size_t c = 0; c < 2; ++c) {
                const clip_data& d = data[c];
                const std::size_t k = j * d.keys + base[c];
                s[c].position = glm::mix(d.positions[k], d.positions[k + 1], f[c]);
                s[c].rotation = nlerp(d.rotations[k], d.rotations[k + 1], f[c]);
                s[c].scale = glm::mix(d.scales[k], d.scales[k + 1], f[c]);
            }
            pose[j] = {glm::mix(s[0].position, s[1].position, 0.5f), nlerp(s[0].rotation, s[1].rotation, 0.5f),
                       glm::mix(s[0].scale, s[1].scale, 0.5f)};
        }
    }

    void frame(const anim::thread_pool_executor* pool) override {
        if (pool)
            pool->run(characters.size(), [this](std::size_t i) { character(i); });
        else
            for (std::size_t i = 0; i < characters.size(); ++i) character(i);
    }
    const anim::transform& probe() const override { return characters.back().pose[joint_count - 1]; }
};

#ifdef ANIM_BENCH_HAS_OZZ
/// ozz-animation's jobs (crowd_ozz.cpp). probe() converts one joint out of ozz's SoA pose.
struct ozz_crowd final : crowd {
    std::unique_ptr<crowd_ozz::crowd_fixture> impl;
    std::size_t count;
    mutable anim::transform probed{};
    explicit ozz_crowd(std::size_t n) : impl(crowd_ozz::make_crowd_fixture(n)), count(n) {}
    void frame(const anim::thread_pool_executor* pool) override { impl->frame(pool); }
    const anim::transform& probe() const override {
        probed = impl->joint_pose(count - 1, joint_count - 1);
        return probed;
    }
};
#endif

std::unique_ptr<crowd> make_crowd(std::string_view variant, std::size_t count) {
#ifdef ANIM_BENCH_HAS_OZZ
    if (variant == "ozz") return std::make_unique<ozz_crowd>(count);
#endif
    if (variant == "embedded") return std::make_unique<embedded_crowd>(count);
    if (variant == "pose_array") return std::make_unique<pose_array_crowd>(count);
    if (variant == "embedded_compact") return std::make_unique<embedded_crowd>(count, true);
    if (variant == "pose_array_compact") return std::make_unique<pose_array_crowd>(count, true);
    return std::make_unique<reference_crowd>(count);
}

/// The fixture of the last (variant, count) asked for; benchmarks are registered so that the
/// thread counts of one fixture follow each other.
crowd& fixture(std::string_view variant, std::size_t count) {
    static std::unique_ptr<crowd> current;
    static std::string current_variant;
    static std::size_t current_count = 0;
    if (!current || current_variant != variant || current_count != count) {
        current.reset();
        current = make_crowd(variant, count);
        current_variant = std::string(variant);
        current_count = count;
    }
    return *current;
}

anim::thread_pool& pool() {
    static anim::thread_pool p(1);  // one worker + the calling thread = 2 threads
    return p;
}

void run_crowd(benchmark::State& state, std::string variant) {
    const auto count = static_cast<std::size_t>(state.range(0));
    const bool two_threads = state.range(1) == 2;
    crowd& c = fixture(variant, count);
    const anim::thread_pool_executor executor{pool()};
    for (auto _ : state) {
        c.frame(two_threads ? &executor : nullptr);
        benchmark::DoNotOptimize(c.probe());
    }
    state.counters["items"] = static_cast<double>(count * joint_count * 2);
}

// Instruction counting (callgrind): one function per variant (noipa: identical bodies must
// not be folded into one symbol), so that
// --toggle-collect='*measured_frame*' counts exactly the per-frame work (docs/benchmarks.md).
[[gnu::noipa]] void measured_frame_embedded(crowd& c) { c.frame(nullptr); }
[[gnu::noipa]] void measured_frame_pose_array(crowd& c) { c.frame(nullptr); }
[[gnu::noipa]] void measured_frame_reference_loop(crowd& c) { c.frame(nullptr); }
[[gnu::noipa]] void measured_frame_embedded_compact(crowd& c) { c.frame(nullptr); }
[[gnu::noipa]] void measured_frame_pose_array_compact(crowd& c) { c.frame(nullptr); }
#ifdef ANIM_BENCH_HAS_OZZ
[[gnu::noipa]] void measured_frame_ozz(crowd& c) { c.frame(nullptr); }
#endif

void run_frames(std::size_t count, int frames) {
    for (const char* variant : {"embedded", "pose_array", "reference_loop", "embedded_compact", "pose_array_compact"}) {
        const auto c = make_crowd(variant, count);
        const std::string_view v(variant);
        for (int f = 0; f < frames; ++f) {
            if (v == "embedded")
                measured_frame_embedded(*c);
            else if (v == "pose_array")
                measured_frame_pose_array(*c);
            else if (v == "embedded_compact")
                measured_frame_embedded_compact(*c);
            else if (v == "pose_array_compact")
                measured_frame_pose_array_compact(*c);
            else
                measured_frame_reference_loop(*c);
        }
        benchmark::DoNotOptimize(c->probe());
    }
#ifdef ANIM_BENCH_HAS_OZZ
    {
        const auto c = make_crowd("ozz", count);
        for (int f = 0; f < frames; ++f) measured_frame_ozz(*c);
        benchmark::DoNotOptimize(c->probe());
    }
#endif
    std::printf("%d frames x %zu joint-instances per variant, 1 thread\n", frames, count * joint_count * 2);
}

// --- where a 2-thread frame's time goes (docs/benchmarks.md, "Parallel frame") -------------

double thread_cpu_ms() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

/// Like thread_pool_executor, but adds each chunk's CPU time to its thread's account (slot 0
/// the calling thread, slot 1 the worker). CPU time does not count time the thread spent
/// preempted, so the busiest thread's account estimates a 2-thread frame on 2 free cores.
struct cpu_accounting_executor {
    std::thread::id caller;
    std::array<double, 2>* account;
    template <class Job>
    void run(std::size_t count, Job&& job) const {
        const std::size_t chunks = std::min<std::size_t>(count, (pool().size() + 1) * 4);
        if (chunks == 0) return;
        const std::size_t per_chunk = (count + chunks - 1) / chunks;
        pool().parallel_for(chunks, [&](std::size_t c) {
            const double start = thread_cpu_ms();
            for (std::size_t i = c * per_chunk; i < std::min(count, (c + 1) * per_chunk); ++i) job(i);
            (*account)[std::this_thread::get_id() == caller ? 0 : 1] += thread_cpu_ms() - start;
        });
    }
};

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

/// Per-thread CPU time of `frames` frames of `count` characters, medians: the serial frame,
/// the former frame structure (update() of every controller on the calling thread, then
/// evaluate_bones over the pool) and the current one (update_and_evaluate_bones on the pool).
template <class Crowd>
void print_thread_split(const char* variant, std::size_t count, int frames) {
    Crowd c(count);
    std::vector<double> serial, before_busiest, before_total, now_busiest, now_total;
    for (int f = 0; f < frames; ++f) {
        double start = thread_cpu_ms();
        c.frame(nullptr);
        serial.push_back(thread_cpu_ms() - start);

        std::array<double, 2> account{};
        const cpu_accounting_executor executor{std::this_thread::get_id(), &account};
        start = thread_cpu_ms();
        for (auto& controller : c.controllers) controller->update(dt).ignore();
        const double update = thread_cpu_ms() - start;
        anim::evaluate_bones(c.controllers, executor);
        before_busiest.push_back(update + std::max(account[0], account[1]));
        before_total.push_back(update + account[0] + account[1]);

        account = {};
        anim::update_and_evaluate_bones(c.controllers, dt, executor).ignore();
        now_busiest.push_back(std::max(account[0], account[1]));
        now_total.push_back(account[0] + account[1]);
    }
    std::printf(
        "%-10s %6zu chars: serial frame %.1f ms CPU | 2 threads, update loop then bones: busiest thread %.1f "
        "ms (total %.1f) | update_and_evaluate_bones: busiest thread %.1f ms (total %.1f)\n",
        variant, count, median(serial), median(before_busiest), median(before_total), median(now_busiest),
        median(now_total));
}

/// The variants must compute the same poses, or the comparison means nothing: a few frames
/// of a small crowd, every joint compared (the reference blends rotations by nlerp, anim by
/// slerp; at a factor of 0.5 they differ by far less than the tolerance).
bool variants_agree() {
    constexpr std::size_t count = 8;
    embedded_crowd embedded(count);
    pose_array_crowd array(count);
    reference_crowd reference(count);
    for (int f = 0; f < 45; ++f) {
        embedded.frame(nullptr);
        array.frame(nullptr);
        reference.frame(nullptr);
    }
    const auto close = [](const anim::transform& a, const anim::transform& b) {
        return glm::length(a.position - b.position) < 1e-4f &&
               std::abs(glm::dot(a.rotation, b.rotation)) > 1.0f - 1e-5f && glm::length(a.scale - b.scale) < 1e-4f;
    };
    for (std::size_t i = 0; i < count; ++i)
        for (std::size_t j = 0; j < joint_count; ++j) {
            const anim::transform& r = reference.characters[i].pose[j];
            const anim::transform& a = array.characters[i].pose[j];
            const anim::transform& e = embedded.controllers[i]->adapter().bone_pose(
                embedded.controllers[i]->adapter().skeleton(embedded.actors[i]), j);
            if (!close(r, a) || !close(r, e)) {
                std::fprintf(stderr, "crowd_bench: character %zu joint %zu (%s) differs between variants\n", i, j,
                             joints()[j].name);
                return false;
            }
        }
    // The 2-thread frame must give the serial frame's poses bit for bit.
    const anim::thread_pool_executor executor{pool()};
    embedded_crowd embedded_threaded(count);
    pose_array_crowd array_threaded(count);
    for (int f = 0; f < 45; ++f) {
        embedded_threaded.frame(&executor);
        array_threaded.frame(&executor);
    }
    for (std::size_t i = 0; i < count; ++i)
        for (std::size_t j = 0; j < joint_count; ++j) {
            const auto pose_of = [&](embedded_crowd& e) {
                return e.controllers[i]->adapter().bone_pose(e.controllers[i]->adapter().skeleton(e.actors[i]), j);
            };
            const anim::transform serial = pose_of(embedded), threaded = pose_of(embedded_threaded);
            if (std::memcmp(&serial, &threaded, sizeof serial) != 0 ||
                std::memcmp(&array.characters[i].pose[j], &array_threaded.characters[i].pose[j],
                            sizeof(anim::transform)) != 0) {
                std::fprintf(stderr, "crowd_bench: character %zu joint %zu differs between 1 and 2 threads\n", i, j);
                return false;
            }
        }
    // The compact cells: within the compact clips' error bound of the floats. The bound is a
    // model-space distance (docs/compact_clips.md, "The error budget"): a joint's local position
    // may be off by it, its rotation and scale by it over the skin radius (the least reach).
    {
        const float bound = compact_clips().bound;
        const float angle = bound / compact_radius + 1e-4f;
        embedded_crowd embedded_compact(count, true);
        pose_array_crowd array_compact(count, true);
        for (int f = 0; f < 45; ++f) {
            embedded_compact.frame(nullptr);
            array_compact.frame(nullptr);
        }
        const auto within = [&](const anim::transform& a, const anim::transform& b) {
            return glm::length(a.position - b.position) <= bound + 1e-4f &&
                   std::abs(glm::dot(a.rotation, b.rotation)) >= std::cos(0.5f * angle) &&
                   glm::length(a.scale - b.scale) <= angle;
        };
        for (std::size_t i = 0; i < count; ++i)
            for (std::size_t j = 0; j < joint_count; ++j) {
                const anim::transform& a = array.characters[i].pose[j];
                const anim::transform& ac = array_compact.characters[i].pose[j];
                const anim::transform ec = embedded_compact.controllers[i]->adapter().bone_pose(
                    embedded_compact.controllers[i]->adapter().skeleton(embedded_compact.actors[i]), j);
                if (!within(a, ac) || !within(a, ec)) {
                    std::fprintf(stderr, "crowd_bench: character %zu joint %zu (%s): compact beyond its bound %g\n", i,
                                 j, joints()[j].name, static_cast<double>(bound));
                    return false;
                }
            }
    }
#ifdef ANIM_BENCH_HAS_OZZ
    // ozz stores translations and scales as half floats and rotations as 16-bit integers
    // (its documented key compression), so positions and scales get a wider tolerance.
    const auto ozz = crowd_ozz::make_crowd_fixture(count);
    for (int f = 0; f < 45; ++f) ozz->frame(nullptr);
    for (std::size_t i = 0; i < count; ++i)
        for (std::size_t j = 0; j < joint_count; ++j) {
            const anim::transform& r = reference.characters[i].pose[j];
            const anim::transform o = ozz->joint_pose(i, j);
            if (glm::length(r.position - o.position) > 1e-3f ||
                std::abs(glm::dot(r.rotation, o.rotation)) < 1.0f - 1e-5f || glm::length(r.scale - o.scale) > 1e-3f) {
                std::fprintf(stderr,
                             "crowd_bench: character %zu joint %zu (%s) differs between ozz and the reference\n", i, j,
                             joints()[j].name);
                return false;
            }
        }
#endif
    return true;
}

}  // namespace

int main(int argc, char** argv) {
    if (!variants_agree()) return 1;
    // --thread-split[=C]: per-thread CPU time of the 2-thread frame (docs/benchmarks.md).
    if (argc >= 2 && std::strncmp(argv[1], "--thread-split", 14) == 0) {
        const auto count = argv[1][14] == '=' ? static_cast<std::size_t>(std::atol(argv[1] + 15)) : 10000;
        print_thread_split<embedded_crowd>("embedded", count, 21);
        print_thread_split<pose_array_crowd>("pose_array", count, 21);
        return 0;
    }
    // --frames=N [--chars=C]: no timing, N serial frames of each variant for callgrind.
    if (argc >= 2 && std::strncmp(argv[1], "--frames=", 9) == 0) {
        const bool chars_given = argc >= 3 && std::strncmp(argv[2], "--chars=", 8) == 0;
        run_frames(chars_given ? static_cast<std::size_t>(std::atol(argv[2] + 8)) : 100, std::atoi(argv[1] + 9));
        return 0;
    }
    for (const char* variant : {"embedded", "pose_array", "reference_loop", "embedded_compact", "pose_array_compact"})
        for (int count : {100, 1000, 10000})
            benchmark::RegisterBenchmark(variant, run_crowd, std::string(variant))
                ->ArgNames({"chars", "threads"})
                ->Args({count, 1})
                ->Args({count, 2})
                ->UseRealTime()
                ->Unit(benchmark::kMicrosecond);
#ifdef ANIM_BENCH_HAS_OZZ
    for (int count : {100, 1000, 10000})
        benchmark::RegisterBenchmark("ozz", run_crowd, std::string("ozz"))
            ->ArgNames({"chars", "threads"})
            ->Args({count, 1})
            ->Args({count, 2})
            ->UseRealTime()
            ->Unit(benchmark::kMicrosecond);
#endif
    return anim_bench::run_with_ratios(argc, argv, "reference_loop");
}
