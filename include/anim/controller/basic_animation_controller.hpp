// SPDX-License-Identifier: MIT
#pragma once
// The animation controller: schedules, fades, layers and blends animation instances on the
// sub-tree of one scene node (docs/controller.md, docs/controller_api.md). It is a template over a scene adapter (how to talk
// to the scene graph) and a policy bundle (scheduling, fading, blending, bone evaluation).
//
// Errors never throw: calls that can fail return a status, npos or false, remember the
// status in last_error() and pass it to the error callback if one is set. Exceptions thrown
// by callbacks pass through and leave the controller consistent (docs/controller.md,
// "Callbacks").

#include <anim/controller/animation_ref.hpp>
#include <anim/controller/binding.hpp>
#include <anim/controller/detail/call_errors.hpp>
#include <anim/controller/instance_index_pool.hpp>
#include <anim/controller/instance_step.hpp>
#include <anim/controller/replace_animations.hpp>
#include <anim/controller/root_motion_state.hpp>
#include <anim/controller/sync_groups.hpp>
#include <anim/core/status.hpp>
#include <anim/parameters/animation_parameters.hpp>
#include <anim/parameters/parameters_lookup.hpp>
#include <anim/policies/default_policies.hpp>
#include <anim/policies/policy_concepts.hpp>
#include <anim/resource/animation.hpp>
#include <anim/scene/scene_adapter.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace anim {

template <class Adapter, class Policies = default_policies>
class basic_animation_controller {
    static_assert(scene_adapter<Adapter>, "Adapter does not satisfy anim::scene_adapter (see scene_adapter.hpp)");

public:
    using adapter_type = Adapter;
    using policies = Policies;
    using node_handle = typename Adapter::node_handle;
    using value_types = typename Adapter::value_types;
    using value_type = typename value_types::variant;
    using animation_type = basic_animation<value_types>;
    using animation_ptr = std::shared_ptr<const animation_type>;
    using parameters = basic_animation_parameters<animation_type>;
    static_assert(detail::check_policies<Policies, parameters, value_types>());
    using trigger_type = typename animation_type::trigger_type;
    using ref = animation_ref<animation_type>;

    /// A trigger crossed during update(); reported after all instances were updated.
    struct trigger_event {
        animation_ptr animation;         ///< keeps the payload alive even if the instance is gone
        std::size_t instance_index = 0;  ///< the instance's instance_index (not its list position)
        /// Points into animation->triggers(); valid during the callback unless the callback
        /// adds triggers to that animation.
        const trigger_type* trigger = nullptr;
    };
    using trigger_callback = std::function<void(basic_animation_controller&, const trigger_event&)>;
    using error_callback = std::function<void(const status&)>;

    static constexpr std::size_t npos = anim::npos;
    /// How many update() calls callbacks may make during one outermost update(); later ones
    /// fail (docs/controller.md, "Callbacks"). Bounds a callback that updates on every trigger.
    static constexpr std::size_t max_nested_updates = 16;

    /// Animates `node` and its descendants through `adapter`. A null node, or one the
    /// adapter says is not in its scene, leaves the controller detached: node_status() and
    /// last_error() say why, and update(), apply() and add_animation() fail.
    basic_animation_controller(Adapter adapter, node_handle node);

    /// Convenience for adapters built from a scene object: `controller(scene, node)`.
    template <class Scene, class Node>
    requires(std::constructible_from<Adapter, Scene&>&& std::convertible_to<Node*, node_handle>)
        basic_animation_controller(Scene& scene_graph, Node& node)
        : basic_animation_controller(adapter_maker::of(scene_graph), node_handle(&node)) {}
    /// Same, with the node given as a handle: `controller(scene, &node)`.
    template <class Scene>
    requires(std::constructible_from<Adapter, Scene&> && !std::same_as<std::remove_cv_t<Scene>, Adapter>)
        basic_animation_controller(Scene& scene_graph, node_handle node)
        : basic_animation_controller(adapter_maker::of(scene_graph), node) {}

    /// Not copyable: two controllers driving the same nodes would fight over them. Movable,
    /// so controllers can live in containers; the moved-from controller is detached (its
    /// calls fail as for a null node). Never move a controller while one of its calls or
    /// callbacks runs (docs/controller.md, "Ownership and moving").
    basic_animation_controller(const basic_animation_controller&) = delete;
    basic_animation_controller& operator=(const basic_animation_controller&) = delete;
    basic_animation_controller(basic_animation_controller&& other) noexcept;
    basic_animation_controller& operator=(basic_animation_controller&& other) noexcept;
    ~basic_animation_controller();

    Adapter& adapter() noexcept { return adapter_; }
    node_handle node() const noexcept { return node_; }

    /// Callbacks may replace or clear themselves while they run: the running one is kept
    /// alive until it returns, the new one is used from the next event.
    void set_trigger_callback(trigger_callback callback);
    void set_error_callback(error_callback callback);
    /// The status of the most recent failed call (ok if none failed yet).
    const status& last_error() const noexcept { return last_error_; }
    /// Reports `s` as the controller's own calls report their errors: stores it in
    /// last_error() and passes it to the error callback. Returns `s`; an ok status is only
    /// returned. For functions outside the class that act on a controller (load_snapshot).
    status report(status s);
    /// Ok while the controller's node is usable: not null, in the adapter's scene and not
    /// removed from it (checked when the scene's structure changes, if the adapter offers
    /// node_id; see docs/scene_adapter.md). Once not ok, it stays so.
    const status& node_status() const noexcept { return node_status_; }
    /// Track bindings that could not be resolved, each reported once (track name and reason).
    const std::vector<status>& binding_errors() const noexcept { return bindings_.errors(); }

    // --- low-level API -----------------------------------------------------------------

    std::size_t get_num_animations() const noexcept { return instances_.size(); }

    /// The parameters at list position `index`, or "none" (has_value() false, null
    /// animation) when out of range.
    parameters_lookup<parameters> get_animation_parameters(std::size_t index) const;
    /// The parameters at list position `index` without a copy, or null when out of range;
    /// valid until the instance list changes. For per-frame readers (docs/controller_api.md).
    const parameters* peek_animation_parameters(std::size_t index) const noexcept {
        return index < instances_.size() ? &instances_[index].params : nullptr;
    }

