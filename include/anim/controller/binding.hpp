#pragma once
// Track bindings: which scene target each track of each playing instance writes, resolved
// once (names, paths and searches happen here, never per frame) and the per-frame blending
// of all instances into those targets (docs/controller.md, "Applying to the scene").

#include <anim/core/math.hpp>
#include <anim/core/status.hpp>
#include <anim/parameters/blend_mode.hpp>
#include <anim/resource/transform_track.hpp>
#include <anim/resource/value_traits.hpp>
#include <anim/scene/attribute_path.hpp>
#include <anim/scene/scene_adapter.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace anim {

/// One playing instance: its parameters plus the cached bindings and key hints of its tracks
/// (parallel to the animation's track lists).
template <class Parameters>
struct controller_instance {
    using value_type = typename Parameters::animation_type::value_type;

    explicit controller_instance(Parameters p) : params(std::move(p)) {}

    Parameters params;
    bool remove = false;
    bool bound = false;  ///< false until resolved, and again after a start bone or blend mode change
    std::vector<transform_hint> transform_hints;
    std::vector<frame_hint> variant_hints;
    std::vector<std::uint32_t> transform_targets;  ///< node target, bone_flag | bone target, or no_target
    std::vector<std::uint32_t> variant_targets;
};

template <class Adapter>
class binding_table {
public:
    using node_handle = typename Adapter::node_handle;
    using skeleton_handle = typename Adapter::skeleton_handle;
    using attribute_handle = typename Adapter::attribute_handle;
    using value_type = typename Adapter::value_types::variant;

    static constexpr std::uint32_t no_target = 0xFFFFFFFFu;
    static constexpr std::uint32_t bone_flag = 0x80000000u;

    const std::vector<status>& errors() const noexcept { return errors_; }

    /// Brings the bindings up to date: everything is re-resolved when the scene's structure
    /// changed; otherwise only instances that are new, changed their start bone or blend
    /// mode, or whose animation's track lists no longer match the cached ones.
    template <class Instances>
    void refresh(Adapter& a, node_handle root, Instances& instances) {
        if (!initialised_ || a.structure_version() != version_) {
            nodes_.clear();
            bones_.clear();
            variants_.clear();
            initialised_ = false;
            for (auto& inst : instances) bind(a, root, inst);
            return;
        }
        for (auto& inst : instances) {
            const auto& clip = *inst.params.animation();
            if (!inst.bound || inst.transform_targets.size() != clip.transform_tracks().size() ||
                inst.variant_targets.size() != clip.variant_tracks().size())
                bind(a, root, inst);
        }
    }

    /// Resolves every track of one instance. Unresolvable tracks are reported once.
    template <class Instance>
    void bind(Adapter& a, node_handle root, Instance& inst) {
        if (!initialised_) {
            skeleton_ = a.skeleton(root);
            version_ = a.structure_version();
            initialised_ = true;
        }
        const auto& params = inst.params;
        const auto& clip = *params.animation();
        const std::size_t transform_count = clip.transform_tracks().size();
        const std::size_t variant_count = clip.variant_tracks().size();
        inst.transform_hints.assign(transform_count, transform_hint{});
        inst.variant_hints.assign(variant_count, frame_hint{});
        inst.transform_targets.assign(transform_count, no_target);
        inst.variant_targets.assign(variant_count, no_target);
        inst.bound = true;

        // Start bone: a bone of the skeleton, else a node below the controller's node.
        node_handle search_root = root;
        bool start_ok = true;
        if (!params.start_bone.empty()) {
            search_root = find_start(a, root, params.start_bone);
            if (search_root == node_handle{}) {
                start_ok = false;
                report("start bone '" + params.start_bone + "'",
                       {errc::unresolved_binding, "animation '" + clip.name() + "': start bone '" +
                                                      params.start_bone + "' not found; its transform tracks are skipped"});
            }
        }

        std::size_t j = 0;
        for (const auto& track : clip.transform_tracks()) {
            if (start_ok) inst.transform_targets[j] = bind_transform(a, root, search_root, params.start_bone, track.name());
            ++j;
        }
        j = 0;
        for (const auto& track : clip.variant_tracks()) {
            inst.variant_targets[j] = bind_variant(a, root, track.name(), track.type_index());
            ++j;
        }
    }

