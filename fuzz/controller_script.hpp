#pragma once
// Reads bytes as a script of controller, resource and scene operations with arbitrary
// floats (NaN, +-inf, +-3e38 and raw bit patterns) and checks the controller's invariants
// after every operation (docs/fuzzing.md). Shared by the libFuzzer target
// (fuzz/controller_fuzz.cpp) and the doctest property test (tests/controller_property_test.cpp).

#include <anim/anim.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace anim_fuzz {

/// Consumes the input; past its end every read returns zeros.
class byte_reader {
public:
    byte_reader(const std::uint8_t* data, std::size_t size) noexcept : data_(data), size_(size) {}

    bool done() const noexcept { return pos_ >= size_; }
    std::uint8_t byte() noexcept { return pos_ < size_ ? data_[pos_++] : 0; }
    bool flag() noexcept { return (byte() & 1) != 0; }
    std::size_t below(std::size_t n) noexcept { return n == 0 ? 0 : byte() % n; }

    /// A float: one of the values that break arithmetic, a small ordinary value, or raw bits.
    float real() noexcept {
        static constexpr float inf = std::numeric_limits<float>::infinity();
        static const float special[] = {std::numeric_limits<float>::quiet_NaN(),
                                        inf,
                                        -inf,
                                        3e38f,
                                        -3e38f,
                                        std::numeric_limits<float>::max(),
                                        -std::numeric_limits<float>::max(),
                                        0.0f,
                                        -0.0f,
                                        1.0f,
                                        -1.0f,
                                        0.5f,
                                        0.1f,
                                        1e-38f,
                                        -1e-38f,
                                        1e-45f,
                                        2.0f,
                                        1.0f / 60.0f,
                                        1e9f,
                                        -1e9f,
                                        1e-6f,
                                        0.999999f,
                                        1.000001f,
                                        1e4f};
        const std::uint8_t sel = byte();
        constexpr std::size_t count = sizeof(special) / sizeof(special[0]);
        if (sel < count) return special[sel];
        if (sel < 200) return (static_cast<float>(byte()) - 128.0f) / 32.0f;  // [-4, 4) in 1/32 steps
        std::uint32_t bits = 0;
        for (int i = 0; i < 4; ++i) bits = (bits << 8) | byte();
        float f;
        std::memcpy(&f, &bits, sizeof f);
        return f;
    }

private:
    const std::uint8_t* data_;
    std::size_t size_;
    std::size_t pos_ = 0;
};

class controller_script {
public:
    using controller_type = anim::animation_controller;
    static constexpr std::size_t animation_count = 3;
    static constexpr std::size_t max_instances = 48;  // keeps every step cheap

    controller_script() {
        actor_ = &scene_.root().create_child("Actor");
        auto& hips = actor_->create_child("Hips");
        auto& spine = hips.create_child("Spine");
        actor_->create_child("Prop").create_child("Hips");  // a second "Hips", found later
        actor_->add_animated_model().set_bones({&hips, &spine});
        controller_ = std::make_unique<controller_type>(scene_, *actor_);
        receiver_ = std::make_unique<controller_type>(receiver_scene_, receiver_scene_.root().create_child("Actor"));
        for (std::size_t i = 0; i < animation_count; ++i) {
            auto a = std::make_shared<anim::animation>("anim" + std::to_string(i));
            (void)a->set_length(1.0f + static_cast<float>(i));
            a->add_transform_track("");
            a->add_transform_track("Hips");
            a->add_transform_track("Prop", anim::channel::position | anim::channel::scale);
            (void)a->add_transform_track("Spine").add_key({0.0f, {0, 1, 0}, anim::identity_rotation(), {1, 1, 1}});
            (void)a->add_variant_track<float>("@/Variables/F");
            (void)a->add_variant_track<glm::vec3>("@/Variables/V");
            (void)a->add_variant_track<glm::quat>("Prop/@/Rotation");
            (void)a->add_variant_track<int>("@/Variables/I");
            (void)a->add_trigger(0.5f, std::string("half"));
            // Renames from tracks: the prop's label, and (one clip) the actor's own name.
            if (auto label = a->add_variant_track<std::string>("Prop/@/Name", anim::interpolation::step)) {
                (void)label->add_key(0.0f, std::string("Prop"));
                (void)label->add_key(0.5f, std::string("Prop (busy)"));
            }
            if (i == 0)
                if (auto name = a->add_variant_track<std::string>("@/Name", anim::interpolation::step))
                    (void)name->add_key(0.25f, std::string("Actor (running)"));
            animations_.push_back(std::move(a));
        }
    }

    controller_type& controller() noexcept { return *controller_; }

