// libFuzzer target for the snapshot readers (binary and text, docs/controller.md,
// "Snapshots"). The input is tried as both forms. Checked on every input:
// - nothing crashes, leaks or hits UB (build with -fsanitize=fuzzer,address,undefined);
// - a rejected snapshot has a message saying where, and load_snapshot leaves the controller
//   exactly as it was;
// - an accepted snapshot re-serialises to an equivalent state: writing it in either form and
//   reading that back gives the same parameters bit for bit, a binary input is reproduced
//   byte for byte (but for the version, which the writer brings up to date), and a
//   controller restored from it holds exactly those parameters and keeps updating with
//   finite values while its nodes are renamed and removed and its instances removed, and
//   every state on the way saves and loads back exactly;
// - the controller state (layer masks, root motion, sync leaders) round-trips the same way; a
//   load may refuse it only for a root-motion bone the scene lacks, with set_root_motion's error.

#include <anim/anim.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace {

using params = anim::animation_parameters;

[[noreturn]] void violated(const char* what, const std::string& detail = {}) {
    std::fprintf(stderr, "snapshot_fuzz: invariant violated: %s %s\n", what, detail.c_str());
    std::abort();
}

struct world {
    std::vector<std::shared_ptr<anim::animation>> animations;
    anim::scene scene;
    anim::scene_node& actor = scene.root().create_child("Actor");

    world() {
        for (const char* name : {"walk", "run", "a", "wave \"big\"\n"}) {
            auto a = std::make_shared<anim::animation>(name);
            if (!a->set_length(1.0f)) violated("set_length");
            auto& track = a->add_transform_track("", anim::channel::position);
            if (!track.add_key({0.0f, {0, 0, 0}}) || !track.add_key({1.0f, {1, 2, 3}})) violated("add_key");
            if (!a->add_trigger(0.5f, 1.0f)) violated("add_trigger");
            animations.push_back(std::move(a));
        }
        actor.create_child("Spine");
    }
    std::shared_ptr<const anim::animation> operator()(const std::string& name) const {
        for (const auto& a : animations)
            if (a->name() == name) return a;
        return nullptr;
    }
};

world& the_world() {
    static world w;
    return w;
}

void check_same(const std::vector<params>& a, const std::vector<params>& b, const char* what) {
    if (a.size() != b.size()) violated(what, "instance count differs");
    for (std::size_t i = 0; i < a.size(); ++i)
        if (!anim::identical(a[i], b[i])) violated(what, "instance " + std::to_string(i));
}

void check_error(const anim::status& s) {
    const std::string& m = s.message();
    if (s.ok() || (m.find("byte ") == std::string::npos && m.find("line ") == std::string::npos))
        violated("error without a position", m);
}

/// A load refused only because the stored root-motion bone is not in this scene.
bool missing_root_motion_bone(const anim::status& s, const anim::snapshot_controller_state& st, bool stored) {
    return stored && st.has_root_motion && s.message().rfind("set_root_motion: bone '", 0) == 0;
}

