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
        last_op_ = op % 32;
        try {
            run(last_op_, in);
        } catch (const std::runtime_error&) {
            // Thrown by a "throwing" callback on purpose; the controller must stay consistent.
        }
        return check();
    }

    std::uint8_t last_op() const noexcept { return last_op_; }

    /// Every invariant: finite, unit-rotation scene; finite weights; time in range; unique
    /// instance indices; consistent counts and lookups.
    std::string check() const {
        std::string why;
        check_node(scene_.root(), why);
        if (!why.empty()) return why;
        const auto& c = *controller_;
        const std::size_t n = c.get_num_animations();
        if (c.get_animation_parameters(n).has_value()) return "get_animation_parameters(n) has a value";
        std::set<std::pair<const anim::animation*, std::size_t>> indices;
        for (std::size_t i = 0; i < n; ++i) {
            const auto p = c.get_animation_parameters(i);
            if (!p.has_value() || !p.animation()) return "instance " + std::to_string(i) + " has no parameters";
            if (!std::isfinite(p.weight) || !std::isfinite(p.target_weight) || !std::isfinite(p.target_weight_delay))
                return "instance " + std::to_string(i) + " has a non-finite weight";
            if (!(p.target_weight_delay >= 0.0f)) return "negative weight delay";
            const double t = p.get_time_precise();
            if (!std::isfinite(t) || t < p.time_min() || t > p.time_max())
                return "instance " + std::to_string(i) + " time " + std::to_string(t) + " outside [" +
                       std::to_string(p.time_min()) + ", " + std::to_string(p.time_max()) + "]";
            if (!indices.insert({p.animation().get(), p.instance_index}).second)
                return "instance index " + std::to_string(p.instance_index) + " used twice";
        }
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
        case 29: {  // scene: a rename by hand, of the actor or a node below it
            if (!live_actor()) break;
            static const char* names[] = {"Hips", "Spine", "Prop", "Actor", "Hips (running)", ""};
            anim::scene_node* n = actor_;
            while (n->child_count() > 0 && in.flag()) n = &n->child(in.below(n->child_count()));
            n->set_name(names[in.below(6)]);
            break;
        }
        case 30: {  // the controller moves (bindings, instances and callbacks go along)
            auto moved = std::make_unique<controller_type>(std::move(*controller_));
            controller_ = std::move(moved);
            break;
        }
        default: {  // a value written into the scene by the user: keeps "untouched" channels honest
            if (!live_actor()) break;
            actor_->set_position(glm::vec3(in.real() > 0.0f ? 1.0f : -1.0f));
            break;
        }
        }
    }

    bool live_actor() const { return actor_ != nullptr; }

    anim::scene scene_;
    anim::scene_node* actor_ = nullptr;
    std::size_t scene_nodes_ = 0;
    std::vector<std::shared_ptr<anim::animation>> animations_;
    std::unique_ptr<controller_type> controller_;
    std::uint8_t last_op_ = 0;
};

}  // namespace anim_fuzz