    /// Runs one operation read from `in`. Returns an empty string while every invariant
    /// holds, else a description of the first one broken.
    std::string step(byte_reader& in) {
        const std::uint8_t op = in.byte();
        last_op_ = op % 41;
        broken_.clear();
        try {
            run(last_op_, in);
        } catch (const std::runtime_error&) {
            // Thrown by a "throwing" callback on purpose; the controller must stay consistent.
        }
        if (!broken_.empty()) return broken_;
        std::string why;
        check_node(receiver_scene_.root(), why);
        if (!why.empty()) return "receiver: " + why;
        if (why = check_instances(*receiver_, "receiver: "); !why.empty()) return why;
        return check();
    }

    std::uint8_t last_op() const noexcept { return last_op_; }

    /// Every invariant: finite, unit-rotation scene; finite weights; time in range; unique
    /// instance indices; consistent counts and lookups.
    std::string check() const {
        std::string why;
        check_node(scene_.root(), why);
        if (!why.empty()) return why;
        if (why = check_instances(*controller_, ""); !why.empty()) return why;
        const auto& c = *controller_;
        const std::size_t n = c.get_num_animations();
        for (const auto& a : animations_) {
            std::size_t last = anim::npos;
            for (std::size_t i = 0; i < n; ++i)
                if (c.get_animation_parameters(i).animation() == a) last = i;
            if (c.find_last_animation(a) != last) return "find_last_animation disagrees with the list";
            if (c.is_playing(a) != (last != anim::npos)) return "is_playing disagrees with the list";
        }
        return {};
    }

private:
    /// Per-instance invariants of `c`, for the controller and the receiver of its lists.
    static std::string check_instances(const controller_type& c, const std::string& who) {
        const std::size_t n = c.get_num_animations();
        if (c.get_animation_parameters(n).has_value()) return who + "get_animation_parameters(n) has a value";
        std::set<std::pair<const anim::animation*, std::size_t>> indices;
        for (std::size_t i = 0; i < n; ++i) {
            const auto p = c.get_animation_parameters(i);
            if (!p.has_value() || !p.animation()) return who + "instance " + std::to_string(i) + " has no parameters";
            if (!std::isfinite(p.weight) || !std::isfinite(p.target_weight) || !std::isfinite(p.target_weight_delay))
                return who + "instance " + std::to_string(i) + " has a non-finite weight";
            if (!(p.target_weight_delay >= 0.0f)) return who + "negative weight delay";
            const double t = p.get_time_precise();
            if (!std::isfinite(t) || t < p.time_min() || t > p.time_max())
                return who + "instance " + std::to_string(i) + " time " + std::to_string(t) + " outside [" +
                       std::to_string(p.time_min()) + ", " + std::to_string(p.time_max()) + "]";
            if (!indices.insert({p.animation().get(), p.instance_index}).second)
                return who + "instance index " + std::to_string(p.instance_index) + " used twice";
        }
        return {};
    }

    static bool unit(const glm::quat& q) {
        return anim::is_finite(q) && std::abs(std::sqrt(glm::dot(q, q)) - 1.0f) < 1e-3f;
    }

    void check_node(const anim::scene_node& node, std::string& why) const {
        if (!why.empty()) return;
        const auto& t = node.local_transform();
        if (!anim::is_finite(t.position) || !anim::is_finite(t.scale))
            why = "node '" + node.name() + "' has a non-finite position or scale";
        else if (!unit(t.rotation))
            why = "node '" + node.name() + "' has a rotation that is not unit length";
        for (const auto& [name, value] : node.variables()) {
            if (const auto* f = std::get_if<float>(&value); f && !std::isfinite(*f))
                why = "variable " + name + " not finite";
            if (const auto* v = std::get_if<glm::vec3>(&value); v && !anim::is_finite(*v))
                why = "variable " + name + " not finite";
            if (const auto* q = std::get_if<glm::quat>(&value); q && !unit(*q)) why = "variable " + name + " not unit";
        }
        for (const auto& child : node.children()) check_node(child, why);
    }

    std::shared_ptr<anim::animation>& pick_animation(byte_reader& in) { return animations_[in.below(animation_count)]; }

    anim::animation_parameters read_parameters(byte_reader& in) {
        anim::animation_parameters p(pick_animation(in));
        const std::uint8_t bits = in.byte();
        p.set_looped((bits & 1) != 0).set_layer(static_cast<unsigned>(in.below(4))).set_additive((bits & 2) != 0);
        if (bits & 4) p.set_time_range(in.real(), in.real());
        if (bits & 8) p.set_time(in.real());
        if (bits & 16) p.set_speed(in.real());
        if (bits & 32) p.set_weight(in.real());
        if (bits & 64) {
            p.target_weight = in.real();
            p.target_weight_delay = in.real();
        }
        if (bits & 128) p.set_auto_fade_out(in.real());
        const std::uint8_t more = in.byte();
        static const char* bones[] = {"", "", "Hips", "Spine", "Missing", "Prop"};
        p.set_start_bone(bones[more % 6]);
        p.set_keep_on_completion((more & 8) != 0).set_keep_on_zero_weight((more & 16) != 0);
        return p;
    }