void accepted(const std::vector<params>& state, const anim::snapshot_controller_state& own, bool stored,
              std::string_view input, bool binary_input) {
    world& w = the_world();
    const auto binary = stored ? anim::write_snapshot_binary(state, own) : anim::write_snapshot_binary(state);
    const auto text = stored ? anim::write_snapshot_text(state, own) : anim::write_snapshot_text(state);
    if (!binary || !text) violated("accepted state does not serialise");
    // Only an input of the current version is written back byte for byte: versions 1 and 2
    // lack version 3's sync group field (docs/sync.md), so their layout differs.
    const bool current = input.size() >= 10 &&
                         static_cast<unsigned char>(input[8]) == (anim::snapshot_version & 0xff) &&
                         static_cast<unsigned char>(input[9]) == (anim::snapshot_version >> 8);
    if (binary_input && current && *binary != input) violated("binary snapshot not reproduced byte for byte");
    anim::snapshot_controller_state own_binary, own_text;
    bool stored_binary = false, stored_text = false;
    const auto from_binary = anim::read_snapshot_binary(*binary, w, own_binary, &stored_binary);
    const auto from_text = anim::read_snapshot_text(*text, w, own_text, &stored_text);
    if (!from_binary) violated("re-read binary", from_binary.error().message());
    if (!from_text) violated("re-read text", from_text.error().message());
    check_same(state, *from_binary, "binary round trip");
    check_same(state, *from_text, "text round trip");
    if (stored_binary != stored || stored_text != stored || (stored && (!(own_binary == own) || !(own_text == own))))
        violated("controller state round trip");

    // A scene of its own: the steps below rename and remove its nodes.
    anim::scene scene;
    anim::scene_node& actor = scene.root().create_child("Actor");
    actor.create_child("Spine").create_child("Hand");
    anim::animation_controller controller(scene, actor);
    controller.set_trigger_callback([](anim::animation_controller& c, const auto&) { c.stop_all(0.1f); });
    if (const anim::status s = anim::load_snapshot(controller, input, w); !s) {
        if (missing_root_motion_bone(s, own, stored)) return;
        violated("load_snapshot rejects what the reader accepted", s.message());
    }
    check_same(state, controller.get_all_animation_parameters(), "restored controller");
    if (stored && !(anim::controller_state_of(controller) == own)) violated("restored controller state");
    for (std::size_t frame = 0; frame < 4; ++frame) {
        // Between updates, chosen by the input's bytes: a rename, a removed node or instance.
        const auto choice = static_cast<unsigned char>(input[(frame * 7919) % input.size()]);
        switch (choice % 5) {
        case 0: actor.set_name(choice & 8 ? "Spine" : ""); break;
        case 1:
            if (actor.child_count() > 0) actor.child(0).set_name(choice & 8 ? "Actor" : "Hand");
            break;
        case 2:
            if (actor.child_count() > 0) actor.remove_child(actor.child(0));
            break;
        case 3:
            if (controller.get_num_animations() > 0)
                (void)controller.remove_animation(choice % controller.get_num_animations());
            break;
        default: break;
        }
        if (!controller.update(0.25f)) violated("update after restore");
        const glm::vec3 p = actor.position();
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) violated("non-finite scene output");
        // Whatever happened, the state saves and loads back exactly, in both forms.
        const auto now = controller.get_all_animation_parameters();
        for (auto format : {anim::snapshot_format::binary, anim::snapshot_format::text}) {
            const auto saved = anim::save_snapshot(controller, format);
            if (!saved) violated("save_snapshot refused a running state", saved.error().message());
            anim::animation_controller copy(w.scene, w.actor);
            const anim::snapshot_controller_state saved_state = anim::controller_state_of(controller);
            if (const anim::status s = anim::load_snapshot(copy, *saved, w); !s) {
                if (missing_root_motion_bone(s, saved_state, true)) continue;
                violated("load_snapshot refused what save_snapshot wrote", s.message());
            }
            check_same(now, copy.get_all_animation_parameters(), "saved and loaded state");
            if (!(anim::controller_state_of(copy) == saved_state)) violated("saved and loaded controller state");
        }
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    world& w = the_world();
    const std::string_view input(reinterpret_cast<const char*>(data), size);

    anim::snapshot_controller_state binary_state, text_state;
    bool binary_stored = false, text_stored = false;
    const auto binary = anim::read_snapshot_binary(input, w, binary_state, &binary_stored);
    if (binary)
        accepted(*binary, binary_state, binary_stored, input, true);
    else
        check_error(binary.error());

    const auto text = anim::read_snapshot_text(input, w, text_state, &text_stored);
    if (text)
        accepted(*text, text_state, text_stored, input, false);
    else
        check_error(text.error());

    // A failed load leaves a running controller exactly as it was.
    if (!binary && !text) {
        anim::animation_controller controller(w.scene, w.actor);
        controller.play_new(params(w.animations[0]).set_looped(), 0.2f);
        controller.play_new(params(w.animations[1]).set_layer(1).set_speed(-1.0f));
        const auto before = controller.get_all_animation_parameters();
        const anim::status s = anim::load_snapshot(controller, input, w);
        if (s) violated("load_snapshot accepts what both readers rejected");
        if (controller.last_error().message() != s.message()) violated("a rejected load bypassed last_error()");
        check_same(before, controller.get_all_animation_parameters(), "controller after a rejected load");
    }
    return 0;
}
