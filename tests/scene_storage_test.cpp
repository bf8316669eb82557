// Where the embedded scene keeps node transforms (docs/scene_adapter.md, "Memory layout"):
// per-scene blocks of slots in creation order, a free list for removed nodes, references that
// stay valid while the node lives, and bone writes that go straight to the slots.

#include <anim/scene/detail/transform_storage.hpp>
#include <anim/scene/embedded_adapter.hpp>
#include <anim/scene/embedded_scene.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace {

using storage = anim::detail::transform_storage;

// Built by appending: g++ 12 reports a false -Wrestrict on "text" + std::to_string at -O2.
std::string name(const char* prefix, int i) {
    std::string text(prefix);
    text.append(std::to_string(i));
    return text;
}

anim::transform numbered(float i) {
    anim::transform t;
    t.position = {i, 2.0f * i, -i};
    t.rotation = glm::quat(0.0f, 1.0f, 0.0f, 0.0f);  // 180 degrees about x, a unit quaternion
    t.scale = {i + 1.0f, 1.0f, 0.5f};
    return t;
}

TEST_SUITE("scene storage") {
    TEST_CASE("transform storage: slots come in order, one block at a time, and are reused last-freed first") {
        storage s;
        CHECK(s.size() == 0);
        CHECK(s.capacity() == 0);

        std::vector<anim::transform*> slots;
        for (std::size_t i = 0; i < storage::block_size + 1; ++i) slots.push_back(s.acquire());
        // A full block and one slot of a second block.
        CHECK(s.size() == storage::block_size + 1);
        CHECK(s.capacity() == 2 * storage::block_size);
        for (std::size_t i = 1; i < storage::block_size; ++i) CHECK(slots[i] == slots[0] + i);
        for (const anim::transform* t : slots) CHECK(*t == anim::transform{});

        *slots[5] = numbered(5.0f);
        *slots[9] = numbered(9.0f);
        s.release(slots[5]);
        s.release(slots[9]);
        CHECK(s.size() == storage::block_size - 1);

        // The last released comes back first, reset to the identity; then the one before.
        anim::transform* a = s.acquire();
        anim::transform* b = s.acquire();
        CHECK(a == slots[9]);
        CHECK(b == slots[5]);
        CHECK(*a == anim::transform{});
        CHECK(*b == anim::transform{});
        // Free list empty again: the next slot is the second one of the second block.
        CHECK(s.acquire() == slots[storage::block_size] + 1);
        CHECK(s.size() == storage::block_size + 2);
        CHECK(s.capacity() == 2 * storage::block_size);
        // Neighbours of the released slots were not touched.
        CHECK(*slots[4] == anim::transform{});
        CHECK(*slots[6] == anim::transform{});
    }

    TEST_CASE("scene storage: a character's joints created in a row have adjacent transforms") {
        anim::scene scene;
        anim::scene_node& actor = scene.root().create_child("actor");
        std::vector<anim::scene_node*> joints;
        anim::scene_node* parent = &actor;
        for (int j = 0; j < 67; ++j) {
            joints.push_back(&parent->create_child(name("joint", j)));
            parent = joints.back();
        }
        // Root and actor take the first two slots of the first block, so all 67 fit in it.
        CHECK(&actor.local_transform() == &scene.root().local_transform() + 1);
        for (std::size_t j = 0; j < joints.size(); ++j)
            CHECK(&joints[j]->local_transform() == &actor.local_transform() + 1 + j);
    }

    TEST_CASE("scene storage: references stay valid and values kept across many node creations") {
        anim::scene scene;
        anim::scene_node& first = scene.root().create_child("first");
        first.set_local_transform(numbered(7.0f));
        const anim::transform& ref = first.local_transform();
        const glm::vec3& position = first.position();

        // 3,000 more nodes: three more blocks.
        std::vector<anim::scene_node*> nodes;
        for (int i = 0; i < 3000; ++i) {
            nodes.push_back(&scene.root().create_child(name("n", i)));
            nodes.back()->set_local_transform(numbered(static_cast<float>(i)));
        }
        CHECK(&ref == &first.local_transform());
        CHECK(&position == &first.position());
        CHECK(ref.position == glm::vec3(7.0f, 14.0f, -7.0f));
        CHECK(ref.scale == glm::vec3(8.0f, 1.0f, 0.5f));
        for (int i = 0; i < 3000; ++i) {
            const float f = static_cast<float>(i);
            CHECK(nodes[static_cast<std::size_t>(i)]->position() == glm::vec3(f, 2.0f * f, -f));
            CHECK(nodes[static_cast<std::size_t>(i)]->scale() == glm::vec3(f + 1.0f, 1.0f, 0.5f));
        }
    }

    TEST_CASE("scene storage: removing a node keeps its neighbours' values; a new node starts at the identity") {
        anim::scene scene;
        anim::scene_node& a = scene.root().create_child("a");
        anim::scene_node& b = scene.root().create_child("b");
        anim::scene_node& c = scene.root().create_child("c");
        a.set_position({1.0f, 0.0f, 0.0f});
        b.set_position({2.0f, 0.0f, 0.0f});
        b.set_scale({3.0f, 3.0f, 3.0f});
        c.set_position({3.0f, 0.0f, 0.0f});
        const anim::transform* b_slot = &b.local_transform();

        REQUIRE(scene.root().remove_child(b));
        CHECK(a.position() == glm::vec3(1.0f, 0.0f, 0.0f));
        CHECK(c.position() == glm::vec3(3.0f, 0.0f, 0.0f));

        // The new node takes b's slot (the free list is used first) but not b's values.
        anim::scene_node& d = scene.root().create_child("d");
        CHECK(&d.local_transform() == b_slot);
        CHECK(d.local_transform() == anim::transform{});
        d.set_position({4.0f, 0.0f, 0.0f});
        CHECK(a.position() == glm::vec3(1.0f, 0.0f, 0.0f));
        CHECK(c.position() == glm::vec3(3.0f, 0.0f, 0.0f));
        CHECK(d.position() == glm::vec3(4.0f, 0.0f, 0.0f));
        CHECK(d.scale() == glm::vec3(1.0f));
    }

    TEST_CASE("scene storage: removing a subtree frees all its slots, and they are all reused") {
        anim::scene scene;
        anim::scene_node& keep = scene.root().create_child("keep");
        anim::scene_node& doomed = scene.root().create_child("doomed");
        std::vector<const anim::transform*> doomed_slots{&doomed.local_transform()};
        anim::scene_node* parent = &doomed;
        for (int j = 0; j < 10; ++j) {
            parent = &parent->create_child(name("j", j));
            parent->set_position({static_cast<float>(j), 0.0f, 0.0f});
            doomed_slots.push_back(&parent->local_transform());
        }
        anim::scene_node& after = scene.root().create_child("after");
        keep.set_position({-1.0f, 0.0f, 0.0f});
        after.set_position({-2.0f, 0.0f, 0.0f});

        REQUIRE(scene.root().remove_child(doomed));
        CHECK(keep.position() == glm::vec3(-1.0f, 0.0f, 0.0f));
        CHECK(after.position() == glm::vec3(-2.0f, 0.0f, 0.0f));

        // Eleven new nodes get exactly the eleven freed slots (in some order), all identity;
        // the twelfth gets the slot after "after".
        std::vector<const anim::transform*> reused;
        for (int i = 0; i < 11; ++i) {
            const anim::scene_node& n = scene.root().create_child(name("new", i));
            CHECK(n.local_transform() == anim::transform{});
            reused.push_back(&n.local_transform());
        }
        std::sort(doomed_slots.begin(), doomed_slots.end());
        std::sort(reused.begin(), reused.end());
        CHECK(reused == doomed_slots);
        CHECK(&scene.root().create_child("twelfth").local_transform() == &after.local_transform() + 1);
    }

    TEST_CASE("scene storage: bone writes go to the bone nodes, also after bones are dropped or replaced") {
        anim::scene scene;
        anim::scene_node& actor = scene.root().create_child("actor");
        anim::scene_node& x = actor.create_child("x");
        anim::scene_node& limb = actor.create_child("limb");
        anim::scene_node& y = limb.create_child("y");
        anim::scene_node& z = actor.create_child("z");
        anim::animated_model& model = actor.add_animated_model();
        CHECK(model.add_bone(x) == 0);
        CHECK(model.add_bone(y) == 1);
        CHECK(model.add_bone(z) == 2);

        anim::embedded_adapter adapter(scene);
        adapter.set_bone_pose(&model, 0, numbered(1.0f));
        adapter.set_bone_pose(&model, 1, numbered(2.0f));
        adapter.set_bone_pose(&model, 2, numbered(3.0f));
        CHECK(x.local_transform() == numbered(1.0f));
        CHECK(y.local_transform() == numbered(2.0f));
        CHECK(z.local_transform() == numbered(3.0f));
        CHECK(adapter.bone_pose(&model, 1) == numbered(2.0f));

        // Dropping the limb drops bone y: z becomes bone 1 and bone writes follow it.
        REQUIRE(actor.remove_child(limb));
        REQUIRE(model.bone_count() == 2);
        CHECK(&model.bone_node(1) == &z);
        adapter.set_bone_pose(&model, 1, numbered(4.0f));
        CHECK(z.local_transform() == numbered(4.0f));
        CHECK(x.local_transform() == numbered(1.0f));
        CHECK(adapter.bone_pose(&model, 0) == numbered(1.0f));

        // A node created in y's freed slot is not a bone: writing bone 1 leaves it alone.
        anim::scene_node& w = actor.create_child("w");
        adapter.set_bone_pose(&model, 1, numbered(5.0f));
        CHECK(w.local_transform() == anim::transform{});
        CHECK(z.local_transform() == numbered(5.0f));

        // A replaced bone list: writes follow the new list.
        model.set_bones({&w, &x});
        adapter.set_bone_pose(&model, 0, numbered(6.0f));
        adapter.set_bone_pose(&model, 1, numbered(7.0f));
        CHECK(w.local_transform() == numbered(6.0f));
        CHECK(x.local_transform() == numbered(7.0f));
        CHECK(z.local_transform() == numbered(5.0f));
        CHECK(adapter.bone_pose(&model, 0) == numbered(6.0f));
    }

    TEST_CASE("scene storage: bone writes are right whether or not the bones' transforms lie in a row") {
        anim::scene scene;                                             // slot 0: root
        anim::scene_node& actor = scene.root().create_child("actor");  // slot 1
        // Filler so that the chain below straddles the first block's end: slots 2 .. 1019.
        for (std::size_t i = 2; i < anim::detail::transform_storage::block_size - 4; ++i)
            (void)scene.root().create_child("filler");
        std::vector<anim::scene_node*> chain;  // slots 1020 .. 1023, then the second block
        anim::scene_node* parent = &actor;
        for (int j = 0; j < 8; ++j) chain.push_back(parent = &parent->create_child(name("c", j)));
        CHECK(&chain[3]->local_transform() == &chain[0]->local_transform() + 3);
        CHECK(&chain[4]->local_transform() != &chain[3]->local_transform() + 1);

        anim::embedded_adapter adapter(scene);
        const auto write_all = [&](anim::animated_model& m, float base) {
            for (std::size_t i = 0; i < m.bone_count(); ++i)
                adapter.set_bone_pose(&m, i, numbered(base + static_cast<float>(i)));
        };

        // Bones in a row (chain 4..7, all in the second block).
        anim::animated_model& model = actor.add_animated_model();
        for (std::size_t j = 4; j < 8; ++j) model.add_bone(*chain[j]);
        write_all(model, 10.0f);
        for (std::size_t j = 4; j < 8; ++j)
            CHECK(chain[j]->local_transform() == numbered(6.0f + static_cast<float>(j)));

        // Across the block boundary (chain 0..7).
        model.set_bones({chain.begin(), chain.end()});
        write_all(model, 20.0f);
        for (std::size_t j = 0; j < 8; ++j)
            CHECK(chain[j]->local_transform() == numbered(20.0f + static_cast<float>(j)));

        // In a row again (chain 0..3), then one bone out of order appended (chain 2).
        model.set_bones({chain[0], chain[1], chain[2], chain[3]});
        write_all(model, 30.0f);
        for (std::size_t j = 0; j < 4; ++j)
            CHECK(chain[j]->local_transform() == numbered(30.0f + static_cast<float>(j)));
        CHECK(chain[4]->local_transform() == numbered(24.0f));
        CHECK(model.add_bone(*chain[6]) == 4);
        write_all(model, 40.0f);
        for (std::size_t j = 0; j < 4; ++j)
            CHECK(chain[j]->local_transform() == numbered(40.0f + static_cast<float>(j)));
        CHECK(chain[5]->local_transform() == numbered(25.0f));
        CHECK(chain[6]->local_transform() == numbered(44.0f));

        // Reverse order.
        model.set_bones({chain[3], chain[2], chain[1], chain[0]});
        write_all(model, 50.0f);
        for (std::size_t j = 0; j < 4; ++j)
            CHECK(chain[j]->local_transform() == numbered(53.0f - static_cast<float>(j)));

        // Removing bone chain 2 (with its subtree 3..7) leaves bones chain 0 and 1.
        model.set_bones({chain[0], chain[1], chain[2]});
        REQUIRE(chain[1]->remove_child(*chain[2]));
        REQUIRE(model.bone_count() == 2);
        write_all(model, 60.0f);
        CHECK(chain[0]->local_transform() == numbered(60.0f));
        CHECK(chain[1]->local_transform() == numbered(61.0f));
    }

    TEST_CASE("scene storage: a scene with removed and live nodes over several blocks is destroyed cleanly") {
        // Run under AddressSanitizer by scripts/test.sh: every slot is released into storage
        // that is still alive, and each block is freed once.
        auto scene = std::make_unique<anim::scene>("root");
        std::vector<anim::scene_node*> actors;
        for (int i = 0; i < 40; ++i) {
            anim::scene_node& actor = scene->root().create_child(name("actor", i));
            anim::animated_model& model = actor.add_animated_model();
            anim::scene_node* parent = &actor;
            for (int j = 0; j < 30; ++j) {
                parent = &parent->create_child("j");
                model.add_bone(*parent);
            }
            actors.push_back(&actor);
        }
        for (std::size_t i = 0; i < actors.size(); i += 3) REQUIRE(scene->root().remove_child(*actors[i]));
        CHECK(scene->root().child_count() == 26);  // 40 minus actors 0, 3, ..., 39 (14 of them)
        CHECK(actors[1]->animated_model_component()->bone_count() == 30);
        scene.reset();
        CHECK(scene == nullptr);
    }
}

}  // namespace
