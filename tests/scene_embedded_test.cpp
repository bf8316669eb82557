// The embedded scene graph and its adapter. Every expected number below is worked out by
// hand in the comments, not taken from the implementation.

#include <anim/scene/embedded_adapter.hpp>
#include <anim/scene/embedded_scene.hpp>

#include <doctest/doctest.h>

#include <glm/gtc/constants.hpp>

#include <cmath>
#include <iterator>
#include <ranges>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace {

using anim::errc;
using handle = anim::embedded_adapter::attribute_handle;
using node_target = anim::embedded_target::node_attribute_target<anim::default_value_types>;
using value_target = anim::embedded_target::stored_value<anim::default_value_types>;
using morph_target = anim::embedded_target::morph_weight<anim::default_value_types>;

constexpr float eps = 1e-5f;

bool near(const glm::vec3& a, const glm::vec3& b) {
    return std::abs(a.x - b.x) < eps && std::abs(a.y - b.y) < eps && std::abs(a.z - b.z) < eps;
}
bool near(const glm::vec4& a, const glm::vec4& b) {
    return std::abs(a.x - b.x) < eps && std::abs(a.y - b.y) < eps && std::abs(a.z - b.z) < eps &&
           std::abs(a.w - b.w) < eps;
}
bool near(const glm::quat& a, const glm::quat& b) {
    return std::abs(a.w - b.w) < eps && std::abs(a.x - b.x) < eps && std::abs(a.y - b.y) < eps &&
           std::abs(a.z - b.z) < eps;
}

glm::quat about(float degrees, const glm::vec3& axis) { return glm::angleAxis(glm::radians(degrees), axis); }

template <class T>
constexpr std::size_t type_of = anim::default_value_types::index_of<T>;

/// What the controller does: parse the track name, walk the node part, resolve the rest.
anim::result<handle> resolve(anim::embedded_adapter& adapter, anim::scene_node& from, std::string_view track,
                             std::size_t type_index) {
    auto path = anim::parse_attribute_path(track);
    REQUIRE(path.ok());
    anim::scene_node* node = &from;
    for (std::string_view name : path->nodes) {
        node = node->find_child(name);
        REQUIRE_MESSAGE(node != nullptr, "no node '" << std::string(name) << "' on the way to " << std::string(track));
    }
    return adapter.resolve_attribute(node, *path, type_index);
}

static_assert(std::random_access_iterator<anim::scene_node::child_range::iterator>);
static_assert(std::random_access_iterator<anim::scene_node::const_component_range::iterator>);

bool contains(const std::string& text, std::string_view part) { return text.find(part) != std::string::npos; }

}  // namespace