    glm::quat read_quat(byte_reader& in) {
        if (in.flag()) return glm::angleAxis(in.real(), glm::vec3(0, 0, 1));
        return {in.real(), in.real(), in.real(), in.real()};
    }
    glm::vec3 read_vec3(byte_reader& in) { return {in.real(), in.real(), in.real()}; }

    void install_trigger_callback(std::uint8_t mode, float dt) {
        auto& c = *controller_;
        switch (mode % 6) {
        case 0: c.set_trigger_callback(nullptr); break;
        case 1: c.set_trigger_callback([](auto&, const auto& e) { (void)e.trigger->time; }); break;
        case 2: c.set_trigger_callback([dt](auto& self, const auto&) { (void)self.update(dt); }); break;
        case 3:
            c.set_trigger_callback([this](auto& self, const auto& e) {
                (void)self.play_new(anim::animation_parameters(e.animation ? animations_[0] : animations_[1]), 0.1f);
                self.set_trigger_callback(nullptr);
            });
            break;
        case 4:
            // Bounded: a callback adding a trigger per trigger fired doubles the list on
            // every full loop, which exhausts memory however careful the controller is.
            c.set_trigger_callback([this](auto&, const auto&) {
                if (animations_[0]->triggers().size() < 64)
                    (void)animations_[0]->add_trigger(0.25f, std::string("added"));
            });
            break;
        default: c.set_trigger_callback([](auto&, const auto&) { throw std::runtime_error("trigger callback"); });
        }
    }

    void install_error_callback(std::uint8_t mode) {
        auto& c = *controller_;
        error_callback_changes_ = mode % 5 >= 2;
        switch (mode % 5) {
        case 0: c.set_error_callback(nullptr); break;
        case 1: c.set_error_callback([](const anim::status& s) { (void)s.message().size(); }); break;
        case 2:
            c.set_error_callback([this](const anim::status&) {
                if (controller_->get_num_animations() < max_instances)
                    (void)controller_->play_new(anim::animation_parameters(animations_[2]));
            });
            break;
        case 3: c.set_error_callback([this](const anim::status&) { (void)controller_->update(0.1f); }); break;
        default: c.set_error_callback([](const anim::status&) { throw std::runtime_error("error callback"); });
        }
    }

