// The six transition examples of docs/transitions.md, every cell. Set-up: X sets
// the node position to (1,0,0), Y to (0,1,0), both looped with length 1 s; steps of 0.1 s;
// fade time 0.5 s. Base state: Y (index 0) at time 0.5, weight 0.5 heading to 0 with 0.5 s
// left; X (index 1) at time 0.5, weight 0.5 heading to 1 with 0.5 s left. The "non
// existing" diagrams start from X alone at weight 1.
//
// Each cell is asserted twice: against the exact value the rules give (worked out in the
// comments) and against the one-decimal value shown in docs/transitions.md (within 0.05).

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include <memory>
#include <string>
#include <vector>

namespace {

struct cell {
    std::string name;  // which animation
    float time;
    float weight;
};

struct column {
    std::vector<cell> instances;  // in list order
    glm::vec2 exact;              // node position (x, y) from the rules
    glm::vec2 printed;            // node position as printed in the diagram
};

struct diagram_fixture {
    anim::scene scene;
    anim::scene_node& node = scene.root().create_child("Actor");
    std::shared_ptr<anim::animation> x = make("X", {1, 0, 0});
    std::shared_ptr<anim::animation> y = make("Y", {0, 1, 0});
    anim::animation_controller controller{scene, node};

    static std::shared_ptr<anim::animation> make(const char* name, glm::vec3 position) {
        auto a = std::make_shared<anim::animation>(name);
        REQUIRE(a->set_length(1.0f));
        auto& track = a->add_transform_track("", anim::channel::position);
        REQUIRE(track.add_key({0.0f, position}));
        REQUIRE(track.add_key({1.0f, position}));
        return a;
    }

    anim::animation_parameters looped(const std::shared_ptr<anim::animation>& a) const {
        anim::animation_parameters p(a);
        p.set_looped();
        return p;
    }

    void base_state() {
        auto py = looped(y).set_time(0.5f);
        py.weight = 0.5f;
        py.target_weight = 0.0f;
        py.target_weight_delay = 0.5f;
        auto px = looped(x).set_time(0.5f);
        px.weight = 0.5f;
        px.target_weight = 1.0f;
        px.target_weight_delay = 0.5f;
        REQUIRE(controller.add_animation(py) == 0);
        REQUIRE(controller.add_animation(px) == 1);
    }

    void x_alone() { REQUIRE(controller.add_animation(looped(x).set_time(0.5f)) == 0); }

    void check(const column& expected, int step) {
        CAPTURE(step);
        REQUIRE(controller.apply());
        REQUIRE(controller.get_num_animations() == expected.instances.size());
        for (std::size_t i = 0; i < expected.instances.size(); ++i) {
            CAPTURE(i);
            const auto p = *controller.get_animation_parameters(i);
            const cell& c = expected.instances[i];
            CHECK(p.animation()->name() == c.name);
            // Looped times are compared on the circle: 1e-7 after a wrap equals 0.
            const float dt = std::abs(p.get_time() - c.time);
            CHECK(std::min(dt, 1.0f - dt) < 1e-5f);
            CHECK(p.weight == doctest::Approx(c.weight).epsilon(1e-5));
        }
        const glm::vec3 pos = node.position();
        CHECK(pos.x == doctest::Approx(expected.exact.x).epsilon(1e-5));
        CHECK(pos.y == doctest::Approx(expected.exact.y).epsilon(1e-5));
        CHECK(pos.z == 0.0f);
        CHECK(std::abs(pos.x - expected.printed.x) <= 0.05f);
        CHECK(std::abs(pos.y - expected.printed.y) <= 0.05f);
    }

    /// columns[0] is the state right after the Play* call, columns[k] after k steps.
    void run(const std::vector<column>& columns) {
        for (std::size_t k = 0; k < columns.size(); ++k) {
            if (k > 0) REQUIRE(controller.update(0.1f));
            check(columns[k], static_cast<int>(k));
        }
    }
};

}  // namespace

TEST_CASE_FIXTURE(diagram_fixture, "diagram base_animation: Y fades out and is removed while X fades in") {
    base_state();
    // Y first sets (0,1,0) at full weight; X lerps toward (1,0,0) by its weight w: (w, 1-w).
    run({
        {{{"Y", 0.5f, 0.5f}, {"X", 0.5f, 0.5f}}, {0.5f, 0.5f}, {0.5f, 0.5f}},
        {{{"Y", 0.6f, 0.4f}, {"X", 0.6f, 0.6f}}, {0.6f, 0.4f}, {0.6f, 0.4f}},
        {{{"Y", 0.7f, 0.3f}, {"X", 0.7f, 0.7f}}, {0.7f, 0.3f}, {0.7f, 0.3f}},
        {{{"Y", 0.8f, 0.2f}, {"X", 0.8f, 0.8f}}, {0.8f, 0.2f}, {0.8f, 0.2f}},
        {{{"Y", 0.9f, 0.1f}, {"X", 0.9f, 0.9f}}, {0.9f, 0.1f}, {0.9f, 0.1f}},
        {{{"X", 0.0f, 1.0f}}, {1.0f, 0.0f}, {1.0f, 0.0f}},  // Y reached weight 0: removed
        {{{"X", 0.1f, 1.0f}}, {1.0f, 0.0f}, {1.0f, 0.0f}},
    });
}