    /// Blends every instance's plain-node and variant tracks, in the application order
    /// `order` (positions in `instances`), and writes the results.
    template <class Policies, class Instances, class Order>
    void apply_nodes(Adapter& a, Instances& instances, const Order& order) {
        for (auto& t : nodes_) t.written = channel::none;
        for (auto& t : variants_) t.written = false;
        using blending = typename Policies::blending;
        for (const std::size_t i : order) {
            auto& inst = instances[i];
            const float w = std::clamp(inst.params.weight, 0.0f, 1.0f);
            if (!(w > 0.0f) || !is_bound(inst)) continue;
            const auto& clip = *inst.params.animation();
            std::size_t j = 0;
            for (const auto& track : clip.transform_tracks()) {
                const std::uint32_t target = inst.transform_targets[j];
                if (target != no_target && !(target & bone_flag)) {
                    auto& t = nodes_[target];
                    blend_transform<blending>(t.value, t.written, track, inst.transform_hints[j], inst.params, w);
                }
                ++j;
            }
            j = 0;
            for (const auto& track : clip.variant_tracks()) {
                const std::uint32_t target = inst.variant_targets[j];
                if (target != no_target)
                    blend_variant<blending>(variants_[target], track, inst.variant_hints[j], inst.params, w);
                ++j;
            }
        }
        for (auto& t : nodes_) {
            if (t.written == channel::none) continue;
            if (!sanitise(t.value, t.written) && !t.reported)
                report_non_finite(t.reported, "node '" + std::string(a.name(t.node)) + "'");
            if (t.written != channel::none) a.set_local_transform(t.node, merge(a.local_transform(t.node), t.value, t.written));
        }
        for (auto& t : variants_) {
            if (!t.written) continue;
            if (sanitise(t.value)) a.write_attribute(t.handle, t.value);
            else if (!t.reported) report_non_finite(t.reported, "variant track '" + t.key + "'");
        }
    }

    /// Blends every instance's bone tracks into the skeleton pose.
    template <class Policies, class Instances, class Order>
    void apply_bones(Adapter& a, Instances& instances, const Order& order) {
        // Deferred evaluation may run after the scene changed or before new instances were
        // bound; stale bone indices must not reach the adapter, so wait for the next refresh.
        if (bones_.empty() || !initialised_ || a.structure_version() != version_) return;
        for (auto& t : bones_) t.written = channel::none;
        using blending = typename Policies::blending;
        for (const std::size_t i : order) {
            auto& inst = instances[i];
            const float w = std::clamp(inst.params.weight, 0.0f, 1.0f);
            if (!(w > 0.0f) || !is_bound(inst)) continue;
            std::size_t j = 0;
            for (const auto& track : inst.params.animation()->transform_tracks()) {
                const std::uint32_t target = inst.transform_targets[j];
                if (target != no_target && (target & bone_flag)) {
                    auto& t = bones_[target & ~bone_flag];
                    blend_transform<blending>(t.value, t.written, track, inst.transform_hints[j], inst.params, w);
                }
                ++j;
            }
        }
        for (auto& t : bones_) {
            if (t.written == channel::none) continue;
            if (!sanitise(t.value, t.written) && !t.reported)
                report_non_finite(t.reported, "bone " + std::to_string(t.bone));
            if (t.written != channel::none)
                a.set_bone_pose(skeleton_, t.bone, merge(a.bone_pose(skeleton_, t.bone), t.value, t.written));
        }
    }

private:
    /// Whether the instance's cached targets match its animation's track lists. An instance
    /// added by a callback during apply, or whose animation gained tracks, is not yet bound:
    /// it is skipped until the next refresh binds it.
    template <class Instance>
    static bool is_bound(const Instance& inst) noexcept {
        const auto& clip = *inst.params.animation();
        return inst.bound && inst.transform_targets.size() == clip.transform_tracks().size() &&
               inst.variant_targets.size() == clip.variant_tracks().size() &&
               inst.transform_hints.size() == inst.transform_targets.size() &&
               inst.variant_hints.size() == inst.variant_targets.size();
    }

