#pragma once
// The embedded default scene graph, for users who have none of their own (and for the
// library's tests and examples). A scene owns a tree of named nodes; each node has a local
// transform, named variables and components. Components are a type name plus named
// attributes; the animated model component adds a skeleton (bones are scene nodes) and morph
// weights. basic_embedded_adapter (embedded_adapter.hpp) connects it to the controller.
//
// Addresses are stable: nodes, components, variables and attributes are never moved once
// created, so the adapter resolves a track once to a pointer and writes through it every
// frame. Anything that can invalidate such a pointer or change what a path resolves to bumps
// scene::structure_version(), which tells the controller to re-resolve.
//
// World transforms are computed on demand from the parent chain rather than cached, so
// writing the local transforms of different nodes from different threads is race-free (bone
// pose evaluation of different skeletons runs concurrently).

#include <anim/core/config.hpp>
#include <anim/core/math.hpp>
#include <anim/core/type_list.hpp>
#include <anim/resource/animation.hpp>
#include <anim/resource/value_traits.hpp>
#include <anim/scene/reflected_member.hpp>

#include <algorithm>
#include <cassert>
#include <compare>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <iterator>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <type_traits>
#include <unordered_map>
#include <utility>
#include <variant>
#include <vector>

namespace anim {

template <class ValueTypes = default_value_types>
class basic_scene;
template <class ValueTypes = default_value_types>
class basic_scene_node;
template <class ValueTypes = default_value_types>
class basic_component;
template <class ValueTypes = default_value_types>
class basic_animated_model;
template <class ValueTypes = default_value_types>
class basic_embedded_adapter;

namespace detail {

template <class T>
T default_value() {
    // A zero quaternion is not a rotation; identity is the neutral default.
    if constexpr (std::is_same_v<T, glm::quat>) return identity_rotation();
    else return T{};
}

/// A value holding the default of the type at `index` (precondition: index < size).
template <class... Ts>
std::variant<Ts...> default_value_at(const type_list<Ts...>*, std::size_t index) {
    std::variant<Ts...> out;
    [&]<std::size_t... I>(std::index_sequence<I...>) {
        ((I == index ? (void)out.template emplace<I>(default_value<Ts>()) : (void)0), ...);
    }(std::index_sequence_for<Ts...>{});
    return out;
}

/// Values by name, shared by node variables and component attributes. Ordered and
/// node-based, so the adapter's pointers to values survive insertions.
template <class Value>
class named_values {
public:
    using map = std::map<std::string, Value, std::less<>>;

    /// Creates or overwrites; true when an existing entry changed its type, which the owner
    /// reports as a structure change (bindings were type-checked against the old type).
    bool set(std::string name, Value value) {
        if (auto it = values_.find(name); it != values_.end()) {
            const bool retyped = it->second.index() != value.index();
            it->second = std::move(value);
            return retyped;
        }
        values_.emplace(std::move(name), std::move(value));
        return false;
    }
    const Value* find(std::string_view name) const {
        const auto it = values_.find(name);
        return it == values_.end() ? nullptr : &it->second;
    }
    Value* find(std::string_view name) { return const_cast<Value*>(std::as_const(*this).find(name)); }
    template <class T>
    const T* find_as(std::string_view name) const {
        const Value* v = find(name);
        return v ? std::get_if<T>(v) : nullptr;
    }
    /// True when something was removed (a structure change: bindings may point at it).
    bool erase(std::string_view name) {
        const auto it = values_.find(name);
        if (it == values_.end()) return false;
        values_.erase(it);
        return true;
    }
    /// The entry, created as `make()` if missing.
    template <class Make>
    Value& ensure(std::string_view name, Make make) {
        if (Value* v = find(name)) return *v;
        return values_.emplace(std::string(name), make()).first->second;
    }
    const map& entries() const noexcept { return values_; }

private:
    map values_;
};

/// T * R * S as a matrix.
inline glm::mat4 to_matrix(const transform& t) noexcept {
    glm::mat4 m = glm::mat4_cast(t.rotation);
    m[0] *= t.scale.x;
    m[1] *= t.scale.y;
    m[2] *= t.scale.z;
    m[3] = glm::vec4(t.position, 1.0f);
    return m;
}

/// `child` expressed in the space `parent` lives in, component-wise. Exact when the parent's
/// scale is uniform (otherwise a rotated child would need shear, which a transform cannot hold).
inline transform compose(const transform& parent, const transform& child) noexcept {
    transform out;
    out.position = parent.position + parent.rotation * (parent.scale * child.position);
    out.rotation = parent.rotation * child.rotation;
    out.scale = parent.scale * child.scale;
    return out;
}

/// A random-access range of T& over an array of owning pointers, so callers see nodes and
/// components rather than how they are stored. Hand-written instead of std::views::transform
/// because some compiler/library pairs (clang 14 with libstdc++ 12) reject that in headers.
template <class T, class Holder>
class pointee_range {
public:
    class iterator {
    public:
        using iterator_concept = std::random_access_iterator_tag;
        using iterator_category = std::random_access_iterator_tag;
        using value_type = std::remove_const_t<T>;
        using difference_type = std::ptrdiff_t;
        using pointer = T*;
        using reference = T&;