    /// Appends an instance; the controller assigns its instance index. Returns its position,
    /// or npos if the parameters are invalid.
    std::size_t add_animation(parameters p);

    /// Replaces the parameters of instance `index`; animation and instance index must stay.
    status update_animation(std::size_t index, const parameters& p);

    /// Removes instance `index` at once.
    status remove_animation(std::size_t index);

    // --- medium-level API --------------------------------------------------------------

    /// Highest list position playing `animation`, or npos.
    std::size_t find_last_animation(ref clip) const noexcept;
    /// Highest list position playing `animation` in `layer`, or npos.
    std::size_t find_last_animation(ref clip, unsigned layer) const noexcept;
    parameters_lookup<parameters> get_last_animation_parameters(ref clip) const {
        return get_animation_parameters(find_last_animation(clip));
    }
    bool is_playing(ref clip) const noexcept { return find_last_animation(clip) != npos; }

    /// Appends a new instance; with fade > 0 it starts at weight 0 and reaches its target
    /// weight in `fade` seconds.
    std::size_t play_new(parameters p, float fade = 0.0f);

    std::size_t play_new_exclusive(parameters p, float fade = 0.0f);

    /// Reuses the last instance of p's animation in p's layer (taking p's speed, its
    /// remove-on-zero-weight flag and fading to its target weight), or plays a new one.
    std::size_t play_existing(const parameters& p, float fade = 0.0f);

    std::size_t play_existing_exclusive(const parameters& p, float fade = 0.0f);

    /// Fades the last instance of `animation` to `weight` over `time` seconds.
    bool fade(ref clip, float weight, float time);

    /// Fades out and removes the last instance of `animation`.
    bool stop(ref clip, float fade = 0.0f);
    /// Fades out and removes every instance in `layer`; returns how many.
    std::size_t stop_layer(unsigned layer, float fade = 0.0f);
    /// Like stop_layer but keeps the instance at list position `except`, which must exist
    /// (out of range is an error and stops nothing).
    std::size_t stop_layer_except(unsigned layer, std::size_t except, float fade = 0.0f);
    std::size_t stop_all(float fade = 0.0f);

    bool update_animation_time(ref clip, float time);
    /// fade == 0 sets weight and target at once; otherwise fades to `weight` over `fade` s.
    bool update_animation_weight(ref clip, float weight, float fade = 0.0f);
    bool update_animation_speed(ref clip, float speed);

    // --- sync groups (docs/sync.md) ----------------------------------------------------------

    /// Pins the leader of sync group `group` to the instance at list position `index`, which
    /// must be in that group. The pin lasts while that instance stays in the group.
    status set_sync_leader(std::string_view group, std::size_t index);
    /// Back to the default leader (highest weight, ties to the first in application order).
    status clear_sync_leader(std::string_view group);
    /// List position of the instance that leads `group` now, or npos if no instance is in it.
    std::size_t get_sync_leader(std::string_view group) const;
    /// Calls f(std::string_view group, std::size_t list position) for every leader pinned with
    /// set_sync_leader that still plays in its group (what a snapshot stores).
    template <class F>
    void for_each_sync_leader(F&& f) const {
        for (const auto& pin : sync_.pins())
            for (std::size_t i = 0; i < instances_.size(); ++i) {
                const auto& p = instances_[i].params;
                if (p.animation().get() == pin.animation && p.instance_index == pin.instance_index) {
                    if (!p.sync_group.empty() && hash_name(p.sync_group) == pin.group)
                        f(std::string_view(p.sync_group), i);
                    break;
                }
            }
    }
    /// Back to the default leader in every group.
    void clear_sync_leaders() noexcept { sync_.clear_pins(); }

    // --- update ----------------------------------------------------------------------------

    /// Advances every instance by dt seconds (docs/controller_api.md, "One update"), applies them to the scene and then
    /// reports crossed triggers. dt must be finite and >= 0; otherwise nothing changes.
    status update(float dt);

    /// Applies the current state to the scene without advancing time. Fails (writing
    /// nothing) when the controller's node is gone.
    status apply();

    /// Evaluates bone tracks into the skeleton's pose. Touches only this controller's
    /// instances and skeleton, so different controllers may run it concurrently (it calls
    /// no callback; problems it finds are reported by the next apply()).
    void evaluate_bones();

    /// Cache hints for loops over many controllers (update_and_evaluate_bones from 128 of
    /// them on): prefetch_state() asks for the lines of this controller's per-frame state
    /// (its instances, their order, the bone index list) a character ahead of its update();
    /// prefetch_instances(), once those lines are in, for the blocks the instances point to
    /// (block maps, key hints). With thousands of characters the misses then overlap instead of
    /// stalling one after another (docs/benchmarks.md, "Crowd (2026-12-25)"). Both read only
    /// this controller's members and change nothing.
    void prefetch_state() const noexcept {
        detail::prefetch_elements(instances_);
        detail::prefetch_elements(order_);
        bindings_.prefetch_own();
    }
    void prefetch_instances() const noexcept { bindings_.prefetch(instances_); }

    // --- replication and snapshots ---------------------------------------------------------
    // Rules in docs/controller.md, "Replication: replace_animations" and "Snapshots".

    /// Merges an external list of parameters (a server's state, a recorded frame) into the
    /// running instances of every layer. Each entry first advances by `elapsed` as in
    /// update(elapsed); entries continue the running instance with the same animation and
    /// instance index, keeping its weight and fading to the new target over at least `fade`;
    /// running instances without an entry fade out over `fade`; new entries fade in from 0.
    /// With elapsed == 0 and fade == 0 the instance list becomes exactly `list`. Afterwards
    /// the list holds the unmatched old instances (old order), then the entries (list order).
    /// Invalid input is rejected with nothing changed.
    status replace_animations(std::span<const parameters> list, float elapsed, float fade);
    /// Same, but only instances in `layers` are matched, faded out or replaced; the others
    /// stay as they are. Every entry must lie in one of `layers`.
    status replace_animations(std::span<const parameters> list, float elapsed, float fade,
                              std::span<const unsigned> layers);
    status replace_animations(std::span<const parameters> list, float elapsed, float fade,
                              std::initializer_list<unsigned> layers);

    /// Every instance's parameters in list order: what a snapshot stores and what
    /// replace_animations(list, 0, 0) restores.
    std::vector<parameters> get_all_animation_parameters() const;