TEST_CASE_FIXTURE(diagram_fixture, "diagram play_new: a new Y on top overrides X as it fades in") {
    base_state();
    REQUIRE(controller.play_new(looped(y), 0.5f) == 2);
    CHECK(controller.get_animation_parameters(2)->instance_index == 1);  // old Y holds 0
    // New Y weight v: position = lerp((w, 1-w), (0,1), v) = (w(1-v), 1 - w(1-v)).
    // step1: w=.6 v=.2 -> .48; step2: .7*.6=.42; step3: .8*.4=.32; step4: .9*.2=.18.
    run({
        {{{"Y", 0.5f, 0.5f}, {"X", 0.5f, 0.5f}, {"Y", 0.0f, 0.0f}}, {0.5f, 0.5f}, {0.5f, 0.5f}},
        {{{"Y", 0.6f, 0.4f}, {"X", 0.6f, 0.6f}, {"Y", 0.1f, 0.2f}}, {0.48f, 0.52f}, {0.5f, 0.5f}},
        {{{"Y", 0.7f, 0.3f}, {"X", 0.7f, 0.7f}, {"Y", 0.2f, 0.4f}}, {0.42f, 0.58f}, {0.4f, 0.6f}},
        {{{"Y", 0.8f, 0.2f}, {"X", 0.8f, 0.8f}, {"Y", 0.3f, 0.6f}}, {0.32f, 0.68f}, {0.3f, 0.7f}},
        {{{"Y", 0.9f, 0.1f}, {"X", 0.9f, 0.9f}, {"Y", 0.4f, 0.8f}}, {0.18f, 0.82f}, {0.2f, 0.8f}},
        {{{"X", 0.0f, 1.0f}, {"Y", 0.5f, 1.0f}}, {0.0f, 1.0f}, {0.0f, 1.0f}},
        {{{"X", 0.1f, 1.0f}, {"Y", 0.6f, 1.0f}}, {0.0f, 1.0f}, {0.0f, 1.0f}},
    });
}

TEST_CASE_FIXTURE(diagram_fixture, "diagram play_new_exclusive: X and the old Y fade out, only the new Y stays") {
    base_state();
    REQUIRE(controller.play_new_exclusive(looped(y), 0.5f) == 2);
    // X now heads to 0 over 0.5 s: weights .4 .3 .2 .1; old Y keeps its own (equal) delay.
    // Old Y and X have equal weight u: (u, 1-u); new Y v: (u(1-v), 1-u(1-v)).
    // step1: .4*.8=.32; step2: .3*.6=.18; step3: .2*.4=.08; step4: .1*.2=.02.
    run({
        {{{"Y", 0.5f, 0.5f}, {"X", 0.5f, 0.5f}, {"Y", 0.0f, 0.0f}}, {0.5f, 0.5f}, {0.5f, 0.5f}},
        {{{"Y", 0.6f, 0.4f}, {"X", 0.6f, 0.4f}, {"Y", 0.1f, 0.2f}}, {0.32f, 0.68f}, {0.3f, 0.7f}},
        {{{"Y", 0.7f, 0.3f}, {"X", 0.7f, 0.3f}, {"Y", 0.2f, 0.4f}}, {0.18f, 0.82f}, {0.2f, 0.8f}},
        {{{"Y", 0.8f, 0.2f}, {"X", 0.8f, 0.2f}, {"Y", 0.3f, 0.6f}}, {0.08f, 0.92f}, {0.1f, 0.9f}},
        {{{"Y", 0.9f, 0.1f}, {"X", 0.9f, 0.1f}, {"Y", 0.4f, 0.8f}}, {0.02f, 0.98f}, {0.0f, 1.0f}},
        {{{"Y", 0.5f, 1.0f}}, {0.0f, 1.0f}, {0.0f, 1.0f}},
        {{{"Y", 0.6f, 1.0f}}, {0.0f, 1.0f}, {0.0f, 1.0f}},
    });
}

TEST_CASE_FIXTURE(diagram_fixture, "diagram play_existing: the existing Y fades back in but X, on top, still wins") {
    base_state();
    REQUIRE(controller.play_existing(looped(y), 0.5f) == 0);
    // Y heads to 1 over 0.5 s (.6 .7 .8 .9 1); X on top lerps by its weight: (wX, 1-wX).
    run({
        {{{"Y", 0.5f, 0.5f}, {"X", 0.5f, 0.5f}}, {0.5f, 0.5f}, {0.5f, 0.5f}},
        {{{"Y", 0.6f, 0.6f}, {"X", 0.6f, 0.6f}}, {0.6f, 0.4f}, {0.6f, 0.4f}},
        {{{"Y", 0.7f, 0.7f}, {"X", 0.7f, 0.7f}}, {0.7f, 0.3f}, {0.7f, 0.3f}},
        {{{"Y", 0.8f, 0.8f}, {"X", 0.8f, 0.8f}}, {0.8f, 0.2f}, {0.8f, 0.2f}},
        {{{"Y", 0.9f, 0.9f}, {"X", 0.9f, 0.9f}}, {0.9f, 0.1f}, {0.9f, 0.1f}},
        {{{"Y", 0.0f, 1.0f}, {"X", 0.0f, 1.0f}}, {1.0f, 0.0f}, {1.0f, 0.0f}},
        {{{"Y", 0.1f, 1.0f}, {"X", 0.1f, 1.0f}}, {1.0f, 0.0f}, {1.0f, 0.0f}},
    });
}

