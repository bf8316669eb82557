// The consumer project's program: anything that includes <anim/anim.hpp> and links anim::anim,
// plus the optional executors shipped with it (the oneTBB one when the consumer found TBB).
#include <anim/anim.hpp>
#include <anim/executors/thread_pool.hpp>
#if defined(ANIM_CONSUMER_HAS_TBB)
#include <anim/executors/tbb.hpp>
#endif

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace {

/// Four actors each playing `clip` (x from 0 to 2 over 1 s), updated through `executor` for
/// 0.25 s: every actor must end at x = 0.5.
template <class Executor>
bool plays_through(const std::shared_ptr<anim::animation>& clip, const Executor& executor, const char* name) {
    anim::scene scene;
    std::vector<std::unique_ptr<anim::animation_controller>> controllers;
    std::vector<anim::scene_node*> actors;
    for (int i = 0; i < 4; ++i) {
        actors.push_back(&scene.root().create_child("actor" + std::to_string(i)));
        controllers.push_back(std::make_unique<anim::animation_controller>(scene, *actors.back()));
        if (controllers.back()->add_animation(anim::animation_parameters(clip)) != 0) return false;
    }
    if (!anim::update_and_evaluate_bones(controllers, 0.25f, executor).ok()) return false;
    for (const anim::scene_node* actor : actors) {
        if (std::fabs(actor->position().x - 0.5f) > 1e-5f) {
            std::fprintf(stderr, "%s: expected x = 0.5 after 0.25 s, got %f\n", name, actor->position().x);
            return false;
        }
    }
    return true;
}

}  // namespace

int main() {
    auto a = std::make_shared<anim::animation>("consumer");
    if (!a->set_length(1.0f)) return 1;
    anim::transform_track& root = a->add_transform_track("");
    if (!root.add_key({0.0f, {0, 0, 0}}) || !root.add_key({1.0f, {2, 0, 0}})) return 2;
    anim::transform_hint hint;
    const float x = root.sample(0.25f, a->length(), false, hint).position.x;
    if (std::fabs(x - 0.5f) > 1e-5f) {
        std::fprintf(stderr, "expected x = 0.5 at t = 0.25, got %f\n", x);
        return 3;
    }
    anim::thread_pool pool(2);
    if (!plays_through(a, anim::thread_pool_executor{pool}, "thread pool")) return 4;
#if defined(ANIM_CONSUMER_HAS_TBB)
    if (!plays_through(a, anim::tbb_executor{}, "oneTBB")) return 5;
    std::puts("anim consumer: ok (thread pool and oneTBB executors)");
#else
    std::puts("anim consumer: ok (thread pool executor)");
#endif
    return 0;
}