    // --- layer masks (docs/masks.md, "Layer masks") ----------------------------------------

    /// Multiplies the transform tracks of every instance in `layer` by `mask` (replacing the
    /// layer's previous mask). An invalid mask is rejected, nothing changed.
    status set_layer_mask(unsigned layer, bone_mask_ref mask) {
        if (!mask)
            return fail({errc::invalid_argument, "set_layer_mask: layer " + std::to_string(layer) +
                                                     ": the mask is null (clear_layer_mask removes one)"});
        if (auto s = mask->validate(); !s)
            return fail(
                detail::prefixed("set_layer_mask", {s.code(), "layer " + std::to_string(layer) + ": " + s.message()}));
        bindings_.set_layer_mask(layer, mask.shared());
        rebind_layer(layer);
        return {};
    }
    /// Removes the mask of `layer` (nothing if it has none).
    void clear_layer_mask(unsigned layer) {
        if (!bindings_.layer_mask(layer)) return;
        bindings_.set_layer_mask(layer, nullptr);
        rebind_layer(layer);
    }
    /// The mask of `layer`, or null.
    const bone_mask* layer_mask(unsigned layer) const noexcept { return bindings_.layer_mask(layer); }
    /// Calls f(unsigned layer, const bone_mask&) for every layer that has a mask, in the order
    /// the masks were set (what a snapshot stores: docs/controller.md, "Controller state").
    template <class F>
    void for_each_layer_mask(F&& f) const {
        for (const auto& [layer, mask] : bindings_.layer_masks()) f(layer, *mask);
    }
    /// Removes every layer mask.
    void clear_layer_masks() {
        while (!bindings_.layer_masks().empty()) clear_layer_mask(bindings_.layer_masks().back().first);
    }
    // --- root motion (docs/root_motion.md) ---------------------------------------------------

    /// Extracts the motion of `settings.bone` in every update() from now on. The bone must be
    /// the controller's node (""), a node below it or a bone of its skeleton; the mode must
    /// extract something and the up axis must be finite and non-zero. On error nothing changes.
    status set_root_motion(root_motion_settings settings);
    /// Turns root motion off; the root moves in the pose again.
    void clear_root_motion() noexcept { root_motion_.clear(); }
    bool has_root_motion() const noexcept { return root_motion_.enabled(); }
    /// The settings in use (up axis normalised); meaningful while has_root_motion().
    const root_motion_settings& get_root_motion_settings() const noexcept { return root_motion_.settings(); }
    /// The blended motion of the last update(): identity when root motion is off, dt was 0 or
    /// no instance moves the root.
    const root_motion_delta& root_motion() const noexcept { return root_motion_.delta(); }

private:
    status replace_in_layers(std::span<const parameters> list, float elapsed, float fade,
                             const detail::affected_layers& layers) {
        if (!node_status_) return fail(detached("replace_animations"));
        if (auto s = detail::validate_replacement(list, elapsed, fade, layers); !s) return fail(std::move(s));
        std::vector<instance_type> merged;
        const std::vector<std::size_t> needs_index =
            detail::merge_replacement<Policies>(instances_, merged, list, elapsed, fade, layers, zero_weight,
                                                [](parameters& p, float time) { remove_delayed(p, time); });
        instances_.swap(merged);
        // An entry whose identity an instance outside the affected layers holds gets the
        // smallest free instance index instead (indices stay unique per animation): the pool
        // is rebuilt from everything else, then those entries acquire theirs.
        std::vector<bool> unsettled(instances_.size(), false);
        for (std::size_t position : needs_index) unsettled[position] = true;
        std::vector<const instance_type*> settled;
        settled.reserve(instances_.size());
        for (std::size_t i = 0; i < instances_.size(); ++i)
            if (!unsettled[i]) settled.push_back(&instances_[i]);
        instance_indices_.rebuild(
            settled, [](const instance_type* inst) { return inst->params.animation().get(); },
            [](const instance_type* inst) { return inst->params.instance_index; });
        for (std::size_t position : needs_index) {
            auto& p = instances_[position].params;
            p.instance_index = instance_indices_.acquire(p.animation().get());
        }
        order_.reserve(instances_.size());
        order_dirty_ = true;
        reserve_trigger_events();
        return {};
    }
    // --- end of replication and snapshots ----------------------------------------------------

private:
    /// Builds the adapter from a scene object in place (no copy or move of the adapter). The
    /// scene constructors above delegate through it to one constructor that is not a template,
    /// so that separate compilation leaves constructing the members to the implementation unit
    /// (docs/build_modes.md).
    struct adapter_maker {
        Adapter (*make)(void* scene_graph);
        void* scene_graph;

        template <class Scene>
        static adapter_maker of(Scene& scene_graph) noexcept {
            return {[](void* s) -> Adapter { return Adapter(*static_cast<Scene*>(s)); },
                    const_cast<void*>(static_cast<const void*>(std::addressof(scene_graph)))};
        }
    };
    basic_animation_controller(adapter_maker maker, node_handle node);

    using instance_type = detail::controller_instance<parameters>;
    using bindings_type = detail::binding_table<Adapter>;
    static constexpr float zero_weight = 1e-4f;

    /// add_animation, with errors naming `where` (the public call the user made).
    std::size_t add_as(const char* where, parameters p) {
        if (!node_status_) return failed(detached(where), npos);
        if (auto s = p.validate(); !s) return failed(detail::prefixed(where, s), npos);
        p.instance_index = instance_indices_.acquire(p.animation().get());
        instances_.emplace_back(std::move(p));  // bound lazily, on the next update or apply
        order_.reserve(instances_.size());      // so that rebuilding the order never allocates
        order_dirty_ = true;
        reserve_trigger_events();
        return instances_.size() - 1;
    }

    std::size_t play_new_as(const char* where, parameters p, float fade) {
        if (auto s = detail::check_fade(where, fade); !s) return failed(std::move(s), npos);
        if (fade > 0.0f) {
            p.weight = 0.0f;
            p.target_weight_delay = fade;
        }
        return add_as(where, std::move(p));
    }