        iterator() = default;
        explicit iterator(const Holder* at) noexcept : at_(at) {}

        reference operator*() const noexcept { return **at_; }
        pointer operator->() const noexcept { return at_->get(); }
        reference operator[](difference_type n) const noexcept { return *at_[n]; }
        iterator& operator++() noexcept { ++at_; return *this; }
        iterator operator++(int) noexcept { iterator old = *this; ++at_; return old; }
        iterator& operator--() noexcept { --at_; return *this; }
        iterator operator--(int) noexcept { iterator old = *this; --at_; return old; }
        iterator& operator+=(difference_type n) noexcept { at_ += n; return *this; }
        iterator& operator-=(difference_type n) noexcept { at_ -= n; return *this; }
        friend iterator operator+(iterator i, difference_type n) noexcept { return i += n; }
        friend iterator operator+(difference_type n, iterator i) noexcept { return i += n; }
        friend iterator operator-(iterator i, difference_type n) noexcept { return i -= n; }
        friend difference_type operator-(iterator a, iterator b) noexcept { return a.at_ - b.at_; }
        friend bool operator==(iterator, iterator) = default;
        friend auto operator<=>(iterator, iterator) = default;

    private:
        const Holder* at_ = nullptr;
    };

    pointee_range(const Holder* first, std::size_t count) noexcept : first_(first), count_(count) {}
    iterator begin() const noexcept { return iterator(first_); }
    iterator end() const noexcept { return iterator(first_ + count_); }
    std::size_t size() const noexcept { return count_; }
    bool empty() const noexcept { return count_ == 0; }
    T& operator[](std::size_t i) const noexcept { return *first_[i]; }
    T& front() const noexcept { return *first_[0]; }
    T& back() const noexcept { return *first_[count_ - 1]; }

private:
    const Holder* first_;
    std::size_t count_;
};

}  // namespace detail

/// A generic component: a type name ("CollisionShape", "Light", ...) plus named attributes of
/// the scene's value types. Attribute names may contain spaces.
template <class ValueTypes>
class basic_component {
public:
    using value_types = ValueTypes;
    using value_type = typename ValueTypes::variant;
    using node_type = basic_scene_node<ValueTypes>;
    using attribute_map = typename detail::named_values<value_type>::map;

    basic_component(const basic_component&) = delete;
    basic_component& operator=(const basic_component&) = delete;
    virtual ~basic_component() = default;

    const std::string& type_name() const noexcept { return type_name_; }
    /// The node that owns this component.
    node_type& node() noexcept { return *node_; }
    const node_type& node() const noexcept { return *node_; }

    /// Creates or overwrites. Changing an existing attribute's type bumps the structure version.
    void set_attribute(std::string name, value_type value) {
        if (attributes_.set(std::move(name), std::move(value))) node_->bump_structure();
    }
    const value_type* attribute(std::string_view name) const { return attributes_.find(name); }
    /// The attribute if it holds a T, else null.
    template <class T>
    const T* attribute_as(std::string_view name) const {
        return attributes_.template find_as<T>(name);
    }
    /// Bumps the structure version: bindings may point at the removed value.
    bool remove_attribute(std::string_view name) {
        if (!attributes_.erase(name)) return false;
        node_->bump_structure();
        return true;
    }
    const attribute_map& attributes() const noexcept { return attributes_.entries(); }