    struct node_target {
        node_handle node;
        transform value;
        channel written = channel::none;
        bool reported = false;  ///< a non-finite result was reported already
    };
    struct bone_target {
        std::size_t bone;
        transform value;
        channel written = channel::none;
        bool reported = false;
    };
    struct variant_target {
        std::string key;
        std::size_t type_index;
        attribute_handle handle;
        value_type value;
        value_type scratch;
        bool written = false;
        bool reported = false;
    };

    // --- the final guard: only finite values and unit quaternions reach the scene ------------
    // Huge but finite keys and weights can still overflow while blending (lerp of 3e38 toward
    // -3e38); such a result is not written, and reported once per target
    // (docs/controller.md, "Applying to the scene").

    /// Scales q to unit length; false if it has none (zero or not finite).
    static bool normalise(glm::quat& q) noexcept {
        if (!is_finite(q)) return false;
        const float big = std::max(std::max(std::abs(q.w), std::abs(q.x)), std::max(std::abs(q.y), std::abs(q.z)));
        if (!(big > 0.0f)) return false;
        q = q / big;  // so that the squared length cannot overflow or underflow
        q = q / std::sqrt(glm::dot(q, q));
        return is_finite(q);
    }

    /// Drops the written channels whose value is not finite; false if any was dropped.
    static bool sanitise(transform& value, channel& written) noexcept {
        bool ok = true;
        const auto drop = [&](channel c) {
            written = static_cast<channel>(static_cast<std::uint8_t>(written) & ~static_cast<std::uint8_t>(c));
            ok = false;
        };
        if (has_channel(written, channel::position) && !is_finite(value.position)) drop(channel::position);
        if (has_channel(written, channel::rotation) && !normalise(value.rotation)) drop(channel::rotation);
        if (has_channel(written, channel::scale) && !is_finite(value.scale)) drop(channel::scale);
        return ok;
    }

    /// Whether a blended variant value may be written; quaternions are renormalised.
    static bool sanitise(value_type& value) noexcept {
        return std::visit(
            []<class T>(T& v) {
                if constexpr (std::is_same_v<T, glm::quat>) return normalise(v);
                else return value_traits<T>::finite(v);
            },
            value);
    }

    void report_non_finite(bool& reported, std::string what) {
        reported = true;
        errors_.push_back({errc::non_finite, what + ": the blended value is not finite; it is not written "
                                                     "(reported once)"});
    }

    static transform merge(transform current, const transform& value, channel written) {
        if (has_channel(written, channel::position)) current.position = value.position;
        if (has_channel(written, channel::rotation)) current.rotation = value.rotation;
        if (has_channel(written, channel::scale)) current.scale = value.scale;
        return current;
    }