    void run(std::uint8_t op, byte_reader& in) {
        auto& c = *controller_;
        const bool room = c.get_num_animations() < max_instances;
        switch (op) {
        case 0:
            if (room) (void)c.add_animation(read_parameters(in));
            break;
        case 1:
            if (room) (void)c.play_new(read_parameters(in), in.real());
            break;
        case 2:
            if (room) (void)c.play_new_exclusive(read_parameters(in), in.real());
            break;
        case 3:
            if (room) (void)c.play_existing(read_parameters(in), in.real());
            break;
        case 4:
            if (room) (void)c.play_existing_exclusive(read_parameters(in), in.real());
            break;
        case 5:
        case 6:
        case 7: (void)c.update(in.real()); break;
        case 8: (void)c.remove_animation(in.below(c.get_num_animations() + 2)); break;
        case 9: {
            const std::size_t i = in.below(c.get_num_animations() + 1);
            auto found = c.get_animation_parameters(i);
            anim::animation_parameters p = found.has_value() ? found.value() : read_parameters(in);
            const std::uint8_t what = in.byte();
            if (what & 1) p.layer = static_cast<unsigned>(in.below(4));
            if (what & 2) p.set_time(in.real());
            if (what & 4) p.weight = in.real();
            if (what & 8) p.speed = in.real();
            if (what & 16) p.set_additive(!(p.blend_mode == anim::blend_mode::additive));
            if (what & 32) p.instance_index = in.below(3);
            if (what & 64) p.set_start_bone(in.flag() ? "Hips" : "");
            (void)c.update_animation(i, p);
            break;
        }
        case 10: (void)c.fade(pick_animation(in), in.real(), in.real()); break;
        case 11: (void)c.stop(pick_animation(in), in.real()); break;
        case 12: (void)c.stop_layer(static_cast<unsigned>(in.below(4)), in.real()); break;
        case 13:
            (void)c.stop_layer_except(static_cast<unsigned>(in.below(4)), in.below(c.get_num_animations() + 2),
                                      in.real());
            break;
        case 14: (void)c.stop_all(in.real()); break;
        case 15: (void)c.update_animation_time(pick_animation(in), in.real()); break;
        case 16: (void)c.update_animation_weight(pick_animation(in), in.real(), in.real()); break;
        case 17: (void)c.update_animation_speed(pick_animation(in), in.real()); break;
        case 18: (void)c.apply(); break;
        case 19: c.evaluate_bones(); break;
        case 20: {  // resource: a transform key, sometimes with tangents
            auto& a = *pick_animation(in);
            auto& track = a.add_transform_track(a.transform_tracks()[in.below(a.transform_tracks().size())].name());
            const anim::transform_key k{in.real(), read_vec3(in), read_quat(in), read_vec3(in)};
            if (in.flag()) {
                anim::transform_tangents t;
                t.in_position = read_vec3(in);
                t.out_position = read_vec3(in);
                t.in_rotation = read_quat(in);
                t.out_rotation = read_quat(in);
                (void)track.add_key(k, t);
            } else {
                (void)track.add_key(k);
            }
            break;
        }
        case 21: {  // resource: a variant key
            auto& a = *pick_animation(in);
            const auto& chosen = a.variant_tracks()[in.below(a.variant_tracks().size())];
            auto& track = **a.add_variant_track(chosen.name(), chosen.type_index());
            const float time = in.real();
            switch (track.type_index()) {
            case anim::default_value_types::index_of<float>: (void)track.add_key(time, in.real()); break;
            case anim::default_value_types::index_of<glm::vec3>: (void)track.add_key(time, read_vec3(in)); break;
            case anim::default_value_types::index_of<glm::quat>: (void)track.add_key(time, read_quat(in)); break;
            default: (void)track.add_key(time, static_cast<int>(in.byte()) - 128); break;
            }
            break;
        }
        case 22: (void)pick_animation(in)->add_trigger(in.real(), std::string("t")); break;
        case 23: (void)pick_animation(in)->set_length(in.real()); break;
        case 24: {  // resource: interpolation and weights
            auto& a = *pick_animation(in);
            auto& track = a.add_transform_track(a.transform_tracks()[in.below(a.transform_tracks().size())].name());
            track.set_interpolation(static_cast<anim::interpolation>(in.below(4)));
            (void)track.set_tension(in.real());
            (void)track.set_weight(anim::channel::all, in.real());
            const auto& chosen = a.variant_tracks()[in.below(a.variant_tracks().size())];
            auto& vt = **a.add_variant_track(chosen.name(), chosen.type_index());
            vt.set_interpolation(static_cast<anim::interpolation>(in.below(4)));
            (void)vt.set_weight(in.real());
            break;
        }
        case 25: {  // scene: a new child somewhere below the actor
            if (!live_actor()) break;
            static const char* names[] = {"Hips", "Spine", "Prop", "Extra"};
            anim::scene_node* parent = actor_;
            if (in.flag() && parent->child_count() > 0) parent = &parent->child(in.below(parent->child_count()));
            if (scene_nodes_ < 64) parent->create_child(names[in.below(4)]), ++scene_nodes_;
            break;
        }
        case 26: {  // scene: remove a child of the actor, rarely the actor itself
            if (!live_actor()) break;
            const std::uint8_t which = in.byte();
            if (which == 255) {
                scene_.root().remove_child(*actor_);
                actor_ = nullptr;
            } else if (actor_->child_count() > 0) {
                actor_->remove_child(actor_->child(which % actor_->child_count()));
            }
            break;
        }
        case 27: install_trigger_callback(in.byte(), in.real()); break;
        case 28: install_error_callback(in.byte()); break;
        case 30: replace_from_list(in); break;
        case 31: snapshot_round_trip(in); break;
        case 32: rename_node(in); break;
        case 33: replicate(in); break;
        case 34: {  // scene: a rename by hand, of the actor or a node below it
            if (!live_actor()) break;
            static const char* names[] = {"Hips", "Spine", "Prop", "Actor", "Hips (running)", ""};
            anim::scene_node* n = actor_;
            while (n->child_count() > 0 && in.flag()) n = &n->child(in.below(n->child_count()));
            n->set_name(names[in.below(6)]);
            break;
        }
        case 35: {  // the controller moves (bindings, instances and callbacks go along)
            auto moved = std::make_unique<controller_type>(std::move(*controller_));
            controller_ = std::move(moved);
            break;
        }
        case 36: mask_op(in); break;
        case 37: root_motion(in); break;
        case 38: sync_op(in); break;
        case 39: ping_pong_op(in); break;
        case 40: blend_space_op(in); break;
        default: {  // a value written into the scene by the user: keeps "untouched" channels honest
            if (!live_actor()) break;
            actor_->set_position(glm::vec3(in.real() > 0.0f ? 1.0f : -1.0f));
            break;
        }
        }
    }

