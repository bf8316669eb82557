// docs/resource.md, "Revisions", and docs/benchmarks.md, "What changed, and why this way": the
// controller samples transform tracks through a per-animation plan that is checked against
// every track's revision, so changing a track while it plays takes effect at the next update.

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include "allocation_counter.hpp"
#include "test_support.hpp"

#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace {

using anim::channel;

struct plan_fixture {
    anim::scene scene;
    anim::scene_node& actor = scene.root().create_child("Actor");
    std::shared_ptr<anim::animation> clip = anim_test::empty_animation("clip");
    anim::animation_controller controller{scene, actor};

    glm::vec3 position() const { return actor.local_transform().position; }
};

}  // namespace

TEST_CASE("transform_track::revision changes with every modification and for every copy") {
    anim::transform_track t("t");
    std::vector<std::uint64_t> seen{t.revision()};
    const auto changed = [&] {
        const std::uint64_t r = t.revision();
        for (const std::uint64_t s : seen)
            if (s == r) return false;
        seen.push_back(r);
        return true;
    };
    REQUIRE(t.add_key({0.0f, {1, 0, 0}}));
    CHECK(changed());
    REQUIRE(t.add_position_key(1.0f, {2, 0, 0}));
    CHECK(changed());
    const float times[] = {0.0f, 1.0f};
    const glm::vec3 values[] = {{0, 0, 0}, {1, 1, 1}};
    REQUIRE(t.set_scale_keys(times, values));
    CHECK(changed());
    REQUIRE(t.set_weight(channel::position, 0.5f));
    CHECK(changed());
    REQUIRE(t.set_tension(0.25f));
    CHECK(changed());
    t.set_interpolation(anim::interpolation::step);
    CHECK(changed());
    t.set_interpolation(channel::rotation, anim::interpolation::cubic);
    CHECK(changed());
    t.set_channels(channel::position);
    CHECK(changed());
    t.clear();
    CHECK(changed());
    // Reading changes nothing.
    const std::uint64_t before = t.revision();
    anim::transform_hint hint;
    (void)t.sample(0.5f, 1.0f, false, hint);
    (void)t.positions();
    CHECK(t.revision() == before);
    // A copy is another state (its arrays live elsewhere), and so is an assigned track.
    const anim::transform_track copy = t;
    CHECK(copy.revision() != t.revision());
    anim::transform_track other("other");
    other = t;
    CHECK(other.revision() != t.revision());
    CHECK(other.revision() != copy.revision());
}

TEST_CASE("track_revision::latest moves when any track is made, changed, copied or destroyed, not while playing") {
    using anim::detail::track_revision;
    std::uint64_t last = track_revision::latest();
    const auto moved = [&] {
        const std::uint64_t now = track_revision::latest();
        const bool m = now > last;
        last = now;
        return m;
    };
    auto clip = anim_test::empty_animation("clip");
    auto& t = clip->add_transform_track("", channel::position);  // "": the controller's node
    CHECK(moved());
    REQUIRE(t.add_key({0.0f, {0, 0, 0}}));
    CHECK(moved());
    REQUIRE(t.add_key({1.0f, {4, 0, 0}}));
    CHECK(moved());
    {
        const anim::transform_track copy = t;
        CHECK(moved());
    }
    CHECK(moved());  // the copy's end
    anim::scene scene;
    anim::scene_node& actor = scene.root().create_child("Actor");
    anim::animation_controller controller{scene, actor};
    REQUIRE(controller.add_animation(anim::animation_parameters(clip).set_looped(true)) != anim::npos);
    REQUIRE(controller.update(0.25f));
    CHECK(actor.local_transform().position == glm::vec3(1, 0, 0));
    last = track_revision::latest();
    for (int i = 0; i < 5; ++i) REQUIRE(controller.update(0.125f));
    CHECK(actor.local_transform().position == glm::vec3(3.5f, 0, 0));  // 0.875 s of 0..4 over 1 s
    CHECK_FALSE(moved());                                              // sampling, blending and writing change no track
}

