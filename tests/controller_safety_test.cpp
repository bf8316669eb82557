// Memory and exception safety of the controller under hostile use (docs/controller.md,
// "Callbacks"): callbacks that replace themselves, change the controller or the scene,
// throw, or update without end. Run under ASan/UBSan, these are use-after-free and
// null-dereference repros.

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

std::shared_ptr<anim::animation> with_triggers(const char* name, std::vector<std::pair<float, std::string>> triggers,
                                               const char* track = "") {
    auto a = std::make_shared<anim::animation>(name);
    REQUIRE(a->set_length(1.0f));
    auto& t = a->add_transform_track(track, anim::channel::position);
    REQUIRE(t.add_key({0.0f, {1, 0, 0}}));
    REQUIRE(t.add_key({1.0f, {3, 0, 0}}));
    for (auto& [time, payload] : triggers) REQUIRE(a->add_trigger(time, payload));
    return a;
}

std::string payload_of(const anim::animation_controller::trigger_event& e) {
    return std::get<std::string>(e.trigger->payload);
}

struct safety_fixture {
    anim::scene scene;
    anim::scene_node& node = scene.root().create_child("Actor");
    anim::animation_controller controller{scene, node};
};

}  // namespace

TEST_CASE_FIXTURE(safety_fixture, "a trigger callback that clears itself keeps running with its captures alive") {
    auto a = with_triggers("A", {{0.25f, "first"}, {0.5f, "second"}});
    REQUIRE(controller.play_new(anim::animation_parameters(a)) == 0);
    std::vector<std::string> fired;
    // A capture too large for std::function's small buffer: it lives on the heap and would
    // be freed by the reset below if the controller did not keep the callback alive.
    const std::string big(200, 'x');
    controller.set_trigger_callback([&fired, big](auto& c, const auto& event) {
        c.set_trigger_callback(nullptr);
        fired.push_back(payload_of(event) + ":" + std::to_string(big.size()));
    });
    REQUIRE(controller.update(0.75f));
    CHECK(fired == std::vector<std::string>{"first:200"});  // cleared: the second is not reported
}

TEST_CASE_FIXTURE(safety_fixture, "a trigger callback that replaces itself: the new one gets the next event") {
    auto a = with_triggers("A", {{0.25f, "first"}, {0.5f, "second"}, {0.6f, "third"}});
    REQUIRE(controller.play_new(anim::animation_parameters(a)) == 0);
    std::vector<std::string> fired;
    const std::string tag(100, 'o');
    controller.set_trigger_callback([&fired, tag](auto& c, const auto& event) {
        c.set_trigger_callback([&fired](auto&, const auto& e) { fired.push_back("new " + payload_of(e)); });
        fired.push_back("old " + payload_of(event) + " " + std::to_string(tag.size()));
    });
    REQUIRE(controller.update(0.75f));
    CHECK(fired == std::vector<std::string>{"old first 100", "new second", "new third"});
}

TEST_CASE_FIXTURE(safety_fixture, "an error callback that replaces itself gets its own copy of the status") {
    std::vector<std::string> seen;
    const std::string big(300, 'y');
    controller.set_error_callback([&, big](const anim::status& s) {
        const std::string before = s.message();
        controller.set_error_callback([&](const anim::status& later) { seen.push_back("new: " + later.message()); });
        // A failing call inside the callback changes last_error() but not `s`, and is not
        // passed to any callback while this one runs.
        CHECK_FALSE(controller.update(-2.0f));
        CHECK(controller.last_error().message().find("-2") != std::string::npos);
        CHECK(s.message() == before);
        seen.push_back("old: " + s.message() + " " + std::to_string(big.size()));
    });
    CHECK_FALSE(controller.update(-1.0f));
    REQUIRE(seen.size() == 1);
    CHECK(seen[0].rfind("old: update: dt -1", 0) == 0);
    CHECK_FALSE(controller.remove_animation(5));
    REQUIRE(seen.size() == 2);
    CHECK(seen[1] == "new: remove_animation: index 5 is out of range");
}

TEST_CASE_FIXTURE(safety_fixture, "an error callback that plays a new instance while bindings are refreshed") {
    auto broken = with_triggers("Broken", {}, "NoSuchNode");
    auto fine = with_triggers("Fine", {});
    int calls = 0;
    controller.set_error_callback([&](const anim::status&) {
        ++calls;
        REQUIRE(controller.play_new(anim::animation_parameters(fine).set_time(0.5f)) != anim::npos);
    });
    REQUIRE(controller.play_new(anim::animation_parameters(broken)) == 0);
    REQUIRE(controller.update(0.0f));  // binding "NoSuchNode" fails -> the callback adds Fine
    CHECK(calls == 1);
    REQUIRE(controller.get_num_animations() == 2);
    REQUIRE(controller.update(0.0f));  // Fine is bound and applied now: x = 1 + 2 * 0.5
    CHECK(node.position().x == doctest::Approx(2.0f));
}