    /// True for components that hold a reflected struct (basic_reflected_component).
    virtual bool reflected() const noexcept { return false; }
    /// The struct member `name` for a track of type `type_index`; only reflected components
    /// have members.
    virtual result<reflected_member<ValueTypes>> reflect(std::string_view name, std::size_t /*type_index*/,
                                                         std::string_view what) {
        return status{errc::unresolved_binding, std::string(what) + " has no member '" + std::string(name) + "'"};
    }

protected:
    basic_component(node_type& node, std::string type_name) : node_(&node), type_name_(std::move(type_name)) {}

private:
    friend class basic_scene_node<ValueTypes>;
    friend class basic_embedded_adapter<ValueTypes>;

    value_type* find_attribute_mutable(std::string_view name) { return attributes_.find(name); }

    node_type* node_;
    std::string type_name_;
    detail::named_values<value_type> attributes_;
};

/// A component that holds a user struct reflected with Boost.Hana (BOOST_HANA_DEFINE_STRUCT or
/// BOOST_HANA_ADAPT_STRUCT): tracks animate its members by name, `Node/@Light/Color`, with the
/// member's type checked against the track's at bind time (docs/scene_adapter.md).
template <class ValueTypes, reflected_struct S>
class basic_reflected_component : public basic_component<ValueTypes> {
    using base = basic_component<ValueTypes>;

public:
    using struct_type = S;

    S& data() noexcept { return data_; }
    const S& data() const noexcept { return data_; }

    bool reflected() const noexcept override { return true; }
    result<reflected_member<ValueTypes>> reflect(std::string_view name, std::size_t type_index,
                                                 std::string_view what) override {
        return reflect_member<ValueTypes>(data_, name, type_index, what);
    }

private:
    friend class basic_scene_node<ValueTypes>;
    basic_reflected_component(basic_scene_node<ValueTypes>& node, std::string type_name, S data)
        : base(node, std::move(type_name)), data_(std::move(data)) {}

    S data_;
};

/// The "AnimatedModel" component: a skeleton whose bones are scene nodes (usually
/// descendants of the model's node) plus morph weights. A bone's pose is its node's local
/// transform, so evaluating bone tracks writes the bone nodes.
template <class ValueTypes>
class basic_animated_model : public basic_component<ValueTypes> {
    using base = basic_component<ValueTypes>;

public:
    using node_type = basic_scene_node<ValueTypes>;
    static constexpr std::string_view component_type_name = "AnimatedModel";

    /// Appends a bone and returns its index. Precondition: `bone` belongs to the same scene.
    std::size_t add_bone(node_type& bone) {
        assert(&bone.scene() == &this->node().scene() && "bones must be nodes of the model's scene");
        bones_.push_back(&bone);
        this->node().bump_structure();
        return bones_.size() - 1;
    }
    /// Replaces the whole bone list. Precondition: no null entries, all of the same scene.
    void set_bones(std::vector<node_type*> bones) {
        assert(std::none_of(bones.begin(), bones.end(), [](const node_type* b) { return b == nullptr; }));
        bones_ = std::move(bones);
        this->node().bump_structure();
    }
    std::size_t bone_count() const noexcept { return bones_.size(); }
    /// Precondition: i < bone_count().
    node_type& bone_node(std::size_t i) noexcept { return *bones_[i]; }
    const node_type& bone_node(std::size_t i) const noexcept { return *bones_[i]; }
    /// Index of the first bone whose node has this name, or npos.
    std::size_t find_bone(std::string_view name) const noexcept {
        for (std::size_t i = 0; i < bones_.size(); ++i)
            if (bones_[i]->name() == name) return i;
        return npos;
    }

    /// Resizing through this reference does not bump the structure version; prefer
    /// set_morph_count. Writes through the adapter are bounds-checked either way.
    std::vector<float>& morph_weights() noexcept { return morph_weights_; }
    const std::vector<float>& morph_weights() const noexcept { return morph_weights_; }
    std::size_t morph_count() const noexcept { return morph_weights_.size(); }
    /// New weights start at 0. A change of count bumps the structure version (morph
    /// bindings were range-checked against the old count).
    void set_morph_count(std::size_t n) {
        if (n == morph_weights_.size()) return;
        morph_weights_.resize(n, 0.0f);
        this->node().bump_structure();
    }

private:
    friend class basic_scene_node<ValueTypes>;
    friend class basic_embedded_adapter<ValueTypes>;

    explicit basic_animated_model(node_type& node) : base(node, std::string(component_type_name)) {}