TEST_CASE("a plan found current is used unchecked only until a track anywhere changes") {
    // Two controllers share one animation; between their frames tracks of an unrelated
    // animation come and go, and the shared one changes after many frames on the unchecked
    // path: each change counts at the next update, on both.
    anim::scene scene;
    anim::scene_node& a = scene.root().create_child("A");
    anim::scene_node& b = scene.root().create_child("B");
    auto clip = anim_test::empty_animation("clip");
    auto& track = clip->add_transform_track("", channel::position);
    REQUIRE(track.add_key({0.0f, {0, 0, 0}}));
    REQUIRE(track.add_key({1.0f, {8, 0, 0}}));
    anim::animation_controller ca{scene, a}, cb{scene, b};
    REQUIRE(ca.add_animation(anim::animation_parameters(clip)) != anim::npos);
    REQUIRE(cb.add_animation(anim::animation_parameters(clip)) != anim::npos);
    for (int i = 0; i < 4; ++i) {
        REQUIRE(ca.update(0.0625f));
        REQUIRE(cb.update(0.125f));
    }
    CHECK(a.local_transform().position == glm::vec3(2, 0, 0));  // 0.25 s
    CHECK(b.local_transform().position == glm::vec3(4, 0, 0));  // 0.5 s
    {
        auto other = anim_test::empty_animation("other");
        REQUIRE(other->add_transform_track("x", channel::position).add_key({0.0f, {9, 9, 9}}));
        REQUIRE(ca.update(0.0625f));
        CHECK(a.local_transform().position == glm::vec3(2.5f, 0, 0));
    }
    REQUIRE(cb.update(0.125f));
    CHECK(b.local_transform().position == glm::vec3(5, 0, 0));
    // Replacing the keys frees the arrays the plan pointed at: read through the old plan,
    // this would be a use after free (ASan) or the old values.
    const float times[] = {0.0f, 1.0f};
    const glm::vec3 values[] = {{16, 0, 0}, {32, 0, 0}};
    REQUIRE(track.set_position_keys(times, values));
    REQUIRE(ca.update(0.0f));
    REQUIRE(cb.update(0.0f));
    CHECK(a.local_transform().position == glm::vec3(21, 0, 0));  // 16 + 16 * 0.3125
    CHECK(b.local_transform().position == glm::vec3(26, 0, 0));  // 16 + 16 * 0.625
    for (int i = 0; i < 3; ++i) REQUIRE(ca.update(0.0625f));
    CHECK(a.local_transform().position == glm::vec3(24, 0, 0));  // 0.5 s
}

TEST_CASE("animation::sampling_plan is kept while the tracks are unchanged and remade after a change") {
    auto clip = anim_test::empty_animation("clip");
    auto& a = clip->add_transform_track("a", channel::position);
    REQUIRE(a.add_key({0.0f, {0, 0, 0}}));
    REQUIRE(a.add_key({1.0f, {2, 0, 0}}));
    const auto first = clip->sampling_plan();
    REQUIRE(first);
    REQUIRE(first->tracks.size() == 1);
    CHECK(first->tracks[0].track == &a);
    CHECK(first->tracks[0].direct);
    CHECK(clip->sampling_plan() == first);  // the same plan, not a new one
    REQUIRE(a.add_key({0.5f, {5, 0, 0}}));
    const auto second = clip->sampling_plan();
    CHECK(second != first);
    CHECK(second->current(clip->transform_tracks()));
    CHECK_FALSE(first->current(clip->transform_tracks()));
    // A copy of the animation gets its own plan, describing its own tracks.
    const anim::animation copy = *clip;
    const auto copied = copy.sampling_plan();
    CHECK(copied->tracks[0].track == &copy.transform_tracks()[0]);
    CHECK(clip->sampling_plan() == second);
    // Cubic, step and exact-slerp channels, and channels with their own key times, are not
    // sampled by the plan's loop but by the track itself.
    auto& c = clip->add_transform_track("c", channel::position);
    REQUIRE(c.add_key({0.0f, {0, 0, 0}}));
    c.set_interpolation(anim::interpolation::step);
    auto& r = clip->add_transform_track("r", channel::position | channel::rotation);
    REQUIRE(r.add_position_key(0.0f, {0, 0, 0}));
    REQUIRE(r.add_rotation_key(0.5f, glm::quat(1, 0, 0, 0)));
    const auto third = clip->sampling_plan();
    REQUIRE(third->tracks.size() == 3);
    CHECK(third->tracks[0].direct);
    CHECK_FALSE(third->tracks[1].direct);
    CHECK_FALSE(third->tracks[2].direct);
}