    std::size_t play_existing_as(const char* where, const parameters& p, float fade) {
        if (auto s = detail::check_fade(where, fade); !s) return failed(std::move(s), npos);
        if (auto s = p.validate(); !s) return failed(detail::prefixed(where, s), npos);
        const std::size_t index = find_last_animation(p.animation().get(), p.layer);
        if (index == npos) return play_new_as(where, p, fade);
        auto& existing = instances_[index].params;
        existing.speed = p.speed;
        existing.remove_on_zero_weight = p.remove_on_zero_weight;
        if (existing.target_weight != p.target_weight) {
            existing.target_weight = p.target_weight;
            existing.target_weight_delay = fade;
        }
        return index;
    }

    /// Runs a function when the scope ends, also by an exception.
    template <class F>
    struct scope_exit {
        F f;
        ~scope_exit() { f(); }
    };
    template <class F>
    scope_exit(F) -> scope_exit<F>;

    /// The callback gets its own copy of the status (not last_error_, which it may change
    /// by calling us); errors raised while the error callback runs are recorded but not
    /// passed to it again, so a failing call inside it cannot recurse without end.
    void report_error(status s) {
        last_error_ = s;
        if (!on_error_ || in_error_callback_) return;
        const std::shared_ptr<const error_callback> callback = on_error_;  // survives replacement
        in_error_callback_ = true;
        const scope_exit leave{[this] { in_error_callback_ = false; }};
        (*callback)(s);
    }
    status fail(status s) {
        report_error(s);
        return s;
    }
    /// Reports `s` and returns `value`, the call's failure value (false, 0 or npos).
    template <class T>
    T failed(status s, T value) {
        report_error(std::move(s));
        return value;
    }
    void attach();
    /// What a move leaves behind: no instances and a node status that makes every call fail.
    void detach_moved_from() noexcept {
        instances_.clear();
        order_.clear();
        order_dirty_ = true;
        on_trigger_.reset();
        on_error_.reset();
        node_status_ = {errc::invalid_state, "animation controller: it was moved from"};
    }

    /// Whether the controller's node is still usable; asked again only when the scene's
    /// structure changed, so it costs one comparison per frame.
    status check_node(const char* where) {
        if constexpr (requires {
                          { adapter_.node_id(node_) } -> std::convertible_to<std::uint64_t>;
                      }) {
            if (node_status_ && adapter_.structure_version() != checked_version_) {
                checked_version_ = adapter_.structure_version();
                if (adapter_.node_id(node_) != node_id_)
                    node_status_ = {errc::invalid_state, "animation controller: its node was removed from the scene"};
            }
        }
        if (node_status_) return {};
        return fail(detached(where));
    }
    status detached(const char* where) const { return detail::prefixed(where, node_status_); }

    /// Passes binding errors not yet reported to the error callback. A member counter, so a
    /// callback that re-enters apply() does not report an error twice.
    void forward_binding_errors() {
        while (forwarded_errors_ < bindings_.errors().size()) report_error(bindings_.errors()[forwarded_errors_++]);
    }

    parameters* last_params(ref clip) {
        const std::size_t index = find_last_animation(clip);
        return index == npos ? nullptr : &instances_[index].params;
    }

    void rebind_layer(unsigned layer) noexcept {
        for (auto& inst : instances_)
            if (inst.params.layer == layer) inst.bound = false;
    }

    void release_instance_index(const instance_type& inst) {
        instance_indices_.release(inst.params.animation().get(), inst.params.instance_index);
    }

    /// For code that rewrites instances_ wholesale (replacing or restoring the list) rather
    /// than through add_animation/remove_animation: instance indices must already be unique
    /// per animation; this re-derives the free indices and the application order.
    void instances_rewritten() {
        instance_indices_.rebuild(
            instances_, [](const instance_type& inst) { return inst.params.animation().get(); },
            [](const instance_type& inst) { return inst.params.instance_index; });
        order_.reserve(instances_.size());
        order_dirty_ = true;
        reserve_trigger_events();
    }

    /// Application order (docs/controller.md, "Instance list and indices"): positions in
    /// instances_, stable-sorted by layer. Rebuilt only when membership or a layer changed,
    /// in place (capacity reserved by add_animation), so it never allocates per frame.
    void update_order() {
        if (!order_dirty_ && order_.size() == instances_.size()) return;
        order_.resize(instances_.size());
        for (std::size_t i = 0; i < order_.size(); ++i) order_[i] = i;
        Policies::scheduling::order(order_, [this](std::size_t i) { return instances_[i].params.layer; });
        order_dirty_ = false;
    }

    /// "Remove delayed": fade to zero and go; an instance already fading to zero keeps the
    /// shorter of its remaining delay and `fade`.
    static void remove_delayed(parameters& p, float fade) {
        p.remove_on_zero_weight = true;
        if (p.target_weight == 0.0f) {
            p.target_weight_delay = std::min(p.target_weight_delay, fade);
        } else {
            p.target_weight = 0.0f;
            p.target_weight_delay = fade;
        }
    }

    template <class Pred>
    std::size_t stop_if(const char* where, float fade, Pred pred) {
        if (auto s = detail::check_fade(where, fade); !s) return failed(std::move(s), std::size_t{0});
        std::size_t count = 0;
        for (std::size_t i = 0; i < instances_.size(); ++i) {
            if (!pred(i)) continue;
            remove_delayed(instances_[i].params, fade);
            ++count;
        }
        return count;
    }

    /// A step reports each trigger of each instance at most once, so this capacity keeps
    /// update() free of allocations.
    void reserve_trigger_events() {
        std::size_t total = 0;
        for (const auto& inst : instances_) total += inst.params.animation()->triggers().size();
        pending_triggers_.reserve(total);
        if (!firing_) firing_triggers_.reserve(total);  // never while it is being iterated
    }

    /// Pending events name their trigger by time and rank among the triggers of that time,
    /// not by pointer: a callback may add triggers to the animation (reallocating the list)
    /// before the event fires. Triggers of equal time keep their order on insertion, so the
    /// rank still finds the same trigger; a trigger that is no longer there is skipped.
    struct pending_trigger {
        animation_ptr animation;
        std::size_t instance_index = 0;
        float time = 0.0f;
        std::size_t rank = 0;
    };

    static std::size_t first_at_or_after(std::span<const trigger_type> triggers, float time) {
        return static_cast<std::size_t>(std::lower_bound(triggers.begin(), triggers.end(), time,
                                                         [](const trigger_type& tr, float t) { return tr.time < t; }) -
                                        triggers.begin());
    }

