#pragma once
// The animation controller: schedules, fades, layers and blends animation instances on the
// sub-tree of one scene node (SPEC §3–§5). It is a template over a scene adapter (how to talk
// to the scene graph) and a policy bundle (scheduling, fading, blending, bone evaluation).
//
// Errors never throw: calls that can fail return a status, npos or false, remember the
// status in last_error() and pass it to the error callback if one is set.

#include <anim/controller/animation_ref.hpp>
#include <anim/controller/binding.hpp>
#include <anim/core/status.hpp>
#include <anim/parameters/animation_parameters.hpp>
#include <anim/parameters/parameters_lookup.hpp>
#include <anim/policies/default_policies.hpp>
#include <anim/policies/policy_concepts.hpp>
#include <anim/resource/animation.hpp>
#include <anim/scene/scene_adapter.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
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
        animation_ptr animation;        ///< keeps the payload alive even if the instance is gone
        std::size_t instance_index = 0; ///< the instance's instance_index (not its list position)
        const trigger_type* trigger = nullptr;
    };
    using trigger_callback = std::function<void(basic_animation_controller&, const trigger_event&)>;
    using error_callback = std::function<void(const status&)>;

    static constexpr std::size_t npos = anim::npos;

    /// Animates `node` and its descendants through `adapter`.
    basic_animation_controller(Adapter adapter, node_handle node) : adapter_(std::move(adapter)), node_(node) {}

    /// Convenience for adapters built from a scene object: `controller(scene, node)`.
    template <class Scene, class Node>
        requires(std::constructible_from<Adapter, Scene&> && std::convertible_to<Node*, node_handle>)
    basic_animation_controller(Scene& scene, Node& node) : adapter_(scene), node_(&node) {}
    /// Same, with the node given as a handle: `controller(scene, &node)`.
    template <class Scene>
        requires(std::constructible_from<Adapter, Scene&> && !std::same_as<std::remove_cv_t<Scene>, Adapter>)
    basic_animation_controller(Scene& scene, node_handle node) : adapter_(scene), node_(node) {}

    basic_animation_controller(const basic_animation_controller&) = delete;
    basic_animation_controller& operator=(const basic_animation_controller&) = delete;

    Adapter& adapter() noexcept { return adapter_; }
    node_handle node() const noexcept { return node_; }

    void set_trigger_callback(trigger_callback callback) { on_trigger_ = std::move(callback); }
    void set_error_callback(error_callback callback) { on_error_ = std::move(callback); }
    /// The status of the most recent failed call (ok if none failed yet).
    const status& last_error() const noexcept { return last_error_; }
    /// Track bindings that could not be resolved, each reported once (track name and reason).
    const std::vector<status>& binding_errors() const noexcept { return bindings_.errors(); }

    // --- low-level API -----------------------------------------------------------------

    std::size_t get_num_animations() const noexcept { return instances_.size(); }

    /// The parameters at list position `index`, or "none" (has_value() false, null
    /// animation) when out of range.
    parameters_lookup<parameters> get_animation_parameters(std::size_t index) const {
        if (index >= instances_.size()) return {};
        return parameters_lookup<parameters>(instances_[index].params);
    }

    /// Appends an instance; the controller assigns its instance index. Returns its position,
    /// or npos if the parameters are invalid.
    std::size_t add_animation(parameters p) {
        if (auto s = p.validate(); !s) return report_error(std::move(s)), npos;
        p.instance_index = free_instance_index(p.animation().get());
        instances_.emplace_back(std::move(p));  // bound lazily, on the next update or apply
        reserve_trigger_events();
        return instances_.size() - 1;
    }

    /// Replaces the parameters of instance `index`; animation and instance index must stay.
    status update_animation(std::size_t index, const parameters& p) {
        if (index >= instances_.size()) return fail(out_of_range("update_animation", index));
        auto& inst = instances_[index];
        if (p.animation() != inst.params.animation())
            return fail({errc::invalid_argument, "update_animation: instance " + std::to_string(index) +
                                                     " plays another animation; the animation cannot change"});
        if (p.instance_index != inst.params.instance_index)
            return fail({errc::invalid_argument, "update_animation: instance index of instance " + std::to_string(index) +
                                                     " is " + std::to_string(inst.params.instance_index) +
                                                     " and cannot change to " + std::to_string(p.instance_index)});
        if (auto s = p.validate(); !s) return fail(std::move(s));
        const bool rebind = p.start_bone != inst.params.start_bone || p.blend_mode != inst.params.blend_mode;
        inst.params = p;
        if (rebind) inst.bound = false;
        return {};
    }

    /// Removes instance `index` at once.
    status remove_animation(std::size_t index) {
        if (index >= instances_.size()) return fail(out_of_range("remove_animation", index));
        instances_.erase(instances_.begin() + static_cast<std::ptrdiff_t>(index));
        return {};
    }

    // --- medium-level API --------------------------------------------------------------

    /// Highest list position playing `animation`, or npos.
    std::size_t find_last_animation(ref animation) const noexcept {
        for (std::size_t i = instances_.size(); i-- > 0;)
            if (instances_[i].params.animation().get() == animation.get()) return i;
        return npos;
    }
    /// Highest list position playing `animation` in `layer`, or npos.
    std::size_t find_last_animation(ref animation, unsigned layer) const noexcept {
        for (std::size_t i = instances_.size(); i-- > 0;)
            if (instances_[i].params.animation().get() == animation.get() && instances_[i].params.layer == layer)
                return i;
        return npos;
    }
    parameters_lookup<parameters> get_last_animation_parameters(ref animation) const {
        return get_animation_parameters(find_last_animation(animation));
    }
    bool is_playing(ref animation) const noexcept { return find_last_animation(animation) != npos; }

    /// Appends a new instance; with fade > 0 it starts at weight 0 and reaches its target
    /// weight in `fade` seconds.
    std::size_t play_new(parameters p, float fade = 0.0f) {
        if (auto s = check_fade("play_new", fade); !s) return report_error(std::move(s)), npos;
        if (fade > 0.0f) {
            p.weight = 0.0f;
            p.target_weight_delay = fade;
        }
        return add_animation(std::move(p));
    }

    std::size_t play_new_exclusive(parameters p, float fade = 0.0f) {
        const unsigned layer = p.layer;
        const std::size_t index = play_new(std::move(p), fade);
        if (index != npos) stop_layer_except(layer, index, fade);
        return index;
    }

    /// Reuses the last instance of p's animation in p's layer (taking p's speed, its
    /// remove-on-zero-weight flag and fading to its target weight), or plays a new one.
    std::size_t play_existing(const parameters& p, float fade = 0.0f) {
        if (auto s = check_fade("play_existing", fade); !s) return report_error(std::move(s)), npos;
        if (auto s = p.validate(); !s) return report_error(std::move(s)), npos;
        const std::size_t index = find_last_animation(p.animation().get(), p.layer);
        if (index == npos) return play_new(p, fade);
        auto& existing = instances_[index].params;
        existing.speed = p.speed;
        existing.remove_on_zero_weight = p.remove_on_zero_weight;
        if (existing.target_weight != p.target_weight) {
            existing.target_weight = p.target_weight;
            existing.target_weight_delay = fade;
        }
        return index;
    }

    std::size_t play_existing_exclusive(const parameters& p, float fade = 0.0f) {
        const std::size_t index = play_existing(p, fade);
        if (index != npos) stop_layer_except(p.layer, index, fade);
        return index;
    }

    /// Fades the last instance of `animation` to `weight` over `time` seconds.
    bool fade(ref animation, float weight, float time) {
        if (!std::isfinite(weight)) return report_error({errc::non_finite, "fade: weight is not finite"}), false;
        if (auto s = check_fade("fade", time); !s) return report_error(std::move(s)), false;
        auto* p = last_params(animation);
        if (!p) return false;
        p->target_weight = weight;
        p->target_weight_delay = time;
        return true;
    }

    /// Fades out and removes the last instance of `animation`.
    bool stop(ref animation, float fade = 0.0f) {
        if (auto s = check_fade("stop", fade); !s) return report_error(std::move(s)), false;
        auto* p = last_params(animation);
        if (p) remove_delayed(*p, fade);
        return p != nullptr;
    }
    /// Fades out and removes every instance in `layer`; returns how many.
    std::size_t stop_layer(unsigned layer, float fade = 0.0f) { return stop_if("stop_layer", fade, [&](std::size_t i) { return instances_[i].params.layer == layer; }); }
    /// Like stop_layer but keeps the instance at list position `except`.
    std::size_t stop_layer_except(unsigned layer, std::size_t except, float fade = 0.0f) {
        return stop_if("stop_layer_except", fade,
                       [&](std::size_t i) { return i != except && instances_[i].params.layer == layer; });
    }
    std::size_t stop_all(float fade = 0.0f) {
        return stop_if("stop_all", fade, [](std::size_t) { return true; });
    }

    bool update_animation_time(ref animation, float time) {
        if (!std::isfinite(time)) return report_error({errc::non_finite, "update_animation_time: time is not finite"}), false;
        auto* p = last_params(animation);
        if (p) p->set_time(time);
        return p != nullptr;
    }
    /// fade == 0 sets weight and target at once; otherwise fades to `weight` over `fade` s.
    bool update_animation_weight(ref animation, float weight, float fade = 0.0f) {
        if (!std::isfinite(weight)) return report_error({errc::non_finite, "update_animation_weight: weight is not finite"}), false;
        if (auto s = check_fade("update_animation_weight", fade); !s) return report_error(std::move(s)), false;
        auto* p = last_params(animation);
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
    bool update_animation_speed(ref animation, float speed) {
        if (!std::isfinite(speed)) return report_error({errc::non_finite, "update_animation_speed: speed is not finite"}), false;
        auto* p = last_params(animation);
        if (p) p->speed = speed;
        return p != nullptr;
    }

    // --- update ----------------------------------------------------------------------------

    /// Advances every instance by dt seconds (SPEC §3), applies them to the scene (§5) and then
    /// reports crossed triggers. dt must be finite and >= 0; otherwise nothing changes.
    status update(float dt) {
        if (!std::isfinite(dt) || dt < 0.0f)
            return fail({errc::invalid_argument, "update: dt " + std::to_string(dt) + " must be finite and >= 0"});
        using scheduling = typename Policies::scheduling;
        using fading = typename Policies::fading;

        if (!firing_) pending_triggers_.clear();
        for (auto& inst : instances_) {
            parameters& p = inst.params;
            const time_step step = scheduling::advance(p, dt);
            fading::update_weight(p, dt);
            if (step.completed) fading::begin_auto_fade_out(p, step.overtime);
            if (step.moved) collect_triggers(p, step);
            const bool completed_removal = step.completed && p.remove_on_completion && p.auto_fade_out_time == 0.0f;
            const bool zero_weight_removal =
                p.remove_on_zero_weight && p.weight < zero_weight && p.target_weight < zero_weight;
            inst.remove = completed_removal || zero_weight_removal;
        }
        std::erase_if(instances_, [](const instance_type& inst) { return inst.remove; });
        scheduling::order(instances_, [](const instance_type& inst) { return inst.params.layer; });

        apply();

        // Callbacks may change the controller, even update it: they run from a second buffer,
        // and events of a nested update() are fired by this outer loop once it finishes.
        if (!firing_ && on_trigger_) {
            firing_ = true;
            while (!pending_triggers_.empty()) {
                firing_triggers_.swap(pending_triggers_);
                for (std::size_t k = 0; k < firing_triggers_.size(); ++k) on_trigger_(*this, firing_triggers_[k]);
                firing_triggers_.clear();
            }
            firing_ = false;
            reserve_trigger_events();
        }
        return {};
    }

    /// Applies the current state to the scene without advancing time.
    void apply() {
        const std::size_t known = bindings_.errors().size();
        bindings_.refresh(adapter_, node_, instances_);
        forward_binding_errors(known);
        bindings_.template apply_nodes<Policies>(adapter_, instances_);
        if constexpr (!Policies::defer_bone_evaluation) evaluate_bones();
    }

    /// Evaluates bone tracks into the skeleton's pose. Touches only this controller's
    /// instances and skeleton, so different controllers may run it concurrently.
    void evaluate_bones() { bindings_.template apply_bones<Policies>(adapter_, instances_); }

private:
    using instance_type = controller_instance<parameters>;
    using bindings_type = binding_table<Adapter>;
    static constexpr float zero_weight = 1e-4f;

    void report_error(status s) {
        last_error_ = std::move(s);
        if (on_error_) on_error_(last_error_);
    }
    status fail(status s) {
        report_error(s);
        return s;
    }
    static status out_of_range(const char* where, std::size_t index) {
        return {errc::out_of_range, std::string(where) + ": index " + std::to_string(index) + " is out of range"};
    }
    static status check_fade(const char* where, float fade) {
        if (!std::isfinite(fade)) return {errc::non_finite, std::string(where) + ": fade time is not finite"};
        if (fade < 0.0f) return {errc::invalid_argument, std::string(where) + ": fade time " + std::to_string(fade) + " is negative"};
        return {};
    }

    void forward_binding_errors(std::size_t from) {
        for (std::size_t i = from; i < bindings_.errors().size(); ++i) report_error(bindings_.errors()[i]);
    }

    parameters* last_params(ref animation) {
        const std::size_t index = find_last_animation(animation);
        return index == npos ? nullptr : &instances_[index].params;
    }

    /// Smallest non-negative integer not used by another instance of the same animation.
    std::size_t free_instance_index(const animation_type* animation) const {
        for (std::size_t candidate = 0;; ++candidate) {
            const bool used = std::any_of(instances_.begin(), instances_.end(), [&](const instance_type& inst) {
                return inst.params.animation().get() == animation && inst.params.instance_index == candidate;
            });
            if (!used) return candidate;
        }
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
        if (auto s = check_fade(where, fade); !s) return report_error(std::move(s)), 0;
        std::size_t count = 0;
        for (std::size_t i = 0; i < instances_.size(); ++i)
            if (pred(i)) remove_delayed(instances_[i].params, fade), ++count;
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

    void collect_triggers(const parameters& p, const time_step& step) {
        const auto& animation = p.animation();
        if (animation->triggers().empty()) return;
        detail::for_each_crossed(animation->triggers(), step.from, step.to, step.forward, step.wrapped,
                                 step.full_cycle, p.time_min(), p.time_max(), [&](const trigger_type& tr) {
                                     pending_triggers_.push_back({animation, p.instance_index, &tr});
                                 });
    }

    Adapter adapter_;
    node_handle node_;
    std::vector<instance_type> instances_;
    bindings_type bindings_;
    std::vector<trigger_event> pending_triggers_, firing_triggers_;
    bool firing_ = false;
    trigger_callback on_trigger_;
    error_callback on_error_;
    status last_error_;
};

}  // namespace anim
