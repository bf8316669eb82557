// The demo: a real motion-capture clip (CMU 01_01.bvh, from Debian's assimp-testmodels) is
// imported into the embedded scene graph with anim::io::import_bvh and played in two parts
// with a cross-fade, plus an additive lean on the spine. It writes two pictures:
//   poses.png     the skeleton at several instants, front (x-y) and side (z-y) projections
//   timeline.png  every instance's time and weight per step, stacked like the diagrams in
//                 docs (latest instance on top, colour strength = weight)
//   masked_blend.png  part B over part A without a mask and with an upper-body bone mask
//                 (Spine1 and below; docs/masks.md), next to part A alone
//   root_motion.png  part A looped with root motion: the character's path seen from above
//                 (root_motion_path.cpp, docs/root_motion.md)
// and prints a short summary per half second.
//
//   demo [clip.bvh [output-dir]]   defaults: the clip and build/demo-output found by CMake
//
// Schedule: 0 s   part A: seconds 2-6 of the clip, looped
//           3 s   cross-fade to part B: seconds 12-16, looped, over 1.5 s
//           5 s   additive lean (Spine bent 35 degrees) fades in over 1 s
//           7 s   the lean fades out over 1 s; the demo ends at 8 s

#include "canvas.hpp"
#include "root_motion_path.hpp"

#include <anim/anim.hpp>
#include <anim/io/bvh.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace {

constexpr float frame_dt = 1.0f / 30.0f;
constexpr int frames_per_step = 15;  // one timeline column / summary line per 0.5 s
constexpr float end_time = 8.0f;

// --- what is recorded --------------------------------------------------------------------

struct joint {
    const anim::scene_node* node;
    int parent;  // index into the joint list, -1 for the root
    int side;    // -1 left, 0 centre, 1 right (for colours)
};

struct instance_state {
    std::string key;    // identity across steps: animation and instance index
    std::string label;  // what it plays
    float time = 0, weight = 0;
    int colour = 0;
};

struct step {
    float at = 0;
    std::vector<instance_state> instances;  // list order
};

struct snapshot {
    float at = 0;
    std::vector<glm::vec3> positions;  // world, parallel to the joint list
    std::vector<instance_state> instances;
};

int side_of(const std::string& name) {
    const auto starts = [&](const char* p) { return name.rfind(p, 0) == 0; };
    const auto upper_after = [&](std::size_t i) { return name.size() > i && name[i] >= 'A' && name[i] <= 'Z'; };
    if (starts("Left") || (name[0] == 'L' && upper_after(1))) return -1;
    if (starts("Right") || (name[0] == 'R' && upper_after(1))) return 1;
    return 0;
}

void collect(const anim::scene_node& n, int parent, std::vector<joint>& out) {
    const int self = static_cast<int>(out.size());
    out.push_back({&n, parent, parent < 0 ? 0 : side_of(n.name())});
    for (const auto& child : n.children()) collect(child, self, out);
}

char buffer[128];
template <class... A>
std::string format(const char* f, A... a) {
    std::snprintf(buffer, sizeof buffer, f, a...);
    return buffer;
}

template <class Controller>
std::vector<instance_state> instances_of(const Controller& c) {
    std::vector<instance_state> out;
    for (std::size_t i = 0; i < c.get_num_animations(); ++i) {
        const auto p = *c.get_animation_parameters(i);
        instance_state s;
        s.key = p.animation()->name() + "#" + std::to_string(p.instance_index);
        if (p.blend_mode == anim::blend_mode::additive) {
            s.label = p.animation()->name() + " (add)";
            s.colour = 2;
        } else {
            s.label = format("clip %.0f-%.0fs", static_cast<double>(p.time_min()), static_cast<double>(p.time_max()));
            s.colour = p.time_min() < 10.0f ? 0 : 1;
        }
        s.time = p.get_time();
        s.weight = p.weight;
        out.push_back(s);
    }
    return out;
}

// --- pictures ----------------------------------------------------------------------------