    void collect_triggers(const parameters& p, const time_step& step) {
        const auto& clip = p.animation();
        const auto triggers = clip->triggers();
        if (triggers.empty()) return;
        const auto push = [&](const trigger_type& tr) {
            const auto at = static_cast<std::size_t>(&tr - triggers.data());
            pending_triggers_.push_back({clip, p.instance_index, tr.time, at - first_at_or_after(triggers, tr.time)});
        };
        if (step.bounces == 1 && !step.full_cycle)  // ping-pong (docs/sync.md, "Ping-pong")
            detail::for_each_crossed_bounce(triggers, step.from, step.bounce_at, step.to, step.forward, push);
        else
            detail::for_each_crossed(triggers, step.from, step.to, step.forward, step.wrapped, step.full_cycle,
                                     p.time_min(), p.time_max(), push);
    }

    void fire(const pending_trigger& pending) {
        const std::shared_ptr<const trigger_callback> callback = on_trigger_;  // survives replacement
        if (!callback) return;
        const auto triggers = pending.animation->triggers();
        const std::size_t at = first_at_or_after(triggers, pending.time) + pending.rank;
        if (at >= triggers.size() || triggers[at].time != pending.time) return;
        const trigger_event event{pending.animation, pending.instance_index, &triggers[at]};
        (*callback)(*this, event);
    }

    Adapter adapter_;
    node_handle node_;
    std::vector<instance_type> instances_;  ///< insertion order; update() never reorders it
    std::vector<std::size_t> order_;        ///< application order, see update_order()
    bool order_dirty_ = true;
    instance_index_pool<animation_type> instance_indices_;
    bindings_type bindings_;
    std::vector<pending_trigger> pending_triggers_, firing_triggers_;
    detail::sync_groups sync_;
    std::size_t forwarded_errors_ = 0;
    bool firing_ = false;
    bool in_error_callback_ = false;
    std::size_t update_depth_ = 0;    ///< update() calls on the stack
    std::size_t nested_updates_ = 0;  ///< update() calls from callbacks in the outermost one
    std::shared_ptr<const trigger_callback> on_trigger_;
    std::shared_ptr<const error_callback> on_error_;
    status last_error_;
    status node_status_;
    std::uint64_t node_id_ = 0;
    std::uint64_t checked_version_ = 0;
    detail::root_motion_state<Policies> root_motion_;

    /// Whether a node named `name` is `n` or below it (set_root_motion only, not per frame).
    bool has_named_node(node_handle n, std::string_view name) const {
        if (n == node_handle{}) return false;
        if (std::string_view(adapter_.name(n)) == name) return true;
        const std::size_t count = adapter_.child_count(n);
        for (std::size_t i = 0; i < count; ++i)
            if (has_named_node(adapter_.child(n, i), name)) return true;
        return false;
    }

    /// Keep-in-place: after the pose of `kind` targets was written, the root's extracted
    /// components are taken out again (docs/root_motion.md, "Keeping the root in place").
    void keep_root_in_place(detail::target_kind kind) {
        if (!root_motion_.enabled() || !root_motion_.settings().keep_root_in_place) return;
        const detail::target_handle t = root_motion_.root_target(instances_, order_);
        if (t.kind != kind) return;
        bindings_.modify_transform(adapter_, t, [this](transform& local) {
            detail::root_motion_policy_t<Policies>::keep_in_place(local, root_motion_.settings());
        });
    }
};

// The calls that do work are defined out of the class body, not inline: with the controller
// declared `extern template` (separate compilation, docs/build_modes.md) compilers then leave
// their instantiation to the one implementation unit, whereas GCC still instantiates members
// defined inside the class body in every unit that calls them.

template <class Adapter, class Policies>
basic_animation_controller<Adapter, Policies>::basic_animation_controller(Adapter adapter, node_handle node)
    : adapter_(std::move(adapter)), node_(node) {
    attach();
}

template <class Adapter, class Policies>
basic_animation_controller<Adapter, Policies>::basic_animation_controller(adapter_maker maker, node_handle node)
    : adapter_(maker.make(maker.scene_graph)), node_(node) {
    attach();
}

template <class Adapter, class Policies>
basic_animation_controller<Adapter, Policies>::basic_animation_controller(basic_animation_controller&& other) noexcept
    : adapter_(std::move(other.adapter_)),
      node_(other.node_),
      instances_(std::move(other.instances_)),
      order_(std::move(other.order_)),
      order_dirty_(other.order_dirty_),
      instance_indices_(std::move(other.instance_indices_)),
      bindings_(std::move(other.bindings_)),
      pending_triggers_(std::move(other.pending_triggers_)),
      firing_triggers_(std::move(other.firing_triggers_)),
      sync_(std::move(other.sync_)),
      forwarded_errors_(other.forwarded_errors_),
      on_trigger_(std::move(other.on_trigger_)),
      on_error_(std::move(other.on_error_)),
      last_error_(std::move(other.last_error_)),
      node_status_(std::move(other.node_status_)),
      node_id_(other.node_id_),
      checked_version_(other.checked_version_),
      root_motion_(std::move(other.root_motion_)) {
    other.detach_moved_from();
}

template <class Adapter, class Policies>
auto basic_animation_controller<Adapter, Policies>::operator=(basic_animation_controller&& other) noexcept
    -> basic_animation_controller& {
    if (this == &other) return *this;
    adapter_ = std::move(other.adapter_);
    node_ = other.node_;
    instances_ = std::move(other.instances_);
    order_ = std::move(other.order_);
    order_dirty_ = other.order_dirty_;
    instance_indices_ = std::move(other.instance_indices_);
    bindings_ = std::move(other.bindings_);
    pending_triggers_ = std::move(other.pending_triggers_);
    firing_triggers_ = std::move(other.firing_triggers_);
    sync_ = std::move(other.sync_);
    forwarded_errors_ = other.forwarded_errors_;
    on_trigger_ = std::move(other.on_trigger_);
    on_error_ = std::move(other.on_error_);
    last_error_ = std::move(other.last_error_);
    node_status_ = std::move(other.node_status_);
    node_id_ = other.node_id_;
    checked_version_ = other.checked_version_;
    root_motion_ = std::move(other.root_motion_);
    other.detach_moved_from();
    return *this;
}

