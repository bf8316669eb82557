// SPDX-License-Identifier: MIT
#pragma once
// Scene adapter over an OpenSceneGraph node graph (needs libopenscenegraph; not part of
// <anim/anim.hpp>). osg::MatrixTransform and osg::PositionAttitudeTransform nodes carry the
// animated local transforms; every other node is walked but has the identity transform and
// ignores writes. Details in docs/scene_adapter.md ("OpenSceneGraph").
//
//   osg::ref_ptr<osg::Group> root = ...;
//   anim::basic_animation_controller<anim::osg_adapter> controller(*root, *actor);

#include <anim/core/math.hpp>
#include <anim/core/status.hpp>
#include <anim/core/type_list.hpp>
#include <anim/resource/animation.hpp>
#include <anim/resource/value_traits.hpp>
#include <anim/scene/adapters/matrix_transform.hpp>
#include <anim/scene/attribute_path.hpp>
#include <anim/scene/node_attribute.hpp>
#include <anim/scene/scene_adapter.hpp>

#include <osg/Group>
#include <osg/MatrixTransform>
#include <osg/Node>
#include <osg/PositionAttitudeTransform>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <variant>

namespace anim {

/// Core OSG has no skinned meshes: skeletons are always null.
struct osg_no_skeleton {};

/// A resolved variant target: one channel of a transform node's local transform.
struct osg_attribute_handle {
    enum class kind : std::uint8_t { none, position, rotation, scale };
    kind target = kind::none;
    osg::Node* node = nullptr;

    friend bool operator==(const osg_attribute_handle&, const osg_attribute_handle&) = default;
};

template <class ValueTypes = default_value_types>
class basic_osg_adapter {
public:
    using value_types = ValueTypes;
    using value_type = typename ValueTypes::variant;
    using node_handle = osg::Node*;
    using skeleton_handle = const osg_no_skeleton*;
    using attribute_handle = osg_attribute_handle;

    /// Walks the graph below `root` (which must outlive every copy; copies share state).
    explicit basic_osg_adapter(osg::Node& root) : state_(std::make_shared<state>()) {
        state_->root = &root;
        rebuild();
    }

    /// Call after adding, removing or renaming nodes below the root: bindings are re-resolved
    /// and the transform cache rebuilt.
    void notify_structure_changed() {
        ++state_->version;
        rebuild();
    }

    // --- hierarchy (a node with several parents reports its first) ----------------------

    std::string_view name(node_handle n) const noexcept { return n->getName(); }
    node_handle parent(node_handle n) const noexcept { return n->getNumParents() ? n->getParent(0) : nullptr; }
    std::size_t child_count(node_handle n) const noexcept {
        const osg::Group* g = n->asGroup();
        return g ? g->getNumChildren() : 0;
    }
    node_handle child(node_handle n, std::size_t i) const noexcept {
        return n->asGroup()->getChild(static_cast<unsigned>(i));
    }

    transform local_transform(node_handle n) const noexcept {
        if (const auto* pat = as_pat(n)) {
            const osg::Vec3d& p = pat->getPosition();
            const osg::Quat& q = pat->getAttitude();
            const osg::Vec3d& s = pat->getScale();
            return {glm::vec3(glm::dvec3(p.x(), p.y(), p.z())), glm::quat(glm::dquat(q.w(), q.x(), q.y(), q.z())),
                    glm::vec3(glm::dvec3(s.x(), s.y(), s.z()))};
        }
        if (const auto* mt = as_matrix(n)) {
            // The transform this adapter composed the current matrix from, if it still is.
            const auto it = state_->transforms.find(n);
            if (it != state_->transforms.end() && it->second.valid && it->second.matrix == mt->getMatrix())
                return it->second.value;
            return decompose_matrix(to_glm(mt->getMatrix()));
        }
        return {};
    }

    void set_local_transform(node_handle n, const transform& t) const noexcept {
        if (auto* pat = as_pat(n)) {
            const auto d = [](float v) { return static_cast<double>(v); };  // OSG stores doubles
            pat->setPosition(osg::Vec3d(d(t.position.x), d(t.position.y), d(t.position.z)));
            pat->setAttitude(osg::Quat(d(t.rotation.x), d(t.rotation.y), d(t.rotation.z), d(t.rotation.w)));
            pat->setScale(osg::Vec3d(d(t.scale.x), d(t.scale.y), d(t.scale.z)));
        } else if (auto* mt = as_matrix(n)) {
            mt->setMatrix(to_osg(compose_matrix(t)));
            const auto it = state_->transforms.find(n);
            if (it != state_->transforms.end()) it->second = {mt->getMatrix(), t, true};
        }
    }