    /// Root motion (docs/root_motion.md): random settings are accepted or rejected with nothing
    /// changed; after an update the delta is finite with a unit rotation.
    void root_motion(byte_reader& in) {
        if (in.flag()) {
            controller_->clear_root_motion();
            return;
        }
        static const char* names[] = {"Hips", "Spine", "Prop", "Actor", "Nobody", ""};
        anim::root_motion_settings settings;
        settings.bone = names[in.below(6)];
        settings.mode = static_cast<anim::root_motion_mode>(in.byte() & 0x1f);
        settings.keep_root_in_place = in.flag();
        settings.up = glm::vec3(in.real(), in.real(), in.real());
        const bool was_on = controller_->has_root_motion();
        const std::string old_bone = controller_->get_root_motion_settings().bone;
        if (!controller_->set_root_motion(settings)) {
            if (controller_->has_root_motion() != was_on || controller_->get_root_motion_settings().bone != old_bone)
                broken_ = "a rejected set_root_motion changed the settings";
            return;
        }
        if (!controller_->update(std::abs(in.real()) * 0.05f)) return;
        const anim::root_motion_delta& d = controller_->root_motion();
        if (!anim::is_finite(d.translation) || !anim::is_finite(d.rotation) ||
            std::abs(glm::dot(d.rotation, d.rotation) - 1.0f) > 1e-3f)
            broken_ = "root motion delta is not finite or its rotation not unit";
    }

    /// Sync groups (docs/sync.md): membership, leader pins with any index, markers on the clips.
    void sync_op(byte_reader& in) {
        static const char* groups[] = {"", "a", "b", "locomotion"};
        static const char* markers[] = {"left", "right", ""};
        auto& c = *controller_;
        const std::size_t n = c.get_num_animations();
        switch (in.below(4)) {
        case 0: {  // join or leave a group
            if (n == 0) break;
            const std::size_t i = in.below(n);
            auto p = *c.get_animation_parameters(i);
            if (c.update_animation(i, p.set_sync_group(groups[in.below(4)])) &&
                c.get_animation_parameters(i)->sync_group != p.sync_group)
                broken_ = "update_animation did not store the sync group";
            break;
        }
        case 1: {  // pin a leader: any index, any group
            const char* group = groups[in.below(4)];
            const std::size_t i = in.below(n + 2);
            const anim::status s = c.set_sync_leader(group, i);
            if (i >= n && s) broken_ = "set_sync_leader took an index past the list";
            if (i >= n && !s && s.code() != anim::errc::out_of_range)
                broken_ = "set_sync_leader past the list: not out_of_range";
            if (s && c.get_animation_parameters(i)->sync_group != group)
                broken_ = "set_sync_leader pinned an instance of another group";
            break;
        }
        case 2: (void)c.clear_sync_leader(groups[in.below(4)]); break;
        default: {  // a marker on one of the script's clips, at most 8 each
            auto& a = pick_animation(in);
            if (a->sync_markers().size() >= 8) break;
            const std::size_t before = a->sync_markers().size();
            const float t = in.real();
            const bool valid = std::isfinite(t) && t >= 0.0f && t <= a->length();
            const char* name = markers[in.below(3)];
            const anim::status s = a->add_sync_marker(name, t);
            if (s.ok() != (valid && *name != '\0')) broken_ = "add_sync_marker accepted a bad or refused a good marker";
            if (a->sync_markers().size() != before + (s ? 1u : 0u))
                broken_ = "add_sync_marker changed the count wrongly";
            break;
        }
        }
        if (!broken_.empty()) return;
        if (!c.update(std::abs(in.real()) * 0.05f)) return;
        for (const char* g : groups) {
            const std::size_t leader = c.get_sync_leader(g);
            if (leader != anim::npos &&
                (leader >= c.get_num_animations() || c.get_animation_parameters(leader)->sync_group != g))
                broken_ = std::string("get_sync_leader of '").append(g).append("' is not a member");
        }
    }

    /// Ping-pong on or off on an instance; set_ping_pong clears the direction (docs/sync.md).
    void ping_pong_op(byte_reader& in) {
        auto& c = *controller_;
        const std::size_t n = c.get_num_animations();
        if (n == 0) return;
        const std::size_t i = in.below(n);
        auto p = *c.get_animation_parameters(i);
        const bool on = in.flag();
        if (in.flag()) p.set_looped();
        if (!c.update_animation(i, p.set_ping_pong(on))) return;
        const auto q = c.get_animation_parameters(i);
        if (q->ping_pong != on || q->ping_pong_reversed) broken_ = "set_ping_pong was not stored as given";
    }