template <class Adapter, class Policies>
basic_animation_controller<Adapter, Policies>::~basic_animation_controller() = default;

template <class Adapter, class Policies>
void basic_animation_controller<Adapter, Policies>::set_trigger_callback(trigger_callback callback) {
    on_trigger_ = callback ? std::make_shared<const trigger_callback>(std::move(callback)) : nullptr;
}

template <class Adapter, class Policies>
void basic_animation_controller<Adapter, Policies>::set_error_callback(error_callback callback) {
    on_error_ = callback ? std::make_shared<const error_callback>(std::move(callback)) : nullptr;
}

template <class Adapter, class Policies>
status basic_animation_controller<Adapter, Policies>::report(status s) {
    if (s.ok()) return s;
    return fail(std::move(s));
}

template <class Adapter, class Policies>
auto basic_animation_controller<Adapter, Policies>::get_animation_parameters(std::size_t index) const
    -> parameters_lookup<parameters> {
    if (index >= instances_.size()) return {};
    return parameters_lookup<parameters>(instances_[index].params);
}

template <class Adapter, class Policies>
std::size_t basic_animation_controller<Adapter, Policies>::add_animation(parameters p) {
    return add_as("add_animation", std::move(p));
}

template <class Adapter, class Policies>
status basic_animation_controller<Adapter, Policies>::update_animation(std::size_t index, const parameters& p) {
    if (index >= instances_.size()) return fail(detail::out_of_range("update_animation", index));
    auto& inst = instances_[index];
    if (p.animation() != inst.params.animation())
        return fail({errc::invalid_argument, "update_animation: instance " + std::to_string(index) +
                                                 " plays another animation; the animation cannot change"});
    if (p.instance_index != inst.params.instance_index)
        return fail({errc::invalid_argument, "update_animation: instance index of instance " + std::to_string(index) +
                                                 " is " + std::to_string(inst.params.instance_index) +
                                                 " and cannot change to " + std::to_string(p.instance_index)});
    if (auto s = p.validate(); !s) return fail(detail::prefixed("update_animation", s));
    // A mask, or a layer whose mask differs, changes what the tracks weigh (docs/masks.md).
    const bool rebind = p.start_bone != inst.params.start_bone || p.blend_mode != inst.params.blend_mode ||
                        p.mask != inst.params.mask || (p.layer != inst.params.layer && bindings_.has_layer_masks());
    if (p.layer != inst.params.layer) order_dirty_ = true;
    inst.params = p;
    inst.refresh_sync_key();
    if (rebind) inst.bound = false;
    return {};
}

template <class Adapter, class Policies>
status basic_animation_controller<Adapter, Policies>::remove_animation(std::size_t index) {
    if (index >= instances_.size()) return fail(detail::out_of_range("remove_animation", index));
    release_instance_index(instances_[index]);
    instances_.erase(instances_.begin() + static_cast<std::ptrdiff_t>(index));
    order_dirty_ = true;
    return {};
}

template <class Adapter, class Policies>
std::size_t basic_animation_controller<Adapter, Policies>::find_last_animation(ref clip) const noexcept {
    for (std::size_t i = instances_.size(); i-- > 0;)
        if (instances_[i].params.animation().get() == clip.get()) return i;
    return npos;
}

template <class Adapter, class Policies>
std::size_t basic_animation_controller<Adapter, Policies>::find_last_animation(ref clip,
                                                                               unsigned layer) const noexcept {
    for (std::size_t i = instances_.size(); i-- > 0;)
        if (instances_[i].params.animation().get() == clip.get() && instances_[i].params.layer == layer) return i;
    return npos;
}

template <class Adapter, class Policies>
std::size_t basic_animation_controller<Adapter, Policies>::play_new(parameters p, float fade) {
    return play_new_as("play_new", std::move(p), fade);
}

template <class Adapter, class Policies>
std::size_t basic_animation_controller<Adapter, Policies>::play_new_exclusive(parameters p, float fade) {
    const unsigned layer = p.layer;
    const std::size_t index = play_new_as("play_new_exclusive", std::move(p), fade);
    if (index != npos) stop_layer_except(layer, index, fade);
    return index;
}

template <class Adapter, class Policies>
std::size_t basic_animation_controller<Adapter, Policies>::play_existing(const parameters& p, float fade) {
    return play_existing_as("play_existing", p, fade);
}

template <class Adapter, class Policies>
std::size_t basic_animation_controller<Adapter, Policies>::play_existing_exclusive(const parameters& p, float fade) {
    const std::size_t index = play_existing_as("play_existing_exclusive", p, fade);
    if (index != npos) stop_layer_except(p.layer, index, fade);
    return index;
}

template <class Adapter, class Policies>
bool basic_animation_controller<Adapter, Policies>::fade(ref clip, float weight, float time) {
    if (auto s = detail::check_finite("fade", "weight", weight); !s) return failed(std::move(s), false);
    if (auto s = detail::check_fade("fade", time); !s) return failed(std::move(s), false);
    auto* p = last_params(clip);
    if (!p) return false;
    p->target_weight = weight;
    p->target_weight_delay = time;
    return true;
}

template <class Adapter, class Policies>
bool basic_animation_controller<Adapter, Policies>::stop(ref clip, float fade) {
    if (auto s = detail::check_fade("stop", fade); !s) return failed(std::move(s), false);
    auto* p = last_params(clip);
    if (p) remove_delayed(*p, fade);
    return p != nullptr;
}

template <class Adapter, class Policies>
std::size_t basic_animation_controller<Adapter, Policies>::stop_layer(unsigned layer, float fade) {
    return stop_if("stop_layer", fade, [&](std::size_t i) { return instances_[i].params.layer == layer; });
}

template <class Adapter, class Policies>
std::size_t basic_animation_controller<Adapter, Policies>::stop_layer_except(unsigned layer, std::size_t except,
                                                                             float fade) {
    if (except >= instances_.size()) return failed(detail::out_of_range("stop_layer_except", except), std::size_t{0});
    return stop_if("stop_layer_except", fade,
                   [&](std::size_t i) { return i != except && instances_[i].params.layer == layer; });
}

template <class Adapter, class Policies>
std::size_t basic_animation_controller<Adapter, Policies>::stop_all(float fade) {
    return stop_if("stop_all", fade, [](std::size_t) { return true; });
}