const demo::rgb white{255, 255, 255}, ink{40, 40, 48}, grey{150, 150, 160}, light{225, 225, 232};
const demo::rgb instance_colours[3] = {{110, 110, 255}, {90, 215, 90}, {255, 160, 60}};
const demo::rgb side_colours[3] = {{45, 95, 215}, {55, 55, 65}, {215, 55, 55}};

demo::canvas draw_poses(const std::vector<joint>& joints, const std::vector<snapshot>& shots,
                        const std::string& title) {
    constexpr int panel_w = 250, panel_h = 300, gap = 14, margin = 24, title_h = 44, label_h = 74;
    const int columns = static_cast<int>(shots.size());
    const int width = margin * 2 + columns * panel_w + (columns - 1) * gap;
    const int height = title_h + margin + 2 * (panel_h + label_h);
    demo::canvas img(width, height, white);
    img.text(margin, 14, title, ink, 3);

    // One scale for every figure, so sizes compare: figures are centred on the hips
    // horizontally and share the vertical range.
    float half = 1e-3f, ymin = 1e30f, ymax = -1e30f;
    for (const auto& s : shots)
        for (const auto& p : s.positions) {
            half = std::max({half, std::abs(p.x - s.positions[0].x), std::abs(p.z - s.positions[0].z)});
            ymin = std::min(ymin, p.y);
            ymax = std::max(ymax, p.y);
        }
    const float scale = std::min((panel_w - 40) / (2.0f * half), (panel_h - 40) / std::max(ymax - ymin, 1e-3f));

    for (int view = 0; view < 2; ++view) {
        const int top = title_h + margin + view * (panel_h + label_h);
        for (int c = 0; c < columns; ++c) {
            const snapshot& s = shots[static_cast<std::size_t>(c)];
            const int left = margin + c * (panel_w + gap);
            img.rounded_rect(static_cast<float>(left), static_cast<float>(top), static_cast<float>(left + panel_w),
                             static_cast<float>(top + panel_h), 14.0f, {245, 245, 250});
            const float ground = static_cast<float>(top + panel_h - 20);
            img.line(static_cast<float>(left + 16), ground + 4, static_cast<float>(left + panel_w - 16), ground + 4,
                     2.0f, light);
            const auto project = [&](const glm::vec3& p) {
                const float h = view == 0 ? p.x - s.positions[0].x : p.z - s.positions[0].z;
                return std::pair<float, float>{static_cast<float>(left) + panel_w * 0.5f + h * scale,
                                               ground - (p.y - ymin) * scale};
            };
            // Centre line first, then the far side, so the near limbs are drawn on top.
            for (int pass : {0, -1, 1})
                for (std::size_t j = 1; j < joints.size(); ++j) {
                    if (joints[j].side != pass || joints[j].parent < 0) continue;
                    const auto [x0, y0] = project(s.positions[static_cast<std::size_t>(joints[j].parent)]);
                    const auto [x1, y1] = project(s.positions[j]);
                    img.line(x0, y0, x1, y1, 5.0f, side_colours[joints[j].side + 1]);
                }
            for (std::size_t j = 0; j < joints.size(); ++j) {
                const auto [x, y] = project(s.positions[j]);
                const bool head = joints[j].node->name() == "Head";
                img.disc(x, y, head ? 9.0f : 3.5f, head ? side_colours[1] : white);
                if (!head) img.disc(x, y, 2.0f, side_colours[joints[j].side + 1]);
            }
            img.text(left + 10, top + 10, view == 0 ? "front" : "side", grey, 2);
            // Labels: the instant and every instance's weight.
            int ly = top + panel_h + 8;
            img.text(left + 4, ly, format("t=%.2fs", static_cast<double>(s.at)), ink, 2);
            ly += 20;
            for (const auto& inst : s.instances) {
                if (ly > top + panel_h + label_h - 16) break;
                img.rect(left + 4, ly + 2, left + 14, ly + 12, instance_colours[inst.colour]);
                img.text(left + 20, ly, format("%s %.2f", inst.label.c_str(), static_cast<double>(inst.weight)), ink,
                         2);
                ly += 16;
            }
        }
    }
    return img;
}