TEST_CASE_FIXTURE(safety_fixture, "an error callback that removes the controller's node during apply") {
    auto broken = with_triggers("Broken", {}, "NoSuchNode");
    controller.set_error_callback([&](const anim::status& s) {
        if (s.code() == anim::errc::unresolved_binding) scene.root().remove_child(node);
    });
    REQUIRE(controller.play_new(anim::animation_parameters(broken)) == 0);
    const auto s = controller.update(0.1f);
    CHECK(s.code() == anim::errc::invalid_state);
    CHECK(s.message() == "apply: animation controller: its node was removed from the scene");
    CHECK(controller.update(0.1f).code() == anim::errc::invalid_state);
}

TEST_CASE("removing the controller's own node, then update(): a clear error, nothing touched") {
    anim::scene scene;
    auto* actor = &scene.root().create_child("Actor");
    actor->create_child("Child");
    anim::animation_controller controller(scene, *actor);
    auto a = with_triggers("A", {}, "Child");
    REQUIRE(controller.play_new(anim::animation_parameters(a).set_looped()) == 0);
    REQUIRE(controller.update(0.1f));
    REQUIRE(scene.root().remove_child(*actor));
    // A new node may take the freed address; it still is not the controller's node.
    scene.root().create_child("Actor");
    const auto s = controller.update(0.1f);
    CHECK(s.code() == anim::errc::invalid_state);
    CHECK(s.message() == "update: animation controller: its node was removed from the scene");
    CHECK_FALSE(controller.node_status());
    CHECK(controller.apply().code() == anim::errc::invalid_state);
    controller.evaluate_bones();  // does nothing
    CHECK(controller.add_animation(anim::animation_parameters(a)) == anim::npos);
    CHECK(controller.last_error().message() ==
          "add_animation: animation controller: its node was removed from the scene");
    // The instance list is still there to be inspected or cleared.
    CHECK(controller.get_num_animations() == 1);
    CHECK(controller.remove_animation(0));
}

TEST_CASE("a controller given a node of another scene is rejected; every later update fails cleanly") {
    anim::scene scene_a, scene_b;
    auto& foreign = scene_b.root().create_child("Actor");
    anim::animation_controller controller(scene_a, foreign);
    CHECK(controller.node_status().code() == anim::errc::invalid_argument);
    CHECK(controller.node_status().message() == "animation controller: the node is not a node of the adapter's scene");
    CHECK(controller.last_error().message() == controller.node_status().message());
    auto a = with_triggers("A", {});
    CHECK(controller.play_new(anim::animation_parameters(a)) == anim::npos);
    CHECK(controller.get_num_animations() == 0);
    CHECK(controller.update(0.1f).code() == anim::errc::invalid_argument);
    CHECK(controller.apply().code() == anim::errc::invalid_argument);
    CHECK(foreign.position() == glm::vec3(0.0f));

    anim::animation_controller null_node(anim::embedded_adapter(scene_a), nullptr);
    CHECK(null_node.node_status().message() == "animation controller: the node is null");
    CHECK(null_node.update(0.1f).code() == anim::errc::invalid_argument);
}

TEST_CASE_FIXTURE(safety_fixture, "a throwing trigger callback leaves the controller consistent; later triggers fire") {
    auto a = with_triggers("A", {{0.25f, "quarter"}, {0.5f, "half"}, {0.75f, "three quarters"}});
    REQUIRE(controller.play_new(anim::animation_parameters(a).set_looped()) == 0);
    controller.set_trigger_callback([](auto&, const auto&) { throw std::runtime_error("callback failed"); });
    CHECK_THROWS_AS((void)controller.update(0.6f), std::runtime_error);  // quarter threw, half dropped
    CHECK(controller.get_num_animations() == 1);
    CHECK(controller.get_animation_parameters(0).get_time() == doctest::Approx(0.6f));
    CHECK(node.position().x == doctest::Approx(2.2f));  // applied before the triggers fired

    std::vector<std::string> fired;
    controller.set_trigger_callback([&](auto&, const auto& e) { fired.push_back(payload_of(e)); });
    for (int i = 0; i < 100; ++i)
        CHECK_THROWS_AS((controller.set_trigger_callback([](auto&, const auto&) { throw std::runtime_error("again"); }),
                         (void)controller.update(1.0f)),
                        std::runtime_error);
    controller.set_trigger_callback([&](auto&, const auto& e) { fired.push_back(payload_of(e)); });
    REQUIRE(controller.update(0.2f));  // 0.6 -> 0.8: only "three quarters", nothing stale
    CHECK(fired == std::vector<std::string>{"three quarters"});
}