    /// Drops bones that are about to be destroyed; `dying` is sorted.
    bool forget_bones(const std::vector<const node_type*>& dying) {
        const auto before = bones_.size();
        std::erase_if(bones_, [&](const node_type* b) { return std::binary_search(dying.begin(), dying.end(), b); });
        return bones_.size() != before;
    }

    std::vector<node_type*> bones_;
    std::vector<float> morph_weights_;
};

/// A named node. Created only through basic_scene::root() and create_child(); its address
/// stays valid until it (or an ancestor) is removed.
template <class ValueTypes>
class basic_scene_node {
public:
    using value_types = ValueTypes;
    using value_type = typename ValueTypes::variant;
    using scene_type = basic_scene<ValueTypes>;
    using component_type = basic_component<ValueTypes>;
    using animated_model_type = basic_animated_model<ValueTypes>;
    using variable_map = typename detail::named_values<value_type>::map;

    basic_scene_node(const basic_scene_node&) = delete;
    basic_scene_node& operator=(const basic_scene_node&) = delete;

    scene_type& scene() const noexcept { return *scene_; }

    // --- name and hierarchy --------------------------------------------------------------

    const std::string& name() const noexcept { return name_; }
    /// A real rename bumps the structure version (bindings are by name); the same name does not.
    void set_name(std::string name) {
        if (name == name_) return;
        name_ = std::move(name);
        bump_structure();
    }

    basic_scene_node* parent() noexcept { return parent_; }
    const basic_scene_node* parent() const noexcept { return parent_; }

    using child_range = detail::pointee_range<basic_scene_node, std::unique_ptr<basic_scene_node>>;
    using const_child_range = detail::pointee_range<const basic_scene_node, std::unique_ptr<basic_scene_node>>;

    /// Children in creation order, as a random-access range of node references.
    child_range children() noexcept { return {children_.data(), children_.size()}; }
    const_child_range children() const noexcept { return {children_.data(), children_.size()}; }
    std::size_t child_count() const noexcept { return children_.size(); }
    /// Precondition: i < child_count().
    basic_scene_node& child(std::size_t i) noexcept { return *children_[i]; }
    const basic_scene_node& child(std::size_t i) const noexcept { return *children_[i]; }

    /// Appends a child. Names need not be unique (find_child returns the first).
    basic_scene_node& create_child(std::string name) {
        children_.push_back(std::unique_ptr<basic_scene_node>(new basic_scene_node(*scene_, this, std::move(name))));
        scene_->register_node(*children_.back());
        bump_structure();
        return *children_.back();
    }

    /// Destroys a direct child and its subtree; bones of animated models elsewhere in the
    /// scene that lived in that subtree are dropped from their bone lists. Returns false
    /// (and does nothing) if `child` is not a direct child.
    bool remove_child(basic_scene_node& child) {
        const auto it = std::find_if(children_.begin(), children_.end(),
                                     [&](const std::unique_ptr<basic_scene_node>& c) { return c.get() == &child; });
        if (it == children_.end()) return false;
        std::vector<const basic_scene_node*> dying;
        child.collect_subtree(dying);
        std::sort(dying.begin(), dying.end());
        std::unique_ptr<basic_scene_node> doomed = std::move(*it);
        children_.erase(it);
        for (const basic_scene_node* n : dying) scene_->live_nodes_.erase(n);
        scene_->root().forget_bones(dying);
        bump_structure();
        return true;
    }

    /// First direct child with this name, or null.
    const basic_scene_node* find_child(std::string_view name) const noexcept {
        for (const auto& c : children_)
            if (c->name_ == name) return c.get();
        return nullptr;
    }
    basic_scene_node* find_child(std::string_view name) noexcept {
        return const_cast<basic_scene_node*>(std::as_const(*this).find_child(name));
    }
    /// First descendant with this name, depth-first, pre-order, children in order (the
    /// search order the controller uses for transform tracks). Excludes this node.
    const basic_scene_node* find_descendant(std::string_view name) const noexcept {
        for (const auto& c : children_) {
            if (c->name_ == name) return c.get();
            if (const auto* found = std::as_const(*c).find_descendant(name)) return found;
        }
        return nullptr;
    }
    basic_scene_node* find_descendant(std::string_view name) noexcept {
        return const_cast<basic_scene_node*>(std::as_const(*this).find_descendant(name));
    }
    /// Whether this node is `other` or lies below it.
    bool is_in_subtree_of(const basic_scene_node& other) const noexcept {
        for (const basic_scene_node* n = this; n; n = n->parent_)
            if (n == &other) return true;
        return false;
    }