    /// A blend space (1D or 2D) on the script's clips, started, moved or stopped; its weights
    /// must stay finite and sum to 1 (docs/blend_spaces.md).
    void blend_space_op(byte_reader& in) {
        auto& c = *controller_;
        const bool plane = in.flag();
        if (plane) {
            if (plane_.size() == 0)
                (void)plane_.set_samples(
                    {{animations_[0], {0, 0}}, {animations_[1], {0, 1}}, {animations_[2], {1, 0}}});
        } else if (line_.size() == 0) {
            (void)line_.set_samples({{animations_[0], 0.0f}, {animations_[1], 1.0f}, {animations_[2], 2.5f}});
        }
        const float x = in.real(), y = in.real(), fade = std::abs(in.real()) * 0.1f;
        unsigned layer = 0;
        anim::status s;
        switch (in.below(4)) {
        case 0:
            if (c.get_num_animations() + 3 > max_instances) break;  // keeps every step cheap
            layer = static_cast<unsigned>(in.below(3));
            s = plane ? plane_.start(c, {x, y}, layer, fade) : line_.start(c, x, layer, fade);
            break;
        case 1: s = plane ? plane_.stop(c, fade) : line_.stop(c, fade); break;
        case 2: s = plane ? plane_.set_playback_rate(x) : line_.set_playback_rate(x); break;
        default: s = plane ? plane_.set_parameter(c, {x, y}, fade) : line_.set_parameter(c, x, fade); break;
        }
        const auto weights = plane ? plane_.weights() : line_.weights();
        float sum = 0.0f;
        for (float w : weights) {
            if (!std::isfinite(w) || w < 0.0f) broken_ = "a blend weight is not finite or negative";
            sum += w;
        }
        if ((plane ? plane_.started() : line_.started()) && std::abs(sum - 1.0f) > 1e-4f)
            broken_ = "the blend weights of a started blend space do not sum to 1";
        (void)s;
        (void)c.update(std::abs(in.real()) * 0.05f);
    }

    /// An instance index as a peer might send one: small, near or past the accepted limit.
    static std::size_t read_instance_index(byte_reader& in) {
        constexpr std::size_t limit = anim::detail::max_replicated_instance_index;
        switch (in.below(4)) {
        case 0: return in.below(4);
        case 1: return limit - in.below(8);
        case 2: return limit + 1 + in.below(2);
        default: {
            const std::size_t high = in.byte();
            return (high << 12) | in.byte();
        }
        }
    }

    /// A replication list made from the controller's own state, edited: entries removed,
    /// repeated, retargeted, moved to other instance indices, new ones added; then merged back
    /// with arbitrary elapsed and fade times, sometimes for a few layers only. Invalid lists
    /// must be rejected with nothing changed.
    void replace_from_list(byte_reader& in) {
        auto& c = *controller_;
        std::vector<anim::animation_parameters> list = c.get_all_animation_parameters();
        const std::size_t edits = in.below(6);
        for (std::size_t k = 0; k < edits; ++k) {
            const std::size_t i = in.below(list.size() + 1);
            switch (in.below(6)) {
            case 0:  // removal
                if (i < list.size()) list.erase(list.begin() + static_cast<std::ptrdiff_t>(i));
                break;
            case 1:  // repeated identity (rejected) or a copy under another index
                if (i < list.size()) {
                    list.push_back(list[i]);
                    if (in.flag()) list.back().instance_index = read_instance_index(in);
                }
                break;
            case 2:
                if (i < list.size()) list[i].instance_index = read_instance_index(in);
                break;
            case 3:
                if (i < list.size()) {
                    list[i].target_weight = in.real();
                    list[i].target_weight_delay = in.real();
                }
                break;
            case 4:
                if (i < list.size()) {
                    list[i].set_time(in.real());
                    list[i].set_speed(in.real()).set_layer(static_cast<unsigned>(in.below(4)));
                }
                break;
            default:
                if (list.size() < max_instances) {
                    list.push_back(read_parameters(in));
                    list.back().instance_index = read_instance_index(in);
                }
                break;
            }
        }
        const float elapsed = in.real(), fade = in.real();
        const auto before = c.get_all_animation_parameters();
        anim::status s;
        if (in.flag()) {
            const unsigned layers[] = {static_cast<unsigned>(in.below(4)), static_cast<unsigned>(in.below(4))};
            s = c.replace_animations(list, elapsed, fade, std::span<const unsigned>(layers, 1 + in.below(2)));
        } else {
            s = c.replace_animations(list, elapsed, fade);
        }
        if (!s) {
            if (s.message().rfind("replace_animations: ", 0) != 0 && s.message().rfind("animation controller", 0) != 0)
                broken_ = "replace_animations error does not name the call: " + s.message();
            else if (!error_callback_changes_ && !same_state(before, c.get_all_animation_parameters()))
                broken_ = "a rejected replace_animations changed the controller";
            return;
        }
        // Exact replacement: the list becomes the controller's state.
        if (elapsed == 0.0f && fade == 0.0f && c.get_num_animations() == list.size() &&
            !same_state(list, c.get_all_animation_parameters()))
            broken_ = "replace_animations(list, 0, 0) did not take the list as it is";
    }