TEST_CASE_FIXTURE(diagram_fixture, "diagram play_existing_exclusive: Y fades in, X fades out and is removed") {
    base_state();
    REQUIRE(controller.play_existing_exclusive(looped(y), 0.5f) == 0);
    // Y first sets (0,1,0); X lerps by .4 .3 .2 .1: (wX, 1-wX).
    run({
        {{{"Y", 0.5f, 0.5f}, {"X", 0.5f, 0.5f}}, {0.5f, 0.5f}, {0.5f, 0.5f}},
        {{{"Y", 0.6f, 0.6f}, {"X", 0.6f, 0.4f}}, {0.4f, 0.6f}, {0.4f, 0.6f}},
        {{{"Y", 0.7f, 0.7f}, {"X", 0.7f, 0.3f}}, {0.3f, 0.7f}, {0.3f, 0.7f}},
        {{{"Y", 0.8f, 0.8f}, {"X", 0.8f, 0.2f}}, {0.2f, 0.8f}, {0.2f, 0.8f}},
        {{{"Y", 0.9f, 0.9f}, {"X", 0.9f, 0.1f}}, {0.1f, 0.9f}, {0.1f, 0.9f}},
        {{{"Y", 0.0f, 1.0f}}, {0.0f, 1.0f}, {0.0f, 1.0f}},
        {{{"Y", 0.1f, 1.0f}}, {0.0f, 1.0f}, {0.0f, 1.0f}},
    });
}

TEST_CASE_FIXTURE(diagram_fixture, "diagram play_existing without Y: a new Y fades in over X") {
    x_alone();
    REQUIRE(controller.play_existing(looped(y), 0.5f) == 1);
    // X sets (1,0,0); new Y lerps by v = .2 .4 .6 .8 1: (1-v, v).
    run({
        {{{"X", 0.5f, 1.0f}, {"Y", 0.0f, 0.0f}}, {1.0f, 0.0f}, {1.0f, 0.0f}},
        {{{"X", 0.6f, 1.0f}, {"Y", 0.1f, 0.2f}}, {0.8f, 0.2f}, {0.8f, 0.2f}},
        {{{"X", 0.7f, 1.0f}, {"Y", 0.2f, 0.4f}}, {0.6f, 0.4f}, {0.6f, 0.4f}},
        {{{"X", 0.8f, 1.0f}, {"Y", 0.3f, 0.6f}}, {0.4f, 0.6f}, {0.4f, 0.6f}},
        {{{"X", 0.9f, 1.0f}, {"Y", 0.4f, 0.8f}}, {0.2f, 0.8f}, {0.2f, 0.8f}},
        {{{"X", 0.0f, 1.0f}, {"Y", 0.5f, 1.0f}}, {0.0f, 1.0f}, {0.0f, 1.0f}},
        {{{"X", 0.1f, 1.0f}, {"Y", 0.6f, 1.0f}}, {0.0f, 1.0f}, {0.0f, 1.0f}},
    });
}

TEST_CASE_FIXTURE(diagram_fixture, "diagram play_existing_exclusive without Y: X fades out while the new Y fades in") {
    x_alone();
    REQUIRE(controller.play_existing_exclusive(looped(y), 0.5f) == 1);
    // X is the first writer whatever its weight (1,0,0); Y lerps by v: (1-v, v).
    run({
        {{{"X", 0.5f, 1.0f}, {"Y", 0.0f, 0.0f}}, {1.0f, 0.0f}, {1.0f, 0.0f}},
        {{{"X", 0.6f, 0.8f}, {"Y", 0.1f, 0.2f}}, {0.8f, 0.2f}, {0.8f, 0.2f}},
        {{{"X", 0.7f, 0.6f}, {"Y", 0.2f, 0.4f}}, {0.6f, 0.4f}, {0.6f, 0.4f}},
        {{{"X", 0.8f, 0.4f}, {"Y", 0.3f, 0.6f}}, {0.4f, 0.6f}, {0.4f, 0.6f}},
        {{{"X", 0.9f, 0.2f}, {"Y", 0.4f, 0.8f}}, {0.2f, 0.8f}, {0.2f, 0.8f}},
        {{{"Y", 0.5f, 1.0f}}, {0.0f, 1.0f}, {0.0f, 1.0f}},
        {{{"Y", 0.6f, 1.0f}}, {0.0f, 1.0f}, {0.0f, 1.0f}},
    });
}