TEST_CASE("animation::sampling_plan requested from several threads at once makes one plan, handed to all") {
    auto clip = anim_test::empty_animation("clip");
    for (int i = 0; i < 64; ++i) {
        auto& t = clip->add_transform_track(std::string("t").append(std::to_string(i)), channel::position);
        REQUIRE(t.add_key({0.0f, {0, 0, 0}}));
        REQUIRE(t.add_key({1.0f, {1, 0, 0}}));
    }
    constexpr int threads = 4, requests = 200;
    std::vector<std::vector<const anim::detail::transform_plan*>> seen(threads);
    {
        std::vector<std::thread> pool;
        for (int k = 0; k < threads; ++k)
            pool.emplace_back([&clip, &seen, k] {
                for (int i = 0; i < requests; ++i)
                    seen[static_cast<std::size_t>(k)].push_back(clip->sampling_plan().get());
            });
        for (auto& th : pool) th.join();
    }
    // No track changed: the first request made the plan, every later one got that plan.
    const auto plan = clip->sampling_plan();
    REQUIRE(plan);
    CHECK(plan->tracks.size() == 64);
    for (const auto& each : seen) {
        REQUIRE(each.size() == static_cast<std::size_t>(requests));
        for (const auto* p : each) CHECK(p == plan.get());
    }
}

TEST_CASE_FIXTURE(plan_fixture, "a key added to a playing track is sampled from the next update on") {
    auto& track = clip->add_transform_track("", channel::position);
    REQUIRE(track.add_key({0.0f, {0, 0, 0}}));
    REQUIRE(track.add_key({1.0f, {2, 0, 0}}));
    REQUIRE(controller.add_animation(anim::animation_parameters(clip)) != anim::npos);
    REQUIRE(controller.update(0.5f));
    CHECK(position() == glm::vec3(1, 0, 0));  // halfway from 0 to 2
    // Inserting in the middle moves the later keys within their arrays.
    REQUIRE(track.add_key({0.5f, {10, 0, 0}}));
    REQUIRE(controller.update(0.0f));
    CHECK(position() == glm::vec3(10, 0, 0));  // exactly at the new key
    REQUIRE(controller.update(0.25f));
    CHECK(position() == glm::vec3(6, 0, 0));  // halfway from 10 (0.5 s) to 2 (1 s)
    // Replacing the channel's keys (new arrays).
    const float times[] = {0.0f, 1.0f};
    const glm::vec3 values[] = {{4, 0, 0}, {8, 0, 0}};
    REQUIRE(track.set_position_keys(times, values));
    REQUIRE(controller.update(0.0f));
    CHECK(position() == glm::vec3(7, 0, 0));  // 4 + (8 - 4) * 0.75
    // A mode change: step holds the key at or before 0.75 s.
    track.set_interpolation(anim::interpolation::step);
    REQUIRE(controller.update(0.0f));
    CHECK(position() == glm::vec3(4, 0, 0));
    track.set_interpolation(anim::interpolation::linear);
    REQUIRE(controller.update(0.0f));
    CHECK(position() == glm::vec3(7, 0, 0));
}

TEST_CASE_FIXTURE(plan_fixture, "a channel weight changed while playing blends from the next update on") {
    auto& base = clip->add_transform_track("", channel::position);
    REQUIRE(base.add_key({0.0f, {0, 0, 0}}));
    auto over = anim_test::empty_animation("over");
    auto& top = over->add_transform_track("", channel::position);
    REQUIRE(top.add_key({0.0f, {8, 0, 0}}));
    REQUIRE(controller.add_animation(anim::animation_parameters(clip)) != anim::npos);
    REQUIRE(controller.add_animation(anim::animation_parameters(over).set_weight(0.5f)) != anim::npos);
    REQUIRE(controller.update(0.0f));
    CHECK(position() == glm::vec3(4, 0, 0));  // 0 + (8 - 0) * 0.5
    REQUIRE(top.set_weight(channel::position, 0.5f));
    REQUIRE(controller.update(0.0f));
    CHECK(position() == glm::vec3(2, 0, 0));  // weight 0.5 * 0.5 = 0.25 of 8
    REQUIRE(top.set_weight(channel::position, 0.0f));
    REQUIRE(controller.update(0.0f));
    CHECK(position() == glm::vec3(0, 0, 0));  // weight 0: the later instance takes no part
}