    // --- transform -----------------------------------------------------------------------

    const glm::vec3& position() const noexcept { return local_.position; }
    void set_position(const glm::vec3& p) noexcept { local_.position = p; }
    const glm::quat& rotation() const noexcept { return local_.rotation; }
    void set_rotation(const glm::quat& q) noexcept { local_.rotation = q; }
    const glm::vec3& scale() const noexcept { return local_.scale; }
    void set_scale(const glm::vec3& s) noexcept { local_.scale = s; }
    const transform& local_transform() const noexcept { return local_; }
    void set_local_transform(const transform& t) noexcept { local_ = t; }

    /// T * R * S of this node.
    glm::mat4 local_matrix() const noexcept { return detail::to_matrix(local_); }
    /// Product of the local matrices from the root down to this node.
    glm::mat4 world_matrix() const noexcept {
        glm::mat4 m = local_matrix();
        for (const basic_scene_node* p = parent_; p; p = p->parent_) m = p->local_matrix() * m;
        return m;
    }
    /// World position, rotation and scale composed component-wise; equals world_matrix()
    /// whenever no ancestor combines a non-uniform scale with a rotated child (shear).
    transform world_transform() const noexcept {
        transform t = local_;
        for (const basic_scene_node* p = parent_; p; p = p->parent_) t = detail::compose(p->local_, t);
        return t;
    }

    // --- variables -------------------------------------------------------------------------

    /// Creates or overwrites. Changing an existing variable's type bumps the structure version.
    void set_variable(std::string name, value_type value) {
        if (variables_.set(std::move(name), std::move(value))) bump_structure();
    }
    const value_type* variable(std::string_view name) const { return variables_.find(name); }
    template <class T>
    const T* variable_as(std::string_view name) const {
        return variables_.template find_as<T>(name);
    }
    bool remove_variable(std::string_view name) {
        if (!variables_.erase(name)) return false;
        bump_structure();
        return true;
    }
    const variable_map& variables() const noexcept { return variables_.entries(); }

    // --- components ------------------------------------------------------------------------

    component_type& add_component(std::string type_name) {
        components_.push_back(std::unique_ptr<component_type>(new component_type(*this, std::move(type_name))));
        bump_structure();
        return *components_.back();
    }
    /// A component holding `data`, a struct reflected with Boost.Hana; its members are
    /// animatable by name (`@TypeName/Member`).
    template <reflected_struct S>
    basic_reflected_component<ValueTypes, S>& add_reflected_component(std::string type_name, S data = {}) {
        auto c = std::unique_ptr<basic_reflected_component<ValueTypes, S>>(
            new basic_reflected_component<ValueTypes, S>(*this, std::move(type_name), std::move(data)));
        auto& ref = *c;
        components_.push_back(std::move(c));
        bump_structure();
        return ref;
    }
    /// A node has at most one animated model; a second call returns the existing one.
    animated_model_type& add_animated_model() {
        if (animated_model_) return *animated_model_;
        auto model = std::unique_ptr<animated_model_type>(new animated_model_type(*this));
        animated_model_ = model.get();
        components_.push_back(std::move(model));
        bump_structure();
        return *animated_model_;
    }
    /// Destroys a component of this node. Returns false if it is not one.
    bool remove_component(component_type& c) {
        const auto it = std::find_if(components_.begin(), components_.end(),
                                     [&](const std::unique_ptr<component_type>& p) { return p.get() == &c; });
        if (it == components_.end()) return false;
        if (it->get() == animated_model_) animated_model_ = nullptr;
        components_.erase(it);
        bump_structure();
        return true;
    }
    /// The index-th (0-based) component of that type name, in creation order, or null.
    const component_type* find_component(std::string_view type_name, std::size_t index = 0) const noexcept {
        for (const auto& c : components_)
            if (c->type_name() == type_name && index-- == 0) return c.get();
        return nullptr;
    }
    component_type* find_component(std::string_view type_name, std::size_t index = 0) noexcept {
        return const_cast<component_type*>(std::as_const(*this).find_component(type_name, index));
    }
    /// How many components of that type name the node has.
    std::size_t component_count(std::string_view type_name) const noexcept {
        return static_cast<std::size_t>(std::count_if(components_.begin(), components_.end(),
                                                      [&](const auto& c) { return c->type_name() == type_name; }));
    }
    std::size_t component_count() const noexcept { return components_.size(); }
    using component_range = detail::pointee_range<component_type, std::unique_ptr<component_type>>;
    using const_component_range = detail::pointee_range<const component_type, std::unique_ptr<component_type>>;