    static bool same_state(const std::vector<anim::animation_parameters>& a,
                           const std::vector<anim::animation_parameters>& b) {
        if (a.size() != b.size()) return false;
        for (std::size_t i = 0; i < a.size(); ++i)
            if (!anim::identical(a[i], b[i])) return false;
        return true;
    }

    std::shared_ptr<const anim::animation> resolve(const std::string& name) const {
        for (const auto& a : animations_)
            if (a->name() == name) return a;
        return nullptr;
    }

    /// Saves the controller in either form, loads it into the receiver (which must then hold
    /// exactly the saved state), then loads a damaged copy: rejected with nothing changed, or
    /// accepted as a valid state.
    static std::string text_of(const controller_type& c) {
        const auto text = anim::save_snapshot(c, anim::snapshot_format::text);
        return text ? *text : text.error().message();
    }
    void snapshot_round_trip(byte_reader& in) {
        const auto format = in.flag() ? anim::snapshot_format::text : anim::snapshot_format::binary;
        const auto saved = anim::save_snapshot(*controller_, format);
        const auto state = controller_->get_all_animation_parameters();
        // A shortened playing animation leaves its instances with a range that no longer
        // validates: the writer refuses those (see replicate below).
        const bool valid = std::all_of(state.begin(), state.end(), [](const auto& p) { return p.validate().ok(); });
        if (!saved && valid) {
            broken_ = "save_snapshot refused the controller's own state: " + saved.error().message();
            return;
        }
        if (saved && !valid) {
            broken_ = "save_snapshot wrote parameters that do not validate";
            return;
        }
        if (!saved) return;
        const auto resolver = [this](const std::string& name) { return resolve(name); };
        const anim::status loaded = anim::load_snapshot(*receiver_, *saved, resolver);
        if (!loaded) {
            // The one refusal allowed: a root-motion bone the receiver's scene lacks (its node
            // was renamed or removed on the sender's side, or never existed on this one).
            if (controller_->has_root_motion() && loaded.message().rfind("set_root_motion: bone '", 0) == 0) return;
            broken_ = "load_snapshot refused what save_snapshot wrote: " + loaded.message();
            return;
        }
        if (!same_state(controller_->get_all_animation_parameters(), receiver_->get_all_animation_parameters())) {
            broken_ = "a loaded snapshot differs from the saved state";
            return;
        }
        if (!(anim::controller_state_of(*controller_) == anim::controller_state_of(*receiver_))) {
            broken_ = "a loaded snapshot differs from the saved controller state (masks, root motion, leaders): " +
                      text_of(*controller_) + " vs " + text_of(*receiver_);
            return;
        }
        std::string damaged = *saved;
        const std::size_t damage = in.below(4);
        for (std::size_t k = 0; k < damage && !damaged.empty(); ++k) {
            const std::size_t high = in.byte();
            const std::size_t at = ((high << 8) | in.byte()) % damaged.size();
            if (in.flag())
                damaged[at] = static_cast<char>(in.byte());
            else
                damaged.resize(at);  // a cut
        }
        const auto before = receiver_->get_all_animation_parameters();
        const anim::status s = anim::load_snapshot(*receiver_, damaged, resolver);
        if (!s) {
            if (!same_state(before, receiver_->get_all_animation_parameters()))
                broken_ = "a rejected snapshot changed the controller";
            else if (receiver_->last_error().message() != s.message())
                broken_ = "a rejected snapshot was not reported through last_error()";
        }
    }

    /// Renames a node below (or, rarely, at) the actor, in the sender's scene, to a name
    /// tracks use or to a new one.
    void rename_node(byte_reader& in) {
        if (!live_actor()) return;
        static const char* names[] = {"Hips", "Spine", "Prop", "Extra", "Actor", ""};
        anim::scene_node* node = actor_;
        for (std::size_t depth = in.below(4); depth > 0 && node->child_count() > 0; --depth)
            node = &node->child(in.below(node->child_count()));
        node->set_name(names[in.below(6)]);
    }