demo::canvas draw_timeline(const std::vector<step>& steps, const std::string& title) {
    // Rows: one per instance, the latest to appear on top (as in the controller diagrams).
    std::vector<std::string> order;
    for (const auto& s : steps)
        for (const auto& i : s.instances)
            if (std::find(order.begin(), order.end(), i.key) == order.end()) order.push_back(i.key);
    constexpr int col_w = 168, box_w = 156, box_h = 104, row_gap = 10, margin = 24, title_h = 44, header_h = 34;
    const int columns = static_cast<int>(steps.size()), rows = static_cast<int>(order.size());
    demo::canvas img(margin * 2 + columns * col_w, title_h + header_h + margin + rows * (box_h + row_gap) + 20, white);
    img.text(margin, 14, title, ink, 3);
    for (int c = 0; c < columns; ++c) {
        const step& s = steps[static_cast<std::size_t>(c)];
        const int left = margin + c * col_w;
        const std::string head = format("t=%.1fs", static_cast<double>(s.at));
        img.text(left + (box_w - demo::canvas::text_width(head)) / 2, title_h + 8, head, ink, 2);
        for (const auto& inst : s.instances) {
            const auto row_of = std::find(order.begin(), order.end(), inst.key) - order.begin();
            const int top = title_h + header_h + (rows - 1 - static_cast<int>(row_of)) * (box_h + row_gap);
            const demo::rgb colour = instance_colours[inst.colour];
            const float w = std::clamp(inst.weight, 0.0f, 1.0f);
            img.rounded_rect(static_cast<float>(left), static_cast<float>(top), static_cast<float>(left + box_w),
                             static_cast<float>(top + box_h), 16.0f, demo::mix(white, colour, 0.15f + 0.6f * w));
            img.text(left + 10, top + 10, inst.label, ink, 2);
            img.text(left + 10, top + 34, format("time=%.2f", static_cast<double>(inst.time)), ink, 2);
            img.text(left + 10, top + 56, format("weight=%.2f", static_cast<double>(inst.weight)), ink, 2);
            img.rounded_rect(static_cast<float>(left + 10), static_cast<float>(top + 80),
                             static_cast<float>(left + box_w - 10), static_cast<float>(top + 92), 6.0f,
                             demo::mix(white, colour, 0.25f));
            if (w > 0.0f)
                img.rounded_rect(static_cast<float>(left + 10), static_cast<float>(top + 80),
                                 static_cast<float>(left + 10) + std::max(12.0f, (box_w - 20) * w),
                                 static_cast<float>(top + 92), 6.0f, demo::mix(colour, ink, 0.25f));
        }
    }
    return img;
}

/// masked_blend.png: the clip imported three times, each scene playing part A (seconds 2-6)
/// and, in two of them, part B (12-16) on top at weight 1: without a mask B replaces the
/// whole pose; with bone_mask(0).set_subtree("Spine1", 1) it replaces only the upper body,
/// the hips and legs keep part A to the bit (docs/masks.md).
bool write_masked_blend(const std::string& clip, const std::string& path, const std::string& title) {
    struct variant {
        anim::scene scene;
        anim::scene_node* root = nullptr;
        std::unique_ptr<anim::animation_controller> controller;
        std::vector<joint> joints;
    };
    const anim::bone_mask upper_body = anim::bone_mask(0.0f).set_subtree("Spine1", 1.0f);
    variant variants[3];
    for (int v = 0; v < 3; ++v) {
        auto imported = anim::io::import_bvh(clip, variants[v].scene, variants[v].scene.root());
        if (!imported || !imported->root || imported->animations.empty()) return false;
        const auto mocap = imported->animations.front();
        variants[v].root = imported->root;
        collect(*imported->root, -1, variants[v].joints);
        variants[v].controller = std::make_unique<anim::animation_controller>(variants[v].scene, *imported->root);
        auto& c = *variants[v].controller;
        c.set_error_callback([](const anim::status& s) { std::fprintf(stderr, "error: %s\n", s.message().c_str()); });
        if (c.add_animation(anim::animation_parameters(mocap).set_looped().set_time_range(2.0f, 6.0f).set_time(2.0f)) ==
            anim::npos)
            return false;
        if (v == 0) continue;
        auto b = anim::animation_parameters(mocap).set_looped().set_time_range(12.0f, 16.0f).set_time(12.0f);
        if (v == 2) b.set_mask(upper_body);
        if (c.add_animation(b) == anim::npos) return false;
    }
    const char* const labels[3][2] = {{"part A", ""}, {"part A", "part B"}, {"part A", "B, Spine1 down"}};
    std::vector<snapshot> shots;
    const float instants[] = {0.5f, 1.5f};
    const int total = static_cast<int>(std::lround(instants[1] / frame_dt));
    for (int frame = 0; frame <= total; ++frame) {
        const float now = static_cast<float>(frame) * frame_dt;
        for (auto& v : variants)
            if (!v.controller->update(frame == 0 ? 0.0f : frame_dt)) return false;
        for (float instant : instants) {
            if (std::abs(now - instant) >= frame_dt * 0.5f) continue;
            for (int v = 0; v < 3; ++v) {
                snapshot s{instant, {}, {}};
                for (int i = 0; i < (v == 0 ? 1 : 2); ++i) s.instances.push_back({"", labels[v][i], 0.0f, 1.0f, i});
                for (const auto& j : variants[v].joints) s.positions.push_back(glm::vec3(j.node->world_matrix()[3]));
                shots.push_back(std::move(s));
            }
        }
    }
    for (const auto& v : variants)
        if (!v.controller->binding_errors().empty()) return false;
    return demo::write_png(path, draw_poses(variants[0].joints, shots, title));
}

}  // namespace