    // --- skeletons: none ------------------------------------------------------------------

    skeleton_handle skeleton(node_handle) const noexcept { return nullptr; }
    std::size_t bone_count(skeleton_handle) const noexcept { return 0; }
    node_handle bone_node(skeleton_handle, std::size_t) const noexcept { return nullptr; }
    transform bone_pose(skeleton_handle, std::size_t) const noexcept { return {}; }
    void set_bone_pose(skeleton_handle, std::size_t, const transform&) const noexcept {}

    // --- variant attributes --------------------------------------------------------------

    /// Position (vec3), Rotation (quat), Scale (vec3) of a MatrixTransform or
    /// PositionAttitudeTransform node.
    result<attribute_handle> resolve_attribute(node_handle n, const attribute_path& path, std::size_t type_index) {
        using kind = attribute_handle::kind;
        if (!n) return status{errc::unresolved_binding, "no target node"};
        const std::string where = "node '" + n->getName() + "'";
        if (!path.component.empty())
            return status{errc::unresolved_binding, where + " has no component '" + std::string(path.component) +
                                                        "' (OSG nodes expose only Position, Rotation, Scale)"};
        const auto attribute = resolve_node_attribute(path, where, transform_attributes,
                                                      "OSG nodes expose only Position, Rotation, Scale");
        if (!attribute) return attribute.error();
        if (!as_pat(n) && !as_matrix(n))
            return status{errc::unresolved_binding,
                          where + " is a " + std::string(n->className()) +
                              ", not a MatrixTransform or PositionAttitudeTransform: it has no transform"};
        if (auto s = check_node_attribute_type<ValueTypes>(*attribute, where, type_index); !s) return s;
        const kind k = *attribute == node_attribute::rotation ? kind::rotation
                       : *attribute == node_attribute::scale  ? kind::scale
                                                              : kind::position;
        return attribute_handle{k, n};
    }

    void write_attribute(const attribute_handle& h, const value_type& value) const {
        using kind = attribute_handle::kind;
        if (h.target == kind::none) return;
        transform t = local_transform(h.node);
        if constexpr (ValueTypes::template contains<glm::vec3>) {
            if (const auto* v = std::get_if<glm::vec3>(&value)) {
                if (h.target == kind::position)
                    t.position = *v;
                else if (h.target == kind::scale)
                    t.scale = *v;
                else
                    return;
            }
        }
        if constexpr (ValueTypes::template contains<glm::quat>) {
            if (const auto* q = std::get_if<glm::quat>(&value)) {
                if (h.target != kind::rotation) return;
                t.rotation = *q;
            }
        }
        set_local_transform(h.node, t);
    }

    std::uint64_t structure_version() const noexcept { return state_->version; }

    /// osg::Matrixd is row-vector convention (v * M), i.e. the transpose of GLM's column form;
    /// stored row-major, so element (i, j) of OSG equals GLM's m[i][j].
    static glm::dmat4 to_glm(const osg::Matrixd& m) noexcept {
        glm::dmat4 g(1.0);
        for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j) g[i][j] = m(i, j);
        return g;
    }
    static osg::Matrixd to_osg(const glm::dmat4& g) noexcept {
        osg::Matrixd m;
        for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j) m(i, j) = g[i][j];
        return m;
    }

private:
    // Virtual casts of osg::Node: cheaper than dynamic_cast on the per-frame path.
    static osg::PositionAttitudeTransform* as_pat(osg::Node* n) noexcept {
        osg::Transform* t = n->asTransform();
        return t ? t->asPositionAttitudeTransform() : nullptr;
    }
    static osg::MatrixTransform* as_matrix(osg::Node* n) noexcept {
        osg::Transform* t = n->asTransform();
        return t ? t->asMatrixTransform() : nullptr;
    }

    struct cached_transform {
        osg::Matrixd matrix;
        transform value;
        bool valid = false;
    };
    struct state {
        osg::Node* root = nullptr;
        std::uint64_t version = 0;
        // One entry per MatrixTransform, created here so that per-frame writes never insert.
        std::unordered_map<const osg::Node*, cached_transform> transforms;
    };

    void rebuild() {
        state_->transforms.clear();
        visit(state_->root);
    }
    void visit(osg::Node* n) {
        if (as_matrix(n)) state_->transforms.emplace(n, cached_transform{});
        for (std::size_t i = 0, count = child_count(n); i < count; ++i) visit(child(n, i));
    }

    std::shared_ptr<state> state_;
};

using osg_adapter = basic_osg_adapter<>;

static_assert(scene_adapter<osg_adapter>, "the OSG adapter must satisfy anim::scene_adapter");

}  // namespace anim