    template <class Blending, class Params>
    static void blend_transform(transform& acc, channel& written, const transform_track& track, transform_hint& hint,
                                const Params& p, float w) {
        if (track.empty()) return;  // contributes nothing, not even as a first writer
        const channel mask = track.keyed_channels();  // an unkeyed channel must not blend
        transform sample = acc;
        track.sample(p.get_time(), p.animation()->length(), p.looped, hint, sample, mask);
        const float weights[3] = {w * track.weight(channel::position), w * track.weight(channel::rotation),
                                  w * track.weight(channel::scale)};
        // Only channels this track has and whose weight is positive take part.
        const auto active = [&](channel c, int slot) { return has_channel(mask, c) && weights[slot] > 0.0f; };
        if (p.blend_mode == blend_mode::additive) {
            // Additive needs something written before; the reference is the first key.
            const transform reference = track.reference();
            if (active(channel::position, 0) && has_channel(written, channel::position))
                Blending::add(acc.position, sample.position, reference.position, weights[0]);
            if (active(channel::rotation, 1) && has_channel(written, channel::rotation))
                Blending::add(acc.rotation, sample.rotation, reference.rotation, weights[1]);
            if (active(channel::scale, 2) && has_channel(written, channel::scale))
                Blending::add(acc.scale, sample.scale, reference.scale, weights[2]);
            return;
        }
        const auto lerp = [&](channel c, auto& value, const auto& sampled, float cw) {
            if (!has_channel(written, c)) {
                value = sampled;  // the first writer sets the value at full weight
                written = written | c;
            } else {
                Blending::lerp(value, sampled, cw, false);
            }
        };
        if (active(channel::position, 0)) lerp(channel::position, acc.position, sample.position, weights[0]);
        if (active(channel::rotation, 1)) lerp(channel::rotation, acc.rotation, sample.rotation, weights[1]);
        if (active(channel::scale, 2)) lerp(channel::scale, acc.scale, sample.scale, weights[2]);
    }

    template <class Blending, class Track, class Params>
    static void blend_variant(variant_target& t, const Track& track, frame_hint& hint, const Params& p, float w) {
        const float cw = w * track.weight();
        if (!(cw > 0.0f) || track.empty()) return;
        track.sample(p.get_time(), p.animation()->length(), p.looped, hint, t.scratch);
        const bool additive = p.blend_mode == blend_mode::additive;
        const bool step = track.effective_mode() == interpolation::step;
        std::visit(
            [&]<class T>(const T& sampled) {
                T* value = std::get_if<T>(&t.value);
                if (additive) {
                    // The reference is the track's first key, read now rather than cached at
                    // bind time: keys added later (even to a track that was empty) count.
                    if (t.written && value) {
                        if constexpr (std::is_same_v<T, bool>) {
                            (void)track;  // bool has no difference to add
                        } else {
                            Blending::add(*value, sampled, track.template values<T>()[0], cw);
                        }
                    }
                } else if (!t.written || !value) {
                    if (value) *value = sampled;
                    else t.value.template emplace<T>(sampled);
                    t.written = true;
                } else {
                    Blending::lerp(*value, sampled, cw, step);
                }
            },
            t.scratch);
    }

    // --- resolution (bind time only) ---------------------------------------------------------

    static node_handle find_descendant(const Adapter& a, node_handle parent, std::string_view name) {
        const std::size_t count = a.child_count(parent);
        for (std::size_t i = 0; i < count; ++i) {
            const node_handle child = a.child(parent, i);
            if (std::string_view(a.name(child)) == name) return child;
            if (const node_handle found = find_descendant(a, child, name); found != node_handle{}) return found;
        }
        return {};
    }

    static node_handle find_child(const Adapter& a, node_handle parent, std::string_view name) {
        const std::size_t count = a.child_count(parent);
        for (std::size_t i = 0; i < count; ++i)
            if (const node_handle child = a.child(parent, i); std::string_view(a.name(child)) == name) return child;
        return {};
    }

    static bool is_within(const Adapter& a, node_handle n, node_handle ancestor) {
        for (; n != node_handle{}; n = a.parent(n))
            if (n == ancestor) return true;
        return false;
    }

    std::size_t find_bone(const Adapter& a, std::string_view name) const {
        if (skeleton_ == skeleton_handle{}) return npos;
        const std::size_t count = a.bone_count(skeleton_);
        for (std::size_t i = 0; i < count; ++i)
            if (std::string_view(a.name(a.bone_node(skeleton_, i))) == name) return i;
        return npos;
    }

    std::size_t bone_of_node(const Adapter& a, node_handle n) const {
        if (skeleton_ == skeleton_handle{}) return npos;
        const std::size_t count = a.bone_count(skeleton_);
        for (std::size_t i = 0; i < count; ++i)
            if (a.bone_node(skeleton_, i) == n) return i;
        return npos;
    }