TEST_SUITE("scene embedded") {
    TEST_CASE("scene: nodes keep creation order, parents and stable addresses") {
        anim::scene s("World");
        anim::scene_node& root = s.root();
        CHECK(root.name() == "World");
        CHECK(root.parent() == nullptr);
        CHECK(&root.scene() == &s);

        anim::scene_node& a = root.create_child("A");
        anim::scene_node& b = root.create_child("B");
        anim::scene_node& c = root.create_child("C");
        anim::scene_node& a1 = a.create_child("A1");
        // Many more siblings must not move the earlier ones (children are held by unique_ptr).
        for (int i = 0; i < 100; ++i) root.create_child("filler " + std::to_string(i));
        CHECK(&root.child(0) == &a);
        CHECK(&root.child(1) == &b);
        CHECK(&root.child(2) == &c);
        CHECK(root.child_count() == 103);
        CHECK(a1.parent() == &a);
        CHECK(a.parent() == &root);

        std::vector<std::string> names;
        for (const anim::scene_node& child : std::as_const(a).children()) names.push_back(child.name());
        CHECK(names == std::vector<std::string>{"A1"});
        CHECK(root.children()[1].name() == "B");
        CHECK(std::ranges::size(root.children()) == 103);

        CHECK(root.find_child("B") == &b);
        CHECK(root.find_child("A1") == nullptr);  // not a direct child
        CHECK(root.find_descendant("A1") == &a1);
        CHECK(root.find_child("nope") == nullptr);
        CHECK(a1.is_in_subtree_of(root));
        CHECK(a1.is_in_subtree_of(a1));
        CHECK_FALSE(a.is_in_subtree_of(a1));

        SUBCASE("removing a child shifts the later ones and destroys the subtree") {
            CHECK(root.remove_child(b));
            CHECK(root.child_count() == 102);
            CHECK(&root.child(0) == &a);
            CHECK(&root.child(1) == &c);
            CHECK(root.find_child("B") == nullptr);
            CHECK(root.remove_child(a));
            CHECK(root.find_descendant("A1") == nullptr);
            CHECK(&root.child(0) == &c);
        }
        SUBCASE("removing something that is not a direct child does nothing") {
            CHECK_FALSE(root.remove_child(a1));
            CHECK_FALSE(b.remove_child(c));
            CHECK(root.child_count() == 103);
            CHECK(a.child_count() == 1);
        }
    }

    TEST_CASE("scene: duplicate names resolve depth-first, pre-order, children in order") {
        // The "Child B" hierarchy of docs/scene_adapter.md: Parent{ Child A, Parent{ Child A, Child B }, Child B }.
        anim::scene s;
        anim::scene_node& parent = s.root().create_child("Parent");
        parent.create_child("Child A");
        anim::scene_node& inner = parent.create_child("Parent");
        inner.create_child("Child A");
        anim::scene_node& deep_b = inner.create_child("Child B");
        anim::scene_node& near_b = parent.create_child("Child B");
        CHECK(parent.find_descendant("Child B") == &deep_b);
        CHECK(parent.find_child("Child B") == &near_b);
    }

    TEST_CASE("scene: world transform of a three-level chain") {
        anim::scene s;
        anim::scene_node& a = s.root().create_child("A");
        anim::scene_node& b = a.create_child("B");
        anim::scene_node& c = b.create_child("C");
        a.set_position({1, 2, 3});
        a.set_rotation(about(90, {0, 0, 1}));  // Rz90: x -> y, y -> -x
        a.set_scale(glm::vec3(2));
        b.set_position({1, 0, 0});
        b.set_rotation(about(90, {1, 0, 0}));  // Rx90: y -> z, z -> -y
        b.set_scale(glm::vec3(3));
        c.set_position({0, 1, 0});
        c.set_scale({1, 2, 3});

        // A: world = local.
        CHECK(near(a.world_transform().position, {1, 2, 3}));
        // B: (1,2,3) + Rz90 * (2 * (1,0,0)) = (1,2,3) + (0,2,0) = (1,4,3); scale 2 * 3 = 6.
        const anim::transform wb = b.world_transform();
        CHECK(near(wb.position, {1, 4, 3}));
        CHECK(near(wb.scale, glm::vec3(6)));
        // C: (1,4,3) + Rz90 * Rx90 * (6 * (0,1,0)); Rx90 (0,6,0) = (0,0,6); Rz90 keeps it -> (1,4,9).
        // Rotation Rz90 * Rx90 = (w=c*c, c*s, c*s... ) with c = s = sqrt(1/2): (0.5, 0.5, 0.5, 0.5).
        // Scale 6 * (1,2,3) = (6,12,18).
        const anim::transform wc = c.world_transform();
        CHECK(near(wc.position, {1, 4, 9}));
        CHECK(near(wc.rotation, glm::quat(0.5f, 0.5f, 0.5f, 0.5f)));
        CHECK(near(wc.scale, {6, 12, 18}));

        // The matrix maps C's local axes: x -> Rz90 Rx90 (6,0,0) = (0,6,0);
        // y -> Rz90 Rx90 (0,12,0) = Rz90 (0,0,12) = (0,0,12); z -> Rz90 Rx90 (0,0,18) = Rz90 (0,-18,0) = (18,0,0).
        const glm::mat4 m = c.world_matrix();
        CHECK(near(m[0], {0, 6, 0, 0}));
        CHECK(near(m[1], {0, 0, 12, 0}));
        CHECK(near(m[2], {18, 0, 0, 0}));
        CHECK(near(m[3], {1, 4, 9, 1}));
        // C's local point (1,0,0) lands at (1,4,9) + (0,6,0).
        CHECK(near(glm::vec3(m * glm::vec4(1, 0, 0, 1)), {1, 10, 9}));

        // The root's own transform counts too: moving it shifts everything.
        s.root().set_position({0, 0, -9});
        CHECK(near(c.world_transform().position, {1, 4, 0}));
        CHECK(near(glm::vec3(c.world_matrix()[3]), {1, 4, 0}));

        // local_transform / set_local_transform mirror the individual setters.
        anim::transform t;
        t.position = {5, 6, 7};
        c.set_local_transform(t);
        CHECK(c.position() == glm::vec3(5, 6, 7));
        CHECK(c.scale() == glm::vec3(1));
        CHECK(c.local_transform() == t);
    }

    TEST_CASE("scene: node variables") {
        anim::scene s;
        anim::scene_node& n = s.root().create_child("N");
        CHECK(n.variable("Speed") == nullptr);
        n.set_variable("Speed", 2.5f);
        n.set_variable("Display Name", std::string("hero"));
        REQUIRE(n.variable_as<float>("Speed"));
        CHECK(*n.variable_as<float>("Speed") == 2.5f);
        CHECK(n.variable_as<int>("Speed") == nullptr);
        CHECK(*n.variable_as<std::string>("Display Name") == "hero");
        const auto* speed = n.variable("Speed");
        n.set_variable("Speed", 4.0f);
        CHECK(n.variable("Speed") == speed);  // overwritten in place
        CHECK(*n.variable_as<float>("Speed") == 4.0f);
        CHECK(n.variables().size() == 2);
        CHECK(n.remove_variable("Speed"));
        CHECK_FALSE(n.remove_variable("Speed"));
        CHECK(n.variable("Speed") == nullptr);
    }

    TEST_CASE("scene: components of one type are selected by index") {
        anim::scene s;
        anim::scene_node& n = s.root().create_child("N");
        anim::component& shape0 = n.add_component("CollisionShape");
        anim::component& light = n.add_component("Light");
        anim::component& shape1 = n.add_component("CollisionShape");
        anim::component& shape2 = n.add_component("CollisionShape");
        CHECK(shape0.type_name() == "CollisionShape");
        CHECK(&shape0.node() == &n);
        CHECK(n.find_component("CollisionShape") == &shape0);
        CHECK(n.find_component("CollisionShape", 1) == &shape1);
        CHECK(n.find_component("CollisionShape", 2) == &shape2);
        CHECK(n.find_component("CollisionShape", 3) == nullptr);
        CHECK(n.find_component("Light", 0) == &light);
        CHECK(n.find_component("Light", 1) == nullptr);
        CHECK(n.find_component("Camera") == nullptr);
        CHECK(n.component_count("CollisionShape") == 3);
        CHECK(n.component_count() == 4);
        std::vector<std::string> types;
        for (const anim::component& c : std::as_const(n).components()) types.push_back(c.type_name());
        CHECK(types == std::vector<std::string>{"CollisionShape", "Light", "CollisionShape", "CollisionShape"});
        CHECK(&n.components()[1] == &light);
        CHECK(n.animated_model_component() == nullptr);

        shape1.set_attribute("Half Size", glm::vec3(1, 2, 3));
        CHECK(*shape1.attribute_as<glm::vec3>("Half Size") == glm::vec3(1, 2, 3));
        CHECK(shape0.attribute("Half Size") == nullptr);
        CHECK(shape1.attributes().size() == 1);
        CHECK(shape1.remove_attribute("Half Size"));
        CHECK(shape1.attribute("Half Size") == nullptr);

        CHECK(n.remove_component(shape0));
        CHECK(n.find_component("CollisionShape", 0) == &shape1);
        CHECK(n.find_component("CollisionShape", 1) == &shape2);
        anim::scene_node& other = s.root().create_child("Other");
        CHECK_FALSE(other.remove_component(shape1));
    }

    TEST_CASE("scene: animated model bones and morphs") {
        anim::scene s;
        anim::scene_node& body = s.root().create_child("Body");
        anim::scene_node& hips = body.create_child("Hips");
        anim::scene_node& spine = hips.create_child("Spine");
        anim::scene_node& head = spine.create_child("Head");

        anim::animated_model& model = body.add_animated_model();
        CHECK(&body.add_animated_model() == &model);  // at most one per node
        CHECK(model.type_name() == "AnimatedModel");
        CHECK(body.animated_model_component() == &model);
        CHECK(body.find_component("AnimatedModel") == &model);
        CHECK(body.component_count() == 1);

        CHECK(model.add_bone(hips) == 0);
        model.set_bones({&hips, &spine, &head});
        CHECK(model.bone_count() == 3);
        CHECK(&model.bone_node(1) == &spine);
        CHECK(model.find_bone("Head") == 2);
        CHECK(model.find_bone("Tail") == anim::npos);

        CHECK(model.morph_count() == 0);
        model.set_morph_count(4);
        CHECK(model.morph_weights() == std::vector<float>{0, 0, 0, 0});
        model.morph_weights()[2] = 0.25f;
        model.set_morph_count(5);
        CHECK(model.morph_weights() == std::vector<float>{0, 0, 0.25f, 0, 0});

        SUBCASE("removing a subtree drops its bones from the skeleton") {
            CHECK(hips.remove_child(spine));
            CHECK(model.bone_count() == 1);
            CHECK(&model.bone_node(0) == &hips);
            CHECK(model.find_bone("Head") == anim::npos);
        }
        SUBCASE("removing the model") {
            CHECK(body.remove_component(model));
            CHECK(body.animated_model_component() == nullptr);
            CHECK(body.find_component("AnimatedModel") == nullptr);
            anim::animated_model& again = body.add_animated_model();
            CHECK(again.bone_count() == 0);
        }
    }

    TEST_CASE("scene: structure_version moves on structural changes only") {
        anim::scene s;
        std::uint64_t v = s.structure_version();
        auto bumped = [&] {
            const std::uint64_t now = s.structure_version();
            const bool changed = now == v + 1;
            v = now;
            return changed;
        };
        auto unchanged = [&] { return s.structure_version() == v; };

        anim::scene_node& a = s.root().create_child("A");
        CHECK(bumped());
        anim::scene_node& b = a.create_child("B");
        CHECK(bumped());
        const std::uint64_t names = s.name_version();
        a.set_name("A2");  // a rename invalidates no binding: only the name version moves
        CHECK(unchanged());
        CHECK(s.name_version() == names + 1);
        a.set_name("A2");  // not a rename
        CHECK(unchanged());
        CHECK(s.name_version() == names + 1);
        anim::component& shape = a.add_component("CollisionShape");
        CHECK(bumped());
        anim::animated_model& model = a.add_animated_model();
        CHECK(bumped());
        a.add_animated_model();  // returns the existing one
        CHECK(unchanged());
        model.add_bone(b);
        CHECK(bumped());
        model.set_bones({&b});
        CHECK(bumped());
        model.set_morph_count(2);
        CHECK(bumped());
        model.set_morph_count(2);
        CHECK(unchanged());

        // Value writes are not structural.
        a.set_position({1, 2, 3});
        a.set_rotation(about(30, {0, 1, 0}));
        a.set_scale(glm::vec3(2));
        a.set_local_transform({});
        b.set_variable("Speed", 1.0f);  // adding a variable: no binding can point at it yet
        b.set_variable("Speed", 2.0f);
        shape.set_attribute("Size", 1.0f);
        shape.set_attribute("Size", 3.0f);
        model.morph_weights()[0] = 1.0f;
        CHECK(unchanged());

        // Type changes and removals of values invalidate resolved bindings.
        b.set_variable("Speed", 2);
        CHECK(bumped());
        shape.set_attribute("Size", glm::vec3(1));
        CHECK(bumped());
        CHECK(b.remove_variable("Speed"));
        CHECK(bumped());
        CHECK(shape.remove_attribute("Size"));
        CHECK(bumped());
        CHECK(a.remove_component(shape));
        CHECK(bumped());
        CHECK_FALSE(a.remove_component(b.add_component("Elsewhere")));  // not a's component
        CHECK(bumped());                                                // (the add_component)
        CHECK(a.remove_child(b));
        CHECK(bumped());  // one bump, even though it also emptied the bone list
        CHECK(model.bone_count() == 0);
        CHECK(s.root().remove_child(a));
        CHECK(bumped());
    }

    TEST_CASE("scene adapter: hierarchy and bone access") {
        anim::scene s;
        anim::embedded_adapter adapter(s);
        anim::scene_node& body = s.root().create_child("Body");
        anim::scene_node& hips = body.create_child("Hips");
        anim::scene_node& knee = hips.create_child("Knee");
        anim::animated_model& model = body.add_animated_model();
        model.set_bones({&hips, &knee});

        CHECK(adapter.root() == &s.root());
        CHECK(adapter.name(&body) == "Body");
        CHECK(adapter.parent(&hips) == &body);
        CHECK(adapter.parent(adapter.root()) == nullptr);
        CHECK(adapter.child_count(&body) == 1);
        CHECK(adapter.child(&body, 0) == &hips);
        CHECK(adapter.skeleton(&body) == &model);
        CHECK(adapter.skeleton(&hips) == nullptr);
        CHECK(adapter.bone_count(&model) == 2);
        CHECK(adapter.bone_node(&model, 1) == &knee);
        CHECK(adapter.structure_version() == s.structure_version());

        anim::transform t;
        t.position = {0, 1, 0};
        t.rotation = about(90, {1, 0, 0});
        adapter.set_bone_pose(&model, 1, t);
        CHECK(knee.local_transform() == t);  // a bone pose is the bone node's local transform
        CHECK(adapter.bone_pose(&model, 1) == t);
        t.scale = glm::vec3(2);
        adapter.set_local_transform(&hips, t);
        CHECK(hips.local_transform() == t);
        CHECK(adapter.local_transform(&hips) == t);
        CHECK(adapter.bone_pose(&model, 0) == t);
    }

    TEST_CASE("scene adapter: every attribute path form resolves and writes") {
        anim::scene s;
        anim::embedded_adapter adapter(s);
        anim::scene_node& root = s.root();
        anim::scene_node& some = root.create_child("Some Node");
        anim::scene_node& parent = root.create_child("Parent Node");
        anim::scene_node& child = parent.create_child("Child Node");
        for (int i = 0; i < 4; ++i) some.add_component("CollisionShape").set_attribute("Size", glm::vec3(float(i)));
        child.add_component("UserComponent").set_attribute("Attribute", 1.0f);
        some.set_variable("Variable Name", 10);
        anim::animated_model& model = some.add_animated_model();
        model.set_morph_count(4);
        model.set_attribute("Cast Shadows", true);
        const std::uint64_t version = s.structure_version();
        const std::uint64_t names = s.name_version();

        SUBCASE("node transform attributes") {
            auto pos = resolve(adapter, root, "@/Position", type_of<glm::vec3>);
            REQUIRE(pos.ok());
            REQUIRE(std::holds_alternative<node_target>(*pos));
            CHECK(std::get<node_target>(*pos).attribute == anim::node_attribute::position);
            CHECK(std::get<node_target>(*pos).node == &root);
            adapter.write_attribute(*pos, glm::vec3(1, 2, 3));
            CHECK(root.position() == glm::vec3(1, 2, 3));

            auto rot = resolve(adapter, root, "Some Node/@/Rotation", type_of<glm::quat>);
            REQUIRE(rot.ok());
            adapter.write_attribute(*rot, about(90, {0, 1, 0}));
            CHECK(near(some.rotation(), about(90, {0, 1, 0})));

            auto scale = resolve(adapter, root, "Parent Node/Child Node/@/Scale", type_of<glm::vec3>);
            REQUIRE(scale.ok());
            REQUIRE(std::holds_alternative<node_target>(*scale));
            CHECK(std::get<node_target>(*scale).attribute == anim::node_attribute::scale);
            CHECK(std::get<node_target>(*scale).node == &child);
            adapter.write_attribute(*scale, glm::vec3(4, 5, 6));
            CHECK(child.scale() == glm::vec3(4, 5, 6));
            CHECK(child.position() == glm::vec3(0));
            CHECK(s.structure_version() == version);
        }
        SUBCASE("node name") {
            auto name = resolve(adapter, root, "Parent Node/@/Name", type_of<std::string>);
            REQUIRE(name.ok());
            adapter.write_attribute(*name, std::string("Renamed"));
            CHECK(parent.name() == "Renamed");
            // Bindings hold nodes: a rename moves the name version only (docs/controller.md).
            CHECK(s.structure_version() == version);
            CHECK(s.name_version() == names + 1);
            adapter.write_attribute(*name, std::string("Renamed"));
            CHECK(s.name_version() == names + 1);
        }
        SUBCASE("component with index and an attribute name with spaces") {
            auto size = resolve(adapter, root, "Some Node/@CollisionShape#3/Size", type_of<glm::vec3>);
            REQUIRE(size.ok());
            REQUIRE(std::holds_alternative<value_target>(*size));
            adapter.write_attribute(*size, glm::vec3(7, 8, 9));
            CHECK(*some.find_component("CollisionShape", 3)->attribute_as<glm::vec3>("Size") == glm::vec3(7, 8, 9));
            CHECK(*some.find_component("CollisionShape", 2)->attribute_as<glm::vec3>("Size") == glm::vec3(2));
            // #0 and no index are the same component.
            auto first = resolve(adapter, root, "Some Node/@CollisionShape/Size", type_of<glm::vec3>);
            auto zero = resolve(adapter, root, "Some Node/@CollisionShape#0/Size", type_of<glm::vec3>);
            REQUIRE(first.ok());
            REQUIRE(zero.ok());
            CHECK(std::get<value_target>(*first).value == std::get<value_target>(*zero).value);
            CHECK(std::get<value_target>(*first).value == some.find_component("CollisionShape", 0)->attribute("Size"));

            auto shadows = resolve(adapter, root, "Some Node/@AnimatedModel/Cast Shadows", type_of<bool>);
            REQUIRE(shadows.ok());
            adapter.write_attribute(*shadows, false);
            CHECK(*model.attribute_as<bool>("Cast Shadows") == false);
        }
        SUBCASE("user component on a nested node") {
            auto attr = resolve(adapter, root, "Parent Node/Child Node/@UserComponent/Attribute", type_of<float>);
            REQUIRE(attr.ok());
            adapter.write_attribute(*attr, 0.5f);
            CHECK(*child.find_component("UserComponent")->attribute_as<float>("Attribute") == 0.5f);
        }
        SUBCASE("existing variable") {
            auto var = resolve(adapter, root, "Some Node/@/Variables/Variable Name", type_of<int>);
            REQUIRE(var.ok());
            CHECK(std::get<value_target>(*var).value == some.variable("Variable Name"));
            adapter.write_attribute(*var, 42);
            CHECK(*some.variable_as<int>("Variable Name") == 42);
        }
        SUBCASE("missing variables are created with the default of the track's type") {
            auto f = resolve(adapter, some, "@/Variables/Blend Amount", type_of<float>);
            auto q = resolve(adapter, some, "@/Variables/Aim", type_of<glm::quat>);
            auto c = resolve(adapter, some, "@/Variables/Tint", type_of<anim::colour>);
            REQUIRE(f.ok());
            REQUIRE(q.ok());
            REQUIRE(c.ok());
            CHECK(*some.variable_as<float>("Blend Amount") == 0.0f);
            CHECK(*some.variable_as<glm::quat>("Aim") == glm::quat(1, 0, 0, 0));
            CHECK(*some.variable_as<anim::colour>("Tint") == anim::colour{0, 0, 0, 1});
            CHECK(s.structure_version() == version);  // creation does not force a re-resolve
            // Resolving again finds the same storage; writes land there.
            auto again = resolve(adapter, some, "@/Variables/Blend Amount", type_of<float>);
            REQUIRE(again.ok());
            CHECK(std::get<value_target>(*again).value == std::get<value_target>(*f).value);
            adapter.write_attribute(*f, 0.75f);
            CHECK(*some.variable_as<float>("Blend Amount") == 0.75f);
            // A variable name may itself contain a slash: everything after "Variables/" is the name.
            auto slashed = resolve(adapter, some, "@/Variables/a/b", type_of<int>);
            REQUIRE(slashed.ok());
            CHECK(some.variable_as<int>("a/b") != nullptr);
        }
        SUBCASE("morph weights") {
            auto morph = resolve(adapter, root, "Some Node/@AnimatedModel/Morphs/3", type_of<float>);
            REQUIRE(morph.ok());
            REQUIRE(std::holds_alternative<morph_target>(*morph));
            CHECK(std::get<morph_target>(*morph).model == &model);
            CHECK(std::get<morph_target>(*morph).index == 3);
            adapter.write_attribute(*morph, 0.6f);
            CHECK(model.morph_weights() == std::vector<float>{0, 0, 0, 0.6f});
            auto first = resolve(adapter, some, "@AnimatedModel/Morphs/0", type_of<float>);
            REQUIRE(first.ok());
            adapter.write_attribute(*first, 1.0f);
            CHECK(model.morph_weights() == std::vector<float>{1, 0, 0, 0.6f});
            // Shrinking behind the adapter's back must not make the write go out of bounds.
            model.morph_weights().resize(2);
            adapter.write_attribute(*morph, 0.9f);
            CHECK(model.morph_weights() == std::vector<float>{1, 0});
        }
        SUBCASE("handles stay valid while more values are added") {
            auto var = resolve(adapter, some, "@/Variables/Variable Name", type_of<int>);
            auto size = resolve(adapter, some, "@CollisionShape#1/Size", type_of<glm::vec3>);
            REQUIRE(var.ok());
            REQUIRE(size.ok());
            anim::component& shape1 = *some.find_component("CollisionShape", 1);
            for (int i = 0; i < 200; ++i) {
                // std::string(...).append: g++ 12 reports a false -Wrestrict for "v" + to_string at -O2.
                some.set_variable(std::string("v").append(std::to_string(i)), i);
                shape1.set_attribute(std::string("a").append(std::to_string(i)), float(i));
            }
            adapter.write_attribute(*var, 5);
            adapter.write_attribute(*size, glm::vec3(5));
            CHECK(*some.variable_as<int>("Variable Name") == 5);
            CHECK(*shape1.attribute_as<glm::vec3>("Size") == glm::vec3(5));
        }
        SUBCASE("a write whose type no longer matches the target is dropped") {
            auto var = resolve(adapter, some, "@/Variables/Variable Name", type_of<int>);
            REQUIRE(var.ok());
            some.set_variable("Variable Name", std::string("now a string"));
            CHECK(s.structure_version() == version + 1);
            adapter.write_attribute(*var, 3);
            CHECK(*some.variable_as<std::string>("Variable Name") == "now a string");
        }
        SUBCASE("an unresolved handle writes nothing") {
            adapter.write_attribute(handle{}, 1.0f);
            CHECK(s.structure_version() == version);
        }
    }

    TEST_CASE("scene adapter: every unresolvable path is an error naming what is missing") {
        anim::scene s;
        anim::embedded_adapter adapter(s);
        anim::scene_node& n = s.root().create_child("Some Node");
        anim::scene_node& plain = s.root().create_child("Plain");
        for (int i = 0; i < 4; ++i) n.add_component("CollisionShape").set_attribute("Size", glm::vec3(1));
        n.set_variable("Speed", 3);
        n.add_animated_model().set_morph_count(4);

        struct error_case {
            anim::scene_node* node;
            const char* track;
            std::size_t type;
            errc code;
            std::vector<std::string_view> mentions;
        };
        const std::vector<error_case> cases = {
            {&n, "@/Position", type_of<float>, errc::type_mismatch, {"Position", "vec3", "float", "Some Node"}},
            {&n, "@/Rotation", type_of<glm::vec4>, errc::type_mismatch, {"Rotation", "quat", "vec4"}},
            {&n, "@/Scale", type_of<glm::quat>, errc::type_mismatch, {"Scale", "vec3", "quat"}},
            {&n, "@/Name", type_of<int>, errc::type_mismatch, {"Name", "string", "int"}},
            {&n, "@/Bogus Attribute", type_of<float>, errc::unresolved_binding, {"Bogus Attribute", "Some Node"}},
            {&n, "@/Position/x", type_of<glm::vec3>, errc::unresolved_binding, {"Position", "sub-attribute", "'x'"}},
            {&n, "@/Variables", type_of<float>, errc::unresolved_binding, {"Variables", "variable name"}},
            {&n, "@/Variables/Speed", type_of<float>, errc::type_mismatch, {"variable 'Speed'", "int", "float"}},
            {&n, "@Missing/Attr", type_of<float>, errc::unresolved_binding, {"'Missing' #0", "Some Node"}},
            {&n,
             "@CollisionShape#4/Size",
             type_of<glm::vec3>,
             errc::unresolved_binding,
             {"'CollisionShape' #4", "it has 4"}},
            {&n,
             "@CollisionShape#1/No Such",
             type_of<float>,
             errc::unresolved_binding,
             {"'No Such'", "'CollisionShape' #1"}},
            {&n, "@CollisionShape#2/Size", type_of<glm::vec2>, errc::type_mismatch, {"'Size'", "#2", "vec3", "vec2"}},
            {&n, "@CollisionShape/Size/x", type_of<float>, errc::unresolved_binding, {"'Size'", "sub-attribute 'x'"}},
            {&n, "@AnimatedModel/Morphs/4", type_of<float>, errc::unresolved_binding, {"no morph 4", "it has 4"}},
            {&n, "@AnimatedModel/Morphs/99", type_of<float>, errc::unresolved_binding, {"morph 99"}},
            {&n, "@AnimatedModel/Morphs/x3", type_of<float>, errc::unresolved_binding, {"'x3'", "decimal"}},
            {&n, "@AnimatedModel/Morphs/-1", type_of<float>, errc::unresolved_binding, {"'-1'"}},
            {&n, "@AnimatedModel/Morphs", type_of<float>, errc::unresolved_binding, {"Morphs", "morph index"}},
            {&n, "@AnimatedModel/Morphs/1", type_of<glm::vec3>, errc::type_mismatch, {"morph 1", "float", "vec3"}},
            {&n,
             "@AnimatedModel#1/Morphs/0",
             type_of<float>,
             errc::unresolved_binding,
             {"'AnimatedModel' #1", "it has 1"}},
            {&n, "@AnimatedModel/Weights", type_of<float>, errc::unresolved_binding, {"'Weights'"}},
            {&plain,
             "@AnimatedModel/Morphs/0",
             type_of<float>,
             errc::unresolved_binding,
             {"'AnimatedModel' #0", "Plain"}},
            {&n, "@/Position", anim::default_value_types::size, errc::type_mismatch, {"type index"}},
        };
        for (const auto& c : cases) {
            CAPTURE(c.track);
            auto r = resolve(adapter, *c.node, c.track, c.type);
            REQUIRE_FALSE(r.ok());
            CHECK(r.error().code() == c.code);
            for (std::string_view part : c.mentions) {
                CAPTURE(part);
                CHECK_MESSAGE(contains(r.error().message(), part), r.error().message());
            }
        }
        // Errors have no side effects: the mismatched variable kept its type.
        CHECK(*n.variable_as<int>("Speed") == 3);

        auto path = anim::parse_attribute_path("@/Position");
        REQUIRE(path.ok());
        auto none = adapter.resolve_attribute(nullptr, *path, type_of<glm::vec3>);
        REQUIRE_FALSE(none.ok());
        CHECK(none.error().code() == errc::unresolved_binding);
    }

    TEST_CASE("scene adapter: a custom value type list") {
        // No vec3 or quat in the list: node transform attributes cannot be animated as variants,
        // everything else works.
        using small_types = anim::type_list<float, int>;
        static_assert(anim::scene_adapter<anim::basic_embedded_adapter<small_types>>);
        anim::basic_scene<small_types> s;
        anim::basic_embedded_adapter<small_types> adapter(s);
        auto& n = s.root().create_child("N");
        n.add_animated_model().set_morph_count(1);

        auto pos_path = anim::parse_attribute_path("@/Position");
        REQUIRE(pos_path.ok());
        auto pos = adapter.resolve_attribute(&n, *pos_path, 0);
        REQUIRE_FALSE(pos.ok());
        CHECK(pos.error().code() == errc::type_mismatch);
        CHECK(contains(pos.error().message(), "not in the value type list"));

        auto var_path = anim::parse_attribute_path("@/Variables/Count");
        REQUIRE(var_path.ok());
        auto var = adapter.resolve_attribute(&n, *var_path, small_types::index_of<int>);
        REQUIRE(var.ok());
        adapter.write_attribute(*var, 7);
        CHECK(*n.variable_as<int>("Count") == 7);

        auto morph_path = anim::parse_attribute_path("@AnimatedModel/Morphs/0");
        REQUIRE(morph_path.ok());
        auto morph = adapter.resolve_attribute(&n, *morph_path, small_types::index_of<float>);
        REQUIRE(morph.ok());
        adapter.write_attribute(*morph, 0.5f);
        CHECK(n.animated_model_component()->morph_weights()[0] == 0.5f);
    }

}  // TEST_SUITE