template <class Adapter, class Policies>
bool basic_animation_controller<Adapter, Policies>::update_animation_time(ref clip, float time) {
    if (auto s = detail::check_finite("update_animation_time", "time", time); !s) return failed(std::move(s), false);
    auto* p = last_params(clip);
    if (p) p->set_time(time);
    return p != nullptr;
}

template <class Adapter, class Policies>
bool basic_animation_controller<Adapter, Policies>::update_animation_weight(ref clip, float weight, float fade) {
    if (auto s = detail::check_finite("update_animation_weight", "weight", weight); !s)
        return failed(std::move(s), false);
    if (auto s = detail::check_fade("update_animation_weight", fade); !s) return failed(std::move(s), false);
    auto* p = last_params(clip);
    if (!p) return false;
    if (fade > 0.0f) {
        p->target_weight = weight;
        p->target_weight_delay = fade;
    } else {
        p->weight = p->target_weight = weight;
        p->target_weight_delay = 0.0f;
    }
    return true;
}

template <class Adapter, class Policies>
bool basic_animation_controller<Adapter, Policies>::update_animation_speed(ref clip, float speed) {
    if (auto s = detail::check_finite("update_animation_speed", "speed", speed); !s) return failed(std::move(s), false);
    auto* p = last_params(clip);
    if (p) p->speed = speed;
    return p != nullptr;
}

template <class Adapter, class Policies>
status basic_animation_controller<Adapter, Policies>::set_sync_leader(std::string_view group, std::size_t index) {
    if (index >= instances_.size()) return fail(detail::out_of_range("set_sync_leader", index));
    const auto& p = instances_[index].params;
    if (group.empty() || p.sync_group != group)
        return fail({errc::invalid_argument, std::string("set_sync_leader: instance ")
                                                 .append(std::to_string(index))
                                                 .append(" is in sync group '")
                                                 .append(p.sync_group)
                                                 .append("', not '")
                                                 .append(group)
                                                 .append("'")});
    sync_.set_pin(hash_name(group), p.animation().get(), p.instance_index);
    return {};
}

template <class Adapter, class Policies>
status basic_animation_controller<Adapter, Policies>::clear_sync_leader(std::string_view group) {
    sync_.clear_pin(hash_name(group));
    return {};
}

