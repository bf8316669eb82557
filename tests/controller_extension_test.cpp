// docs/scene_adapter.md and docs/controller.md, "Policies": the controller drives a foreign scene graph through a user adapter, animates a
// user value type through a value_traits specialisation, and takes a replaced policy while
// the others stay the defaults.

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include <memory>
#include <string>
#include <vector>

namespace game {

/// A user math type the library knows nothing about.
struct temperature {
    float kelvin = 0.0f;
    friend bool operator==(temperature, temperature) = default;
};

}  // namespace game

// Blending a user type: specialise the customisation point, no library edits.
template <>
struct anim::value_traits<game::temperature> {
    static constexpr bool interpolable = true;
    static constexpr bool cubic = false;
    static constexpr bool additive = true;
    static constexpr const char* name = "temperature";
    static game::temperature lerp(game::temperature a, game::temperature b, float t) {
        return {a.kelvin + (b.kelvin - a.kelvin) * t};
    }
    static game::temperature hermite(game::temperature p0, game::temperature, game::temperature, game::temperature,
                                     float) {
        return p0;
    }
    static game::temperature add_difference(game::temperature base, game::temperature s, game::temperature r, float w) {
        return {base.kelvin + (s.kelvin - r.kelvin) * w};
    }
    static bool finite(game::temperature t) { return std::isfinite(t.kelvin); }
};

namespace game {

using value_types = anim::type_list<float, temperature>;

/// A "foreign" scene graph: flat arrays, parents by index, one named float property per node.
struct world {
    struct entity {
        std::string name;
        int parent = -1;
        std::vector<int> children;
        anim::transform local;
        temperature heat;
        float glow = 0.0f;
    };
    std::vector<entity> entities;
    std::uint64_t version = 0;

    int add(std::string name, int parent) {
        entities.push_back({std::move(name), parent, {}, {}, {}, 0.0f});
        const int id = static_cast<int>(entities.size()) - 1;
        if (parent >= 0) entities[static_cast<std::size_t>(parent)].children.push_back(id);
        ++version;
        return id;
    }
};

struct world_adapter {
    using node_handle = int;  // entity id + 1, so that a value-initialised handle (0) means "no node"
    struct skeleton_handle {
        int id = 0;
        friend bool operator==(skeleton_handle, skeleton_handle) = default;
    };
    struct attribute_handle {
        int entity = -1;
        bool heat = false;
    };
    using value_types = game::value_types;

    world* w;

    world::entity& at(node_handle n) const { return w->entities[static_cast<std::size_t>(n - 1)]; }

    std::string_view name(node_handle n) const { return at(n).name; }
    node_handle parent(node_handle n) const { return at(n).parent + 1; }
    std::size_t child_count(node_handle n) const { return at(n).children.size(); }
    node_handle child(node_handle n, std::size_t i) const { return at(n).children[i] + 1; }
    anim::transform local_transform(node_handle n) const { return at(n).local; }
    void set_local_transform(node_handle n, const anim::transform& t) { at(n).local = t; }
    skeleton_handle skeleton(node_handle) const { return {}; }  // no skinned meshes here
    std::size_t bone_count(skeleton_handle) const { return 0; }
    node_handle bone_node(skeleton_handle, std::size_t) const { return {}; }
    anim::transform bone_pose(skeleton_handle, std::size_t) const { return {}; }
    void set_bone_pose(skeleton_handle, std::size_t, const anim::transform&) {}