    /// Sends the controller's state to the receiver as a network would: exact with elapsed
    /// and fade 0 (the lists must then be identical), or caught up and faded.
    void replicate(byte_reader& in) {
        const auto state = controller_->get_all_animation_parameters();
        const bool exact = in.flag();
        const float elapsed = exact ? 0.0f : in.real(), fade = exact ? 0.0f : in.real();
        // The script may shorten a playing animation: its instances keep their old time range,
        // which no longer validates (docs/parameters.md, "Validation"), and the receiver must
        // refuse such a list without changing.
        const bool valid = std::all_of(state.begin(), state.end(), [](const auto& p) { return p.validate().ok(); });
        const auto before = receiver_->get_all_animation_parameters();
        const anim::status s = receiver_->replace_animations(state, elapsed, fade);
        if (!valid && s) broken_ = "the receiver took a list with invalid parameters";
        if (!valid && !same_state(before, receiver_->get_all_animation_parameters()))
            broken_ = "a refused list changed the receiver";
        if (valid && exact && !s) broken_ = "the receiver refused the sender's own state: " + s.message();
        if (exact && s && !same_state(state, receiver_->get_all_animation_parameters()))
            broken_ = "an exact replication differs from the sender";
        if (in.flag()) (void)receiver_->update(in.real());
    }

    /// Bone masks (docs/masks.md): a mask of arbitrary weights and names (some unknown, some
    /// empty) set on an instance or a layer, or cleared. An invalid mask must be rejected with
    /// nothing changed; a valid one taken as given.
    void mask_op(byte_reader& in) {
        static const char* names[] = {"Hips", "Spine", "Prop", "Tail", "", "Actor"};
        anim::bone_mask mask(in.flag() ? in.real() : (in.flag() ? 1.0f : 0.0f));
        for (std::size_t k = in.below(4); k > 0; --k) {
            const char* name = names[in.below(6)];
            const float w = in.flag() ? in.real() : 0.5f;
            if (in.flag())
                mask.set_subtree(name, w);
            else
                mask.set(name, w);
        }
        const bool valid = mask.validate().ok();
        auto& c = *controller_;
        switch (in.below(4)) {
        case 0: {  // an instance's own mask
            const std::size_t n = c.get_num_animations();
            if (n == 0) break;
            const std::size_t i = in.below(n);
            const auto before = c.get_all_animation_parameters();
            auto p = *c.get_animation_parameters(i);
            const bool others_valid = p.validate().ok();
            const anim::status s = c.update_animation(i, p.set_mask(mask));
            if (!valid && s) broken_ = "update_animation took an invalid mask";
            if (!s && !error_callback_changes_ && !same_state(before, c.get_all_animation_parameters()))
                broken_ = "a refused mask changed the instances";
            if (valid && others_valid && !s) broken_ = "update_animation refused a valid mask: " + s.message();
            break;
        }
        case 1: {  // an instance's mask cleared
            const std::size_t n = c.get_num_animations();
            if (n == 0) break;
            auto p = *c.get_animation_parameters(in.below(n));
            (void)c.update_animation(in.below(n), p.clear_mask());
            break;
        }
        case 2: {  // a layer mask
            const unsigned layer = static_cast<unsigned>(in.below(3));
            const anim::bone_mask* old = c.layer_mask(layer);
            const anim::bone_mask before = old ? *old : anim::bone_mask();
            const bool had = old != nullptr;
            const anim::status s = c.set_layer_mask(layer, mask);
            if (valid != s.ok()) broken_ = "set_layer_mask: valid mask " + std::string(valid ? "refused" : "taken");
            if (!s && (had != (c.layer_mask(layer) != nullptr) || (had && !(*c.layer_mask(layer) == before))))
                broken_ = "a refused layer mask changed the layer's mask";
            if (s && !(*c.layer_mask(layer) == mask)) broken_ = "set_layer_mask stored another mask";
            break;
        }
        default: c.clear_layer_mask(static_cast<unsigned>(in.below(3))); break;
        }
    }

    bool live_actor() const { return actor_ != nullptr; }

    anim::scene scene_;
    anim::scene_node* actor_ = nullptr;
    std::size_t scene_nodes_ = 0;
    std::vector<std::shared_ptr<anim::animation>> animations_;
    std::unique_ptr<controller_type> controller_;
    anim::scene receiver_scene_;
    std::unique_ptr<controller_type> receiver_;             ///< gets the controller's lists and snapshots
    std::string broken_;                                    ///< an invariant an operation itself found broken
    anim::blend_space_1d<controller_type> line_{"line"};    ///< operation 40
    anim::blend_space_2d<controller_type> plane_{"plane"};  ///< operation 40
    bool error_callback_changes_ = false;                   ///< the error callback plays, updates or throws
    std::uint8_t last_op_ = 0;
};

}  // namespace anim_fuzz