int main(int argc, char** argv) {
    std::string clip = argc > 1 ? argv[1] : "";
    std::string out = argc > 2 ? argv[2] : "";
#ifdef ANIM_DEMO_CLIP
    if (clip.empty()) clip = ANIM_DEMO_CLIP;
#endif
#ifdef ANIM_DEMO_OUTPUT_DIR
    if (out.empty()) out = ANIM_DEMO_OUTPUT_DIR;
#endif
    if (clip.empty()) {
        std::fprintf(stderr, "usage: demo clip.bvh [output-dir] (no clip was found at configure time)\n");
        return 2;
    }
    if (out.empty()) out = "demo-output";
    std::error_code ec;
    std::filesystem::create_directories(out, ec);
    if (ec) {
        std::fprintf(stderr, "error: cannot create '%s': %s\n", out.c_str(), ec.message().c_str());
        return 1;
    }

    anim::scene scene;
    // anim's own BVH reader; anim::io::import_assimp (anim/io/assimp.hpp) reads the same clip
    // into the same nodes and track names (docs/io.md), and any other format assimp knows.
    auto imported = anim::io::import_bvh(clip, scene, scene.root());
    if (!imported) {
        std::fprintf(stderr, "error: %s\n", imported.error().message().c_str());
        return 1;
    }
    if (!imported->root || imported->animations.empty()) {
        std::fprintf(stderr, "error: %s has no skeleton or no animation\n", clip.c_str());
        return 1;
    }
    const auto mocap = imported->animations.front();
    anim::scene_node& root = *imported->root;
    std::vector<joint> joints;
    collect(root, -1, joints);
    std::printf("imported %s: animation '%s', %.2f s, %zu transform tracks, %zu nodes under '%s'\n", clip.c_str(),
                mocap->name().c_str(), static_cast<double>(mocap->length()), mocap->transform_tracks().size(),
                joints.size(), root.name().c_str());
    if (mocap->length() < 16.0f) {
        std::fprintf(stderr, "error: the clip is %.2f s long; the demo plays seconds 12-16\n",
                     static_cast<double>(mocap->length()));
        return 1;
    }

    // The additive lean: its first key is the reference, so the layer adds "35 degrees
    // forward" to whatever the clip does with the spine.
    auto lean = std::make_shared<anim::animation>("lean");
    auto& spine = lean->add_transform_track("Spine", anim::channel::rotation);
    if (!lean->set_length(1.0f) || !spine.add_key({0.0f, {}, anim::identity_rotation()}) ||
        !spine.add_key({1.0f, {}, glm::angleAxis(glm::radians(35.0f), glm::vec3(1, 0, 0))})) {
        std::fprintf(stderr, "error: building the lean failed\n");
        return 1;
    }

    // The controller sits on the imported root: the clip's root track "Hips" binds to it.
    anim::animation_controller controller(scene, root);
    controller.set_error_callback(
        [](const anim::status& s) { std::fprintf(stderr, "error: %s\n", s.message().c_str()); });
    controller.play_new(anim::animation_parameters(mocap).set_looped().set_time_range(2.0f, 6.0f).set_time(2.0f));

    const float pose_instants[] = {1.5f, 3.0f, 3.75f, 4.5f, 6.0f, 8.0f};
    std::vector<snapshot> shots;
    std::vector<step> steps;
    std::printf("\n  time | hips height | instances: part (time, weight)\n");
    const int total_frames = static_cast<int>(std::lround(end_time / frame_dt));
    for (int frame = 0; frame <= total_frames; ++frame) {
        const float now = static_cast<float>(frame) * frame_dt;
        if (!controller.update(frame == 0 ? 0.0f : frame_dt)) return 1;
        // Events after the frame's update, so a column shows the instant a fade starts.
        if (frame == 90)  // 3 s
            controller.play_new_exclusive(
                anim::animation_parameters(mocap).set_looped().set_time_range(12.0f, 16.0f).set_time(12.0f), 1.5f);
        if (frame == 150)  // 5 s
            controller.play_new(
                anim::animation_parameters(lean).set_additive().set_layer(1).set_speed(0).set_time(1.0f), 1.0f);
        if (frame == 210) controller.stop(lean, 1.0f);  // 7 s

        const auto states = instances_of(controller);
        for (float instant : pose_instants)
            if (std::abs(now - instant) < frame_dt * 0.5f) {
                snapshot s{instant, {}, states};
                for (const auto& j : joints) s.positions.push_back(glm::vec3(j.node->world_matrix()[3]));
                shots.push_back(std::move(s));
            }
        if (frame % frames_per_step == 0) {
            if (now >= 2.0f - 1e-4f) steps.push_back({now, states});
            std::printf(" %5.2f | %11.2f |", static_cast<double>(now), static_cast<double>(root.world_matrix()[3].y));
            for (const auto& s : states)
                std::printf("  %s (%.2f, %.2f)", s.label.c_str(), static_cast<double>(s.time),
                            static_cast<double>(s.weight));
            std::printf("\n");
        }
    }

    bool ok = true;
    if (!controller.binding_errors().empty()) {
        for (const auto& e : controller.binding_errors()) std::fprintf(stderr, "error: %s\n", e.message().c_str());
        ok = false;
    }
    const std::string name = std::filesystem::path(clip).filename().string();
    const std::string poses = (std::filesystem::path(out) / "poses.png").string();
    const std::string timeline = (std::filesystem::path(out) / "timeline.png").string();
    const std::string masked = (std::filesystem::path(out) / "masked_blend.png").string();
    if (!demo::write_png(poses, draw_poses(joints, shots, name + ": poses (blue = left, red = right)"))) {
        std::fprintf(stderr, "error: cannot write %s\n", poses.c_str());
        ok = false;
    }
    if (!demo::write_png(timeline, draw_timeline(steps, name + ": instances per step (latest on top)"))) {
        std::fprintf(stderr, "error: cannot write %s\n", timeline.c_str());
        ok = false;
    }
    if (!write_masked_blend(clip, masked,
                            name + ": part B over part A; left to right: A alone, B unmasked, B upper body")) {
        std::fprintf(stderr, "error: cannot write %s\n", masked.c_str());
        ok = false;
    }
    const std::string root_motion = (std::filesystem::path(out) / "root_motion.png").string();
    if (!demo::write_root_motion_path(clip, root_motion, 2.0f, 6.0f, 16.0f)) ok = false;
    // After the cross-fade and the lean's fade-out only part B is left.
    if (controller.get_num_animations() != 1) {
        std::fprintf(stderr, "error: %zu instances left, expected part B alone\n", controller.get_num_animations());
        ok = false;
    }
    if (!ok) return 1;
    std::printf("\npictures written:\n  %s\n  %s\n  %s\n  %s\n", poses.c_str(), timeline.c_str(), masked.c_str(),
                root_motion.c_str());
    return 0;
}