TEST_CASE_FIXTURE(plan_fixture, "tracks with equal key times share a search and keep their own values") {
    anim::scene_node& na = actor.create_child("a");
    anim::scene_node& nb = actor.create_child("b");
    anim::scene_node& nc = actor.create_child("c");
    anim::scene_node& nd = actor.create_child("d");
    // a and b: equal times in separate arrays; c: other times; d: the same times as a, but
    // step, so it is sampled by the track between two shared-search tracks.
    const auto line = [&](const char* name, std::vector<std::pair<float, float>> keys) -> anim::transform_track& {
        auto& t = clip->add_transform_track(name, channel::position | channel::rotation);
        for (const auto& [time, x] : keys) REQUIRE(t.add_key({time, {x, 0, 0}, glm::quat(1, 0, 0, 0)}));
        return t;
    };
    line("a", {{0.0f, 0.0f}, {1.0f, 2.0f}});
    line("b", {{0.0f, 0.0f}, {1.0f, 4.0f}});
    line("c", {{0.0f, 0.0f}, {0.5f, 1.0f}, {1.0f, 0.0f}});
    line("d", {{0.0f, 3.0f}, {1.0f, 5.0f}}).set_interpolation(anim::interpolation::step);
    auto& e = clip->add_transform_track("", channel::position);  // the actor, same times as a
    REQUIRE(e.add_key({0.0f, {0, 0, 0}}));
    REQUIRE(e.add_key({1.0f, {0, 8, 0}}));
    const auto plan = clip->sampling_plan();
    REQUIRE(plan->tracks.size() == 5);
    CHECK(plan->tracks[1].times_group == plan->tracks[0].times_group);
    CHECK(plan->tracks[2].times_group != plan->tracks[1].times_group);
    CHECK_FALSE(plan->tracks[3].direct);
    CHECK(plan->tracks[4].times_group == 4);  // d (not direct) ends the run before it

    REQUIRE(controller.add_animation(anim::animation_parameters(clip).set_looped()) != anim::npos);
    REQUIRE(controller.update(0.25f));
    CHECK(na.local_transform().position == glm::vec3(0.5f, 0, 0));
    CHECK(nb.local_transform().position == glm::vec3(1, 0, 0));
    CHECK(nc.local_transform().position == glm::vec3(0.5f, 0, 0));
    CHECK(nd.local_transform().position == glm::vec3(3, 0, 0));
    CHECK(position() == glm::vec3(0, 2, 0));
    REQUIRE(controller.update(0.5f));
    CHECK(na.local_transform().position == glm::vec3(1.5f, 0, 0));
    CHECK(nb.local_transform().position == glm::vec3(3, 0, 0));
    CHECK(nc.local_transform().position == glm::vec3(0.5f, 0, 0));  // 1 + (0 - 1) * 0.5
    CHECK(nd.local_transform().position == glm::vec3(3, 0, 0));
    CHECK(position() == glm::vec3(0, 6, 0));
    // Changing one track of the run: b gets other times; the others are unaffected.
    REQUIRE(clip->add_transform_track("b").add_key({0.5f, {10, 0, 0}, glm::quat(1, 0, 0, 0)}));
    REQUIRE(controller.update(0.0f));
    CHECK(na.local_transform().position == glm::vec3(1.5f, 0, 0));
    CHECK(nb.local_transform().position == glm::vec3(7, 0, 0));  // 10 + (4 - 10) * 0.5
    CHECK(position() == glm::vec3(0, 6, 0));
}

TEST_CASE_FIXTURE(plan_fixture,
                  "after a track changed, one update fetches a new plan and later ones allocate nothing") {
    auto& track = clip->add_transform_track("", channel::position | channel::rotation);
    for (int k = 0; k <= 10; ++k)
        REQUIRE(track.add_key({0.1f * static_cast<float>(k), {static_cast<float>(k), 0, 0}, glm::quat(1, 0, 0, 0)}));
    REQUIRE(controller.add_animation(anim::animation_parameters(clip).set_looped()) != anim::npos);
    for (int i = 0; i < 10; ++i) REQUIRE(controller.update(0.01f));
    REQUIRE(track.set_weight(channel::rotation, 0.5f));  // a change of the plan's inputs only
    auto& counting = anim_test::counting_allocations();
    auto& allocations = anim_test::allocation_count();
    REQUIRE(controller.update(0.01f));  // samples the changed track by itself
    REQUIRE(controller.update(0.01f));  // its refresh fetches the new plan (that allocates)
    allocations = 0;
    counting = true;
    bool ok = true;
    for (int i = 0; i < 100; ++i) ok = controller.update(0.01f).ok() && ok;
    counting = false;
    CHECK(ok);
    CHECK(allocations.load() == 0);
    // The instance holds the animation's current plan: the cache, the instance and this copy.
    CHECK(clip->sampling_plan().use_count() == 3);
    // Looped at 0.01 s per update: 112 updates, 1.12 s, wrapped to 0.12 s, a fifth of the
    // way from the key at 0.1 s (x = 1) to the one at 0.2 s (x = 2).
    CHECK(position().x == doctest::Approx(1.2f));
}
