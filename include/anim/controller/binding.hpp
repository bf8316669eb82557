#pragma once
// Track bindings: which scene target each track of each playing instance writes, resolved
// once (names, paths and searches happen here, never per frame) and the per-frame blending
// of all instances into those targets (docs/controller.md, "Applying to the scene").

#include <anim/core/math.hpp>
#include <anim/core/status.hpp>
#include <anim/parameters/blend_mode.hpp>
#include <anim/policies/channel_tag.hpp>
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

namespace anim::detail {

/// What one track writes: a plain node, a skeleton bone or an attribute, by its index in the
/// binding table's list of that kind; `none` when the track did not resolve.
enum class target_kind : std::uint8_t { none, node, bone, variant };
struct target_handle {
    target_kind kind = target_kind::none;
    std::uint32_t index = 0;
};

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
    std::vector<target_handle> transform_targets;  ///< a node or bone target, or none
    std::vector<target_handle> variant_targets;
};

template <class Adapter>
class binding_table {
public:
    using node_handle = typename Adapter::node_handle;
    using skeleton_handle = typename Adapter::skeleton_handle;
    using attribute_handle = typename Adapter::attribute_handle;
    using value_type = typename Adapter::value_types::variant;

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
        inst.transform_targets.assign(transform_count, target_handle{});
        inst.variant_targets.assign(variant_count, target_handle{});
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
        using blending = typename Policies::blending;
        accumulate<blending>(target_kind::node, nodes_, instances, order);
        for (auto& t : variants_) t.written = false;
        for (const std::size_t i : order) {
            auto& inst = instances[i];
            const float w = std::clamp(inst.params.weight, 0.0f, 1.0f);
            if (!(w > 0.0f) || !is_bound(inst)) continue;
            std::size_t j = 0;
            for (const auto& track : inst.params.animation()->variant_tracks()) {
                const target_handle target = inst.variant_targets[j];
                if (target.kind == target_kind::variant)
                    blend_variant<blending>(variants_[target.index], track, inst.variant_hints[j], inst.params, w);
                ++j;
            }
        }
        write_poses(
            nodes_, [&](const node_target& t) { return "node '" + std::string(a.name(t.node)) + "'"; },
            [&](const node_target& t) { return transform(a.local_transform(t.node)); },
            [&](const node_target& t, const transform& v) { a.set_local_transform(t.node, v); });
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
        accumulate<typename Policies::blending>(target_kind::bone, bones_, instances, order);
        write_poses(
            bones_, [](const bone_target& t) { return "bone " + std::to_string(t.bone); },
            [&](const bone_target& t) { return transform(a.bone_pose(skeleton_, t.bone)); },
            [&](const bone_target& t, const transform& v) { a.set_bone_pose(skeleton_, t.bone, v); });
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

    /// One target's pose being accumulated this pass: the blended value and which channels
    /// some track wrote (only those reach the scene).
    struct pose_slot {
        transform value;
        channel written = channel::none;
        bool reported = false;  ///< a non-finite result was reported already
    };
    struct node_target : pose_slot {
        node_target(node_handle n) : node(n) {}
        node_handle node;
    };
    struct bone_target : pose_slot {
        bone_target(std::size_t b) : bone(b) {}
        std::size_t bone;
    };

    /// The one blending loop of nodes and bones: every bound instance's transform tracks
    /// whose target is of `kind`, in application order, into `slots`.
    template <class Blending, class Slots, class Instances, class Order>
    static void accumulate(target_kind kind, Slots& slots, Instances& instances, const Order& order) {
        for (auto& t : slots) t.written = channel::none;
        for (const std::size_t i : order) {
            auto& inst = instances[i];
            const float w = std::clamp(inst.params.weight, 0.0f, 1.0f);
            if (!(w > 0.0f) || !is_bound(inst)) continue;
            const auto& clip = *inst.params.animation();
            const sample_pass pass{inst.params.get_time(), clip.length(), inst.params.looped,
                                   inst.params.blend_mode == blend_mode::additive, w};
            segment_memo memo;
            const target_handle* target = inst.transform_targets.data();
            transform_hint* hint = inst.transform_hints.data();
            for (const auto& track : clip.transform_tracks()) {
                if (target->kind == kind) blend_transform<Blending>(slots[target->index], track, *hint, pass, memo);
                ++target;
                ++hint;
            }
        }
    }

    /// Writes every slot some track wrote, once. The current transform is read back only
    /// when a channel is missing (an adapter may pay a matrix decomposition for it).
    template <class Slots, class Name, class Read, class Write>
    void write_poses(Slots& slots, const Name& name, const Read& read, const Write& write) {
        for (auto& t : slots) {
            if (t.written == channel::none) continue;
            if (!sanitise(t.value, t.written) && !t.reported) report_non_finite(t.reported, name(t));
            if (t.written == channel::all) write(t, t.value);
            else if (t.written != channel::none) write(t, merge(read(t), t.value, t.written));
        }
    }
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
        const float length2 = glm::dot(q, q);
        if (length2 > 1e-6f && length2 < 1e6f) {  // the usual case: no overflow or underflow possible
            q = q * (1.0f / std::sqrt(length2));
            return true;
        }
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