template <class Adapter, class Policies>
std::size_t basic_animation_controller<Adapter, Policies>::get_sync_leader(std::string_view group) const {
    // The rule of sync_groups::begin, asked outside update(): pinned, else highest weight,
    // ties to the first in application order.
    const name_hash key = hash_name(group);
    std::vector<std::size_t> order(instances_.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    Policies::scheduling::order(order, [this](std::size_t i) { return instances_[i].params.layer; });
    std::size_t best = npos;
    float best_weight = 0.0f;
    for (const std::size_t i : order) {
        const auto& inst = instances_[i];
        if (!inst.sync_member || inst.sync_key != key) continue;
        for (const auto& pin : sync_.pins())
            if (pin.group == key && pin.animation == inst.params.animation().get() &&
                pin.instance_index == inst.params.instance_index)
                return i;
        const float w = std::clamp(inst.params.weight, 0.0f, 1.0f);
        if (best == npos || w > best_weight) best = i, best_weight = w;
    }
    return best;
}

template <class Adapter, class Policies>
status basic_animation_controller<Adapter, Policies>::update(float dt) {
    if (!std::isfinite(dt) || dt < 0.0f)
        return fail({errc::invalid_argument, "update: dt " + std::to_string(dt) + " must be finite and >= 0"});
    if (update_depth_ == 0) {
        nested_updates_ = 0;
    } else if (nested_updates_ >= max_nested_updates) {
        return fail({errc::invalid_state, "update: called from callbacks more than " +
                                              std::to_string(max_nested_updates) +
                                              " times during one update; ignored"});
    } else {
        ++nested_updates_;
    }
    if (auto s = check_node("update"); !s) return s;
    ++update_depth_;
    const scope_exit leave{[this] { --update_depth_; }};
    if (!firing_) pending_triggers_.clear();
    const bool extract_motion = root_motion_.enabled();
    update_order();
    const bool synced = sync_.begin(instances_, order_);  // sync groups (docs/sync.md)
    for (auto& inst : instances_) {
        const auto result =
            sync_.step(inst, [&](parameters& p) { return detail::step_instance<Policies>(p, dt, zero_weight); });
        if (result.step.moved) collect_triggers(inst.params, result.step);
        // A sync member's motion waits for align: it follows the time the pose plays
        // (docs/root_motion.md, "Sync groups").
        if (extract_motion && synced && inst.sync_member)
            inst.root_motion.pending = result.step;
        else if (extract_motion)
            root_motion_.step(inst, result.step);
        inst.remove = result.remove;
    }
    if (synced) {
        sync_.align(instances_);
        if (extract_motion)
            for (auto& inst : instances_)
                if (inst.sync_member)
                    root_motion_.step(inst, detail::aligned_step(inst.params, inst.root_motion.pending));
    }
    const auto removed = std::erase_if(instances_, [this](const instance_type& inst) {
        if (inst.remove) release_instance_index(inst);
        return inst.remove;
    });
    if (removed > 0) order_dirty_ = true;
    // Blended like the pose that this update applies: surviving instances, application order.
    if (extract_motion) {
        update_order();
        root_motion_.blend(instances_, order_);
    }

    const status applied = apply();

    // Callbacks may change the controller, even update it: they run from a second buffer,
    // and events of a nested update() are fired by this outer loop once it finishes.
    if (!firing_) {
        firing_ = true;
        // Also when a callback throws: the batch is dropped and later triggers fire.
        const scope_exit done{[this] {
            firing_ = false;
            firing_triggers_.clear();
            pending_triggers_.clear();
        }};
        while (!pending_triggers_.empty()) {
            firing_triggers_.swap(pending_triggers_);
            for (std::size_t k = 0; k < firing_triggers_.size(); ++k) fire(firing_triggers_[k]);
            firing_triggers_.clear();
        }
    }
    if (!firing_) reserve_trigger_events();
    return applied;
}

template <class Adapter, class Policies>
status basic_animation_controller<Adapter, Policies>::apply() {
    if (auto s = check_node("apply"); !s) return s;
    bindings_.refresh(adapter_, node_, instances_);
    const std::size_t forwarded = forwarded_errors_;
    forward_binding_errors();
    // The error callback may have changed the list or the scene, even removed our node:
    // check again and bring the bindings up to date. Without a new error no callback ran,
    // and then only an adapter whose binding changed the scene's structure needs it.
    if (forwarded_errors_ != forwarded || !bindings_.current(adapter_)) {
        if (auto s = check_node("apply"); !s) return s;
        bindings_.refresh(adapter_, node_, instances_);
    }
    update_order();  // after the callbacks, which may have changed the list
    bindings_.template apply_nodes<Policies>(adapter_, instances_, order_);
    keep_root_in_place(detail::target_kind::node);
    forward_binding_errors();
    if constexpr (!Policies::defer_bone_evaluation) evaluate_bones();
    return {};
}

template <class Adapter, class Policies>
void basic_animation_controller<Adapter, Policies>::evaluate_bones() {
    if (!node_status_) return;
    update_order();
    bindings_.template apply_bones<Policies>(adapter_, instances_, order_);
    keep_root_in_place(detail::target_kind::bone);
    // An output of the pose step (docs/scene_adapter.md, "Skinning"), for adapters that offer it.
    if constexpr (requires(typename Adapter::skeleton_handle s) { adapter_.update_skinning(s); }) {
        if (const auto s = bindings_.current_skeleton(adapter_); s != typename Adapter::skeleton_handle{})
            adapter_.update_skinning(s);
    }
}

template <class Adapter, class Policies>
status basic_animation_controller<Adapter, Policies>::replace_animations(std::span<const parameters> list,
                                                                         float elapsed, float fade) {
    return replace_in_layers(list, elapsed, fade, detail::affected_layers{});
}

template <class Adapter, class Policies>
status basic_animation_controller<Adapter, Policies>::replace_animations(std::span<const parameters> list,
                                                                         float elapsed, float fade,
                                                                         std::span<const unsigned> layers) {
    return replace_in_layers(list, elapsed, fade, detail::affected_layers{layers});
}

template <class Adapter, class Policies>
status basic_animation_controller<Adapter, Policies>::replace_animations(std::span<const parameters> list,
                                                                         float elapsed, float fade,
                                                                         std::initializer_list<unsigned> layers) {
    return replace_animations(list, elapsed, fade, std::span<const unsigned>(layers.begin(), layers.size()));
}

template <class Adapter, class Policies>
auto basic_animation_controller<Adapter, Policies>::get_all_animation_parameters() const -> std::vector<parameters> {
    std::vector<parameters> all;
    all.reserve(instances_.size());
    for (const auto& inst : instances_) all.push_back(inst.params);
    return all;
}

template <class Adapter, class Policies>
status basic_animation_controller<Adapter, Policies>::set_root_motion(root_motion_settings settings) {
    // The bone is looked up below the node, so a removed node must be noticed first.
    if (auto s = check_node("set_root_motion"); !s) return s;
    const glm::vec3 up = settings.up;
    const float length = std::sqrt(up.x * up.x + up.y * up.y + up.z * up.z);
    if (!is_finite(up) || !std::isfinite(length) || !(length > 1e-6f))
        return fail({errc::invalid_argument, "set_root_motion: the up axis (" + std::to_string(up.x) + ", " +
                                                 std::to_string(up.y) + ", " + std::to_string(up.z) +
                                                 ") must be finite and non-zero; root motion unchanged"});
    const auto bits = static_cast<unsigned>(settings.mode);
    constexpr auto known = static_cast<unsigned>(root_motion_mode::full_translation | root_motion_mode::yaw |
                                                 root_motion_mode::full_rotation);
    if (bits == 0 || (bits & ~known) != 0)
        return fail({errc::invalid_argument, "set_root_motion: mode " + std::to_string(bits) +
                                                 " extracts nothing or has unknown bits (use clear_root_motion() "
                                                 "to turn root motion off); root motion unchanged"});
    if (!settings.bone.empty() && !has_named_node(node_, settings.bone)) {
        bool is_bone = false;
        const auto skeleton = adapter_.skeleton(node_);
        if (skeleton != typename Adapter::skeleton_handle{}) {
            const std::size_t count = adapter_.bone_count(skeleton);
            for (std::size_t i = 0; i < count && !is_bone; ++i) {
                const node_handle b = adapter_.bone_node(skeleton, i);
                is_bone = b != node_handle{} && std::string_view(adapter_.name(b)) == settings.bone;
            }
        }
        if (!is_bone)
            return fail({errc::invalid_argument, "set_root_motion: bone '" + settings.bone +
                                                     "' is neither below the controller's node '" +
                                                     std::string(adapter_.name(node_)) +
                                                     "' nor a bone of its skeleton; root motion unchanged"});
    }
    // Within 1e-6 of unit length it is kept as it is: normalising is not idempotent in float,
    // and settings read back from a controller (a snapshot) must set the same bits again.
    if (std::fabs(length - 1.0f) > 1e-6f) settings.up = up / length;
    root_motion_.set(std::move(settings));
    return {};
}

template <class Adapter, class Policies>
void basic_animation_controller<Adapter, Policies>::attach() {
    if (node_ == node_handle{}) {
        node_status_ = {errc::invalid_argument, "animation controller: the node is null"};
    } else if constexpr (requires {
                             { adapter_.node_id(node_) } -> std::convertible_to<std::uint64_t>;
                         }) {
        node_id_ = adapter_.node_id(node_);
        checked_version_ = adapter_.structure_version();
        if (node_id_ == 0)
            node_status_ = {errc::invalid_argument,
                            "animation controller: the node is not a node of the adapter's scene"};
    }
    last_error_ = node_status_;
}

}  // namespace anim

/// Separate compilation of a controller over your own adapter or policy bundle
/// (docs/build_modes.md): `ANIM_EXTERN_CONTROLLER(my_adapter, my_policies);` in a header the
/// users of that controller include, `ANIM_INSTANTIATE_CONTROLLER(my_adapter, my_policies);` in
/// exactly one unit. The arguments are the controller's template arguments; use them at
/// namespace scope.
#define ANIM_EXTERN_CONTROLLER(...) extern template class ::anim::basic_animation_controller<__VA_ARGS__>
#define ANIM_INSTANTIATE_CONTROLLER(...) template class ::anim::basic_animation_controller<__VA_ARGS__>