    node_handle find_start(const Adapter& a, node_handle root, std::string_view name) const {
        if (const std::size_t bone = find_bone(a, name); bone != npos) return a.bone_node(skeleton_, bone);
        if (std::string_view(a.name(root)) == name) return root;
        return find_descendant(a, root, name);
    }

    std::uint32_t node_target_for(const Adapter& a, node_handle n) {
        if (const std::size_t bone = bone_of_node(a, n); bone != npos) return bone_target_for(bone);
        for (std::size_t i = 0; i < nodes_.size(); ++i)
            if (nodes_[i].node == n) return static_cast<std::uint32_t>(i);
        nodes_.push_back({n, a.local_transform(n), channel::none});
        return static_cast<std::uint32_t>(nodes_.size() - 1);
    }

    std::uint32_t bone_target_for(std::size_t bone) {
        for (std::size_t i = 0; i < bones_.size(); ++i)
            if (bones_[i].bone == bone) return static_cast<std::uint32_t>(i) | bone_flag;
        bones_.push_back({bone, transform{}, channel::none});
        return static_cast<std::uint32_t>(bones_.size() - 1) | bone_flag;
    }

    /// Empty name: the controller's node. A track named like the start bone: the start bone.
    /// Without a start bone, a track named like the controller's node: that node (imported
    /// clips name their root track after the file's root, docs/scene_adapter.md).
    /// Otherwise a skeleton bone of that name (inside the start bone's sub-tree, if any) wins;
    /// else the first descendant of that name, depth-first pre-order.
    std::uint32_t bind_transform(const Adapter& a, node_handle root, node_handle search_root,
                                 const std::string& start_bone, const std::string& name) {
        if (name.empty()) return node_target_for(a, root);
        if (!start_bone.empty() && name == start_bone) return node_target_for(a, search_root);
        if (start_bone.empty() && std::string_view(a.name(root)) == name) return node_target_for(a, root);
        if (const std::size_t bone = find_bone(a, name); bone != npos) {
            if (start_bone.empty() || is_within(a, a.bone_node(skeleton_, bone), search_root))
                return bone_target_for(bone);
        }
        if (const node_handle n = find_descendant(a, search_root, name); n != node_handle{})
            return node_target_for(a, n);
        report("transform track '" + name + "'",
               {errc::unresolved_binding, "transform track '" + name + "': no node or bone of that name under '" +
                                              std::string(a.name(search_root)) + "'"});
        return no_target;
    }

    std::uint32_t bind_variant(Adapter& a, node_handle root, const std::string& name, std::size_t type_index) {
        for (std::size_t i = 0; i < variants_.size(); ++i)
            if (variants_[i].key == name && variants_[i].type_index == type_index) return static_cast<std::uint32_t>(i);
        const std::string who = "variant track '" + name + "'";
        auto path = parse_attribute_path(name);
        if (!path) {
            report(who, path.error());
            return no_target;
        }
        node_handle n = root;
        for (std::string_view part : path->nodes) {
            n = find_child(a, n, part);
            if (n == node_handle{}) {
                report(who, {errc::unresolved_binding, who + ": node '" + std::string(part) + "' not found"});
                return no_target;
            }
        }
        auto handle = a.resolve_attribute(n, *path, type_index);
        if (!handle) {
            report(who, {handle.error().code(), who + ": " + handle.error().message()});
            return no_target;
        }
        variants_.push_back({name, type_index, *handle, value_type{}, value_type{}, false});
        return static_cast<std::uint32_t>(variants_.size() - 1);
    }

    void report(std::string key, status s) {
        if (std::find(reported_.begin(), reported_.end(), key) != reported_.end()) return;
        reported_.push_back(std::move(key));
        errors_.push_back(std::move(s));
    }

    std::vector<node_target> nodes_;
    std::vector<bone_target> bones_;
    std::vector<variant_target> variants_;
    skeleton_handle skeleton_{};
    std::uint64_t version_ = 0;
    bool initialised_ = false;
    std::vector<std::string> reported_;
    std::vector<status> errors_;
};

}  // namespace anim