TEST_CASE_FIXTURE(safety_fixture, "a throwing error callback leaves the controller consistent") {
    auto broken = with_triggers("Broken", {}, "NoSuchNode");
    auto fine = with_triggers("Fine", {});
    controller.set_error_callback([](const anim::status&) { throw std::runtime_error("error callback failed"); });
    REQUIRE(controller.play_new(anim::animation_parameters(fine)) == 0);
    REQUIRE(controller.play_new(anim::animation_parameters(broken)) == 1);
    CHECK_THROWS_AS((void)controller.update(0.5f), std::runtime_error);
    std::vector<std::string> seen;
    controller.set_error_callback([&](const anim::status& s) { seen.push_back(s.message()); });
    REQUIRE(controller.update(0.0f));
    CHECK(node.position().x == doctest::Approx(2.0f));  // Fine at 0.5: 1 + 2 * 0.5
    CHECK_FALSE(controller.update(-1.0f));
    CHECK(seen.size() == 1);  // the error callback is not stuck "running"
}

TEST_CASE_FIXTURE(safety_fixture, "triggers added to a playing animation from a callback: pending events stay valid") {
    auto a = with_triggers("A", {{0.5f, "first"}, {0.5f, "second"}, {0.75f, "third"}});
    REQUIRE(controller.play_new(anim::animation_parameters(a)) == 0);
    std::vector<std::string> fired;
    controller.set_trigger_callback([&](auto&, const auto& e) {
        fired.push_back(payload_of(e));
        if (fired.size() == 1) {
            // Reallocates the trigger list and shifts every pending trigger's position.
            for (int i = 0; i < 100; ++i) REQUIRE(a->add_trigger(0.1f, std::string("added")));
            REQUIRE(a->add_trigger(0.5f, std::string("added at 0.5")));  // goes after "second"
        }
    });
    REQUIRE(controller.update(0.8f));
    CHECK(fired == std::vector<std::string>{"first", "second", "third"});
}

TEST_CASE_FIXTURE(safety_fixture, "an additive instance on an empty variant track whose keys are added later") {
    auto base = std::make_shared<anim::animation>("Base");
    REQUIRE(base->set_length(1.0f));
    REQUIRE(base->add_variant_track<glm::vec3>("@/Variables/P")->add_key(0.0f, glm::vec3(1.0f)));
    auto add = std::make_shared<anim::animation>("Add");
    REQUIRE(add->set_length(1.0f));
    auto track = add->add_variant_track<glm::vec3>("@/Variables/P");
    REQUIRE(track);
    REQUIRE(controller.play_new(anim::animation_parameters(base)) == 0);
    REQUIRE(controller.play_new(anim::animation_parameters(add).set_additive().set_time(0.5f)) == 1);
    REQUIRE(controller.update(0.0f));  // bound while the track is empty: contributes nothing
    CHECK(*node.variable_as<glm::vec3>("P") == glm::vec3(1.0f));
    REQUIRE(track->add_key(0.0f, glm::vec3(0.0f)));
    REQUIRE(track->add_key(1.0f, glm::vec3(2.0f)));
    REQUIRE(controller.update(0.0f));  // sample (1,1,1) - first key (0,0,0), added to (1,1,1)
    CHECK(*node.variable_as<glm::vec3>("P") == glm::vec3(2.0f));
}

TEST_CASE_FIXTURE(safety_fixture, "a callback that updates on every trigger does not livelock: nesting is bounded") {
    auto a = with_triggers("A", {{0.5f, "tick"}});
    REQUIRE(controller.play_new(anim::animation_parameters(a).set_looped()) == 0);
    std::size_t calls = 0, refused = 0;
    controller.set_trigger_callback([&](auto& c, const auto&) {
        ++calls;
        if (c.update(1.0f).code() == anim::errc::invalid_state) ++refused;  // each crosses 0.5 again
    });
    REQUIRE(controller.update(1.0f));
    const std::size_t bound = anim::animation_controller::max_nested_updates;
    CHECK(calls == bound + 1);  // the outer event plus one per honoured nested update
    CHECK(refused == 1);
    CHECK(controller.last_error().message().find("more than 16 times") != std::string::npos);
    // The bound is per outermost update: the next one works the same way.
    calls = refused = 0;
    REQUIRE(controller.update(1.0f));
    CHECK(calls == bound + 1);
    CHECK(refused == 1);
}

TEST_CASE_FIXTURE(safety_fixture, "an error callback that calls a failing update does not recurse") {
    int calls = 0;
    controller.set_error_callback([&](const anim::status&) {
        ++calls;
        CHECK_FALSE(controller.update(-1.0f));
    });
    CHECK_FALSE(controller.update(-1.0f));
    CHECK(calls == 1);
}
