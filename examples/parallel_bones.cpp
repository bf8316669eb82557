// Bone evaluation for many characters on a thread pool (docs/executors.md).
//
// 512 characters, each with a 24-bone chain and its own controller whose policies defer bone
// evaluation. Every frame: update() all controllers (time, weights, plain nodes), then
// anim::evaluate_bones over all of them — serially, on a std::thread pool, and on oneTBB when
// it is available — and check that the poses are bit-identical.

#include <anim/anim.hpp>
#include <anim/executors/thread_pool.hpp>

#if defined(ANIM_EXAMPLE_HAS_TBB)
#include <anim/executors/tbb.hpp>
#endif

#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace {

struct deferred_bones : anim::default_policies {
    static constexpr bool defer_bone_evaluation = true;
};
using controller = anim::basic_embedded_controller<anim::default_value_types, deferred_bones>;

constexpr int characters = 512;
constexpr int bones = 24;
constexpr int keys = 30;

std::shared_ptr<anim::animation> make_wave() {
    auto a = std::make_shared<anim::animation>("wave");
    a->set_length(1.0f).ignore();
    for (int b = 0; b < bones; ++b) {
        auto& track =
            a->add_transform_track("bone" + std::to_string(b), anim::channel::rotation | anim::channel::position);
        for (int k = 0; k < keys; ++k) {
            const float t = static_cast<float>(k) / (keys - 1);
            const float angle = 0.3f * std::sin(6.2831853f * t + 0.4f * static_cast<float>(b));
            track.add_key({t, {0.0f, 1.0f, 0.0f}, glm::angleAxis(angle, glm::vec3(0, 0, 1))}).ignore();
        }
    }
    return a;
}

std::vector<anim::transform> poses(const std::vector<anim::scene_node*>& bone_nodes) {
    std::vector<anim::transform> out;
    out.reserve(bone_nodes.size());
    for (const auto* n : bone_nodes) out.push_back(n->local_transform());
    return out;
}

bool same_bits(const std::vector<anim::transform>& a, const std::vector<anim::transform>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(anim::transform)) == 0;
}

}  // namespace

int main() {
    anim::scene scene;
    const auto wave = make_wave();
    std::vector<std::unique_ptr<controller>> controllers;
    std::vector<anim::scene_node*> bone_nodes;
    for (int c = 0; c < characters; ++c) {
        auto& actor = scene.root().create_child("character" + std::to_string(c));
        auto& model = actor.add_animated_model();
        anim::scene_node* parent = &actor;
        for (int b = 0; b < bones; ++b) {
            parent = &parent->create_child("bone" + std::to_string(b));
            model.add_bone(*parent);
            bone_nodes.push_back(parent);
        }
        auto& ctrl = *controllers.emplace_back(std::make_unique<controller>(scene, actor));
        // Each character starts at another phase and speed so the work differs per skeleton.
        ctrl.play_new(anim::animation_parameters(wave)
                          .set_looped()
                          .set_time(static_cast<float>(c % 17) / 17.0f)
                          .set_speed(0.5f + static_cast<float>(c % 5) * 0.25f));
    }

    anim::thread_pool pool;
    const auto time_frames = [&](const char* name, auto&& evaluate) {
        double total_ms = 0.0;
        constexpr int frames = 60;
        for (int f = 0; f < frames; ++f) {
            for (auto& c : controllers) c->update(1.0f / 60.0f).ignore();
            const auto start = std::chrono::steady_clock::now();
            evaluate();
            total_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
        }
        std::printf("%-22s %8.3f ms per frame for %d skeletons x %d bones\n", name, total_ms / frames, characters,
                    bones);
        return poses(bone_nodes);
    };

    // Three identical runs from the same start: reset times between them.
    const auto reset = [&] {
        for (std::size_t c = 0; c < controllers.size(); ++c)
            controllers[c]->update_animation_time(wave, static_cast<float>(c % 17) / 17.0f);
    };
    reset();
    const auto serial = time_frames("serial", [&] { anim::evaluate_bones(controllers); });
    reset();
    const auto pooled =
        time_frames("std::thread pool", [&] { anim::evaluate_bones(controllers, anim::thread_pool_executor{pool}); });
    bool ok = same_bits(serial, pooled);
#if defined(ANIM_EXAMPLE_HAS_TBB)
    reset();
    const auto tbb = time_frames("oneTBB", [&] { anim::evaluate_bones(controllers, anim::tbb_executor{}); });
    ok = ok && same_bits(serial, tbb);
#endif
    std::printf("pool workers: %zu; poses identical to serial: %s\n", pool.size(), ok ? "yes" : "NO");
    return ok ? 0 : 1;
}