    anim::result<attribute_handle> resolve_attribute(node_handle n, const anim::attribute_path& path,
                                                     std::size_t type_index) {
        if (!path.component.empty()) return anim::status{anim::errc::unresolved_binding, "entities have no components"};
        if (path.attribute == "Heat" && type_index == value_types::index_of<temperature>)
            return attribute_handle{n, true};
        if (path.attribute == "Glow" && type_index == value_types::index_of<float>) return attribute_handle{n, false};
        return anim::status{anim::errc::unresolved_binding, "no attribute '" + std::string(path.attribute) + "'"};
    }
    void write_attribute(const attribute_handle& h, const value_types::variant& v) {
        if (h.heat)
            at(h.entity).heat = std::get<temperature>(v);
        else
            at(h.entity).glow = std::get<float>(v);
    }
    std::uint64_t structure_version() const { return w->version; }
};

static_assert(anim::scene_adapter<world_adapter>);

/// A replaced fading policy: weights snap to the target instead of ramping.
struct snap_fading {
    template <class Params>
    static void update_weight(Params& p, float) {
        p.weight = p.target_weight;
        p.target_weight_delay = 0.0f;
    }
    template <class Params>
    static void begin_auto_fade_out(Params& p, float overtime) {
        anim::linear_fading::begin_auto_fade_out(p, overtime);
    }
};
struct snap_policies : anim::default_policies {
    using fading = snap_fading;
};

}  // namespace game

TEST_CASE("a user adapter over a foreign scene graph, with a user value type") {
    game::world world;
    const int root = world.add("root", -1);
    const int torch = world.add("Torch", root);
    const int flame = world.add("Flame", torch);

    using animation = anim::basic_animation<game::value_types>;
    auto warm = std::make_shared<animation>("warm");
    REQUIRE(warm->set_length(2.0f));
    auto heat = warm->add_variant_track<game::temperature>("Torch/Flame/@/Heat");
    REQUIRE(heat);
    REQUIRE(heat->add_key(0.0f, game::temperature{300.0f}));
    REQUIRE(heat->add_key(2.0f, game::temperature{500.0f}));
    REQUIRE(warm->add_transform_track("Flame", anim::channel::position).add_key({0.0f, {0, 2, 0}}));

    anim::basic_animation_controller<game::world_adapter> controller(game::world_adapter{&world}, root + 1);
    REQUIRE(controller.add_animation(anim::basic_animation_parameters<animation>(warm).set_time(0.5f)) == 0);
    REQUIRE(controller.update(0.5f));  // t = 1: lerp(300, 500, 0.5) = 400
    CHECK(world.entities[static_cast<std::size_t>(flame)].heat == game::temperature{400.0f});
    CHECK(world.entities[static_cast<std::size_t>(flame)].local.position == glm::vec3(0, 2, 0));
    CHECK(world.entities[static_cast<std::size_t>(torch)].local.position == glm::vec3(0, 0, 0));
    CHECK(controller.binding_errors().empty());

    // An additive layer of the user type: 400 + (450 - 300) * 0.5 = 475.
    auto hotter = std::make_shared<animation>("hotter");
    REQUIRE(hotter->set_length(1.0f));
    auto h2 = hotter->add_variant_track<game::temperature>("Torch/Flame/@/Heat");
    REQUIRE(h2->add_key(0.0f, game::temperature{300.0f}));
    REQUIRE(h2->add_key(1.0f, game::temperature{450.0f}));
    REQUIRE(controller.add_animation(anim::basic_animation_parameters<animation>(hotter)
                                         .set_additive()
                                         .set_weight(0.5f)
                                         .set_time(1.0f)
                                         .set_speed(0.0f)) == 1);
    REQUIRE(controller.update_animation_speed(warm, 0.0f));
    REQUIRE(controller.update(0.1f));
    CHECK(world.entities[static_cast<std::size_t>(flame)].heat.kelvin == doctest::Approx(475.0f));
}

TEST_CASE("replacing the fading policy leaves scheduling and blending as they were") {
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    auto a = std::make_shared<anim::animation>("A");
    REQUIRE(a->set_length(1.0f));
    REQUIRE(a->add_transform_track("", anim::channel::position).add_key({0.0f, {2, 0, 0}}));
    anim::basic_embedded_controller<anim::default_value_types, game::snap_policies> controller(scene, actor);
    REQUIRE(controller.play_new(anim::animation_parameters(a).set_looped(), 1.0f) == 0);
    REQUIRE(controller.update(0.25f));
    const auto p = *controller.get_animation_parameters(0);
    CHECK(p.weight == 1.0f);       // snapped, not 0.25
    CHECK(p.get_time() == 0.25f);  // default scheduling
    CHECK(actor.position() == glm::vec3(2, 0, 0));
}