    /// What every track of one instance is sampled with in one pass.
    struct sample_pass {
        float time, length;
        bool looped, additive;
        float weight;  ///< the instance weight, in (0, 1]
    };

    template <class Blending>
    ANIM_INLINE static void blend_transform(pose_slot& acc, const transform_track& track, transform_hint& hint,
                                const sample_pass& pass, segment_memo& memo) {
        const channel mask = track.keyed_channels();  // an unkeyed channel must not blend
        if (mask == channel::none) return;  // contributes nothing, not even as a first writer
        transform sample;
        track.sample(pass.time, pass.length, pass.looped, hint, sample, mask, memo);
        const float w = pass.weight;
        // Only channels this track has and whose weight is positive take part.
        const float wp = has_channel(mask, channel::position) ? w * track.weight(channel::position) : 0.0f;
        const float wr = has_channel(mask, channel::rotation) ? w * track.weight(channel::rotation) : 0.0f;
        const float ws = has_channel(mask, channel::scale) ? w * track.weight(channel::scale) : 0.0f;
        channel& written = acc.written;
        if (pass.additive) {
            // Additive needs something written before; the reference is the first key, read
            // now (keys added later count).
            if (wp > 0.0f && has_channel(written, channel::position))
                Blending::add(acc.value.position, sample.position, track.positions().front(), wp, position_tag{});
            if (wr > 0.0f && has_channel(written, channel::rotation))
                Blending::add(acc.value.rotation, sample.rotation, track.rotations().front(), wr, rotation_tag{});
            if (ws > 0.0f && has_channel(written, channel::scale))
                Blending::add(acc.value.scale, sample.scale, track.scales().front(), ws, scale_tag{});
            return;
        }
        const auto lerp = [&written](channel c, auto& value, const auto& sampled, float cw, auto tag) {
            if (!has_channel(written, c)) {
                value = sampled;  // the first writer sets the value at full weight
                written = written | c;
            } else {
                Blending::lerp(value, sampled, cw, false, tag);
            }
        };
        if (wp > 0.0f) lerp(channel::position, acc.value.position, sample.position, wp, position_tag{});
        if (wr > 0.0f) lerp(channel::rotation, acc.value.rotation, sample.rotation, wr, rotation_tag{});
        if (ws > 0.0f) lerp(channel::scale, acc.value.scale, sample.scale, ws, scale_tag{});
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
                            Blending::add(*value, sampled, track.template values<T>()[0], cw, variant_tag{});
                        }
                    }
                } else if (!t.written || !value) {
                    if (value) *value = sampled;
                    else t.value.template emplace<T>(sampled);
                    t.written = true;
                } else {
                    Blending::lerp(*value, sampled, cw, step, variant_tag{});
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

    target_handle node_target_for(const Adapter& a, node_handle n) {
        if (const std::size_t bone = bone_of_node(a, n); bone != npos) return bone_target_for(bone);
        for (std::size_t i = 0; i < nodes_.size(); ++i)
            if (nodes_[i].node == n) return {target_kind::node, static_cast<std::uint32_t>(i)};
        nodes_.emplace_back(n);
        return {target_kind::node, static_cast<std::uint32_t>(nodes_.size() - 1)};
    }

    target_handle bone_target_for(std::size_t bone) {
        for (std::size_t i = 0; i < bones_.size(); ++i)
            if (bones_[i].bone == bone) return {target_kind::bone, static_cast<std::uint32_t>(i)};
        bones_.emplace_back(bone);
        return {target_kind::bone, static_cast<std::uint32_t>(bones_.size() - 1)};
    }

    /// Empty name: the controller's node. A track named like the start bone: the start bone.
    /// Without a start bone, a track named like the controller's node: that node (imported
    /// clips name their root track after the file's root, docs/scene_adapter.md).
    /// Otherwise a skeleton bone of that name (inside the start bone's sub-tree, if any) wins;
    /// else the first descendant of that name, depth-first pre-order.
    target_handle bind_transform(const Adapter& a, node_handle root, node_handle search_root,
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
        return {};
    }

    target_handle bind_variant(Adapter& a, node_handle root, const std::string& name, std::size_t type_index) {
        for (std::size_t i = 0; i < variants_.size(); ++i)
            if (variants_[i].key == name && variants_[i].type_index == type_index)
                return {target_kind::variant, static_cast<std::uint32_t>(i)};
        const std::string who = "variant track '" + name + "'";
        auto path = parse_attribute_path(name);
        if (!path) {
            report(who, path.error());
            return {};
        }
        node_handle n = root;
        for (std::string_view part : path->nodes) {
            n = find_child(a, n, part);
            if (n == node_handle{}) {
                report(who, {errc::unresolved_binding, who + ": node '" + std::string(part) + "' not found"});
                return {};
            }
        }
        auto handle = a.resolve_attribute(n, *path, type_index);
        if (!handle) {
            report(who, {handle.error().code(), who + ": " + handle.error().message()});
            return {};
        }
        variants_.push_back({name, type_index, *handle, value_type{}, value_type{}, false});
        return {target_kind::variant, static_cast<std::uint32_t>(variants_.size() - 1)};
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

}  // namespace anim::detail