    /// Components in creation order, as a random-access range of component references.
    component_range components() noexcept { return {components_.data(), components_.size()}; }
    const_component_range components() const noexcept { return {components_.data(), components_.size()}; }
    animated_model_type* animated_model_component() noexcept { return animated_model_; }
    const animated_model_type* animated_model_component() const noexcept { return animated_model_; }

private:
    friend class basic_scene<ValueTypes>;
    friend class basic_component<ValueTypes>;
    friend class basic_animated_model<ValueTypes>;
    friend class basic_embedded_adapter<ValueTypes>;

    basic_scene_node(scene_type& scene, basic_scene_node* parent, std::string name)
        : scene_(&scene), parent_(parent), name_(std::move(name)) {}

    void bump_structure() noexcept { ++scene_->structure_version_; }

    void collect_subtree(std::vector<const basic_scene_node*>& out) const {
        out.push_back(this);
        for (const auto& c : children_) c->collect_subtree(out);
    }
    void forget_bones(const std::vector<const basic_scene_node*>& dying) {
        if (animated_model_) animated_model_->forget_bones(dying);
        for (const auto& c : children_) c->forget_bones(dying);
    }

    value_type* find_variable_mutable(std::string_view name) { return variables_.find(name); }
    /// The variable, created with the default of type `type_index` if missing.
    value_type& ensure_variable(std::string_view name, std::size_t type_index) {
        return variables_.ensure(name, [&] { return detail::default_value_at(static_cast<const ValueTypes*>(nullptr), type_index); });
    }

    scene_type* scene_;
    basic_scene_node* parent_;
    std::string name_;
    transform local_;
    std::vector<std::unique_ptr<basic_scene_node>> children_;
    detail::named_values<value_type> variables_;
    std::vector<std::unique_ptr<component_type>> components_;
    animated_model_type* animated_model_ = nullptr;  // also owned by components_
};

/// Owns the node tree. Neither copyable nor movable: nodes point back to their scene.
template <class ValueTypes>
class basic_scene {
    static_assert(value_type_list<ValueTypes>, "ValueTypes must be an anim::type_list<...> without duplicates");

public:
    using value_types = ValueTypes;
    using value_type = typename ValueTypes::variant;
    using node_type = basic_scene_node<ValueTypes>;
    using component_type = basic_component<ValueTypes>;
    using animated_model_type = basic_animated_model<ValueTypes>;

    explicit basic_scene(std::string root_name = {}) : root_(new node_type(*this, nullptr, std::move(root_name))) {
        register_node(*root_);
    }
    basic_scene(const basic_scene&) = delete;
    basic_scene& operator=(const basic_scene&) = delete;

    node_type& root() noexcept { return *root_; }
    const node_type& root() const noexcept { return *root_; }

    /// Incremented on every add/remove/rename of a node, add/remove of a component, change
    /// of a skeleton's bone list or morph count, removal of a variable or attribute and type
    /// change of one. Never by transform, variable or attribute value writes.
    std::uint64_t structure_version() const noexcept { return structure_version_; }

    /// A non-zero identifier of node `n` while it is a live node of this scene, never reused
    /// within the scene; 0 for a removed node, a node of another scene or null. `n` is only
    /// compared, never dereferenced, so a dangling pointer is fine to ask about.
    std::uint64_t node_id(const node_type* n) const {
        const auto it = live_nodes_.find(n);
        return it == live_nodes_.end() ? 0 : it->second;
    }

private:
    friend class basic_scene_node<ValueTypes>;

    void register_node(const node_type& n) { live_nodes_.emplace(&n, ++last_node_id_); }

    std::uint64_t structure_version_ = 0;
    std::uint64_t last_node_id_ = 0;
    std::unordered_map<const node_type*, std::uint64_t> live_nodes_;
    // Declared last so that the tree dies while the scene's members still exist.
    std::unique_ptr<node_type> root_;
};

using scene = basic_scene<>;
using scene_node = basic_scene_node<>;
using component = basic_component<>;
using animated_model = basic_animated_model<>;
template <reflected_struct S>
using reflected_component = basic_reflected_component<default_value_types, S>;

}  // namespace anim
