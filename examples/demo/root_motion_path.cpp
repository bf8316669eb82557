// The demo's root-motion picture: see root_motion_path.hpp and docs/root_motion.md.

#include "root_motion_path.hpp"

#include "canvas.hpp"

#include <anim/anim.hpp>
#include <anim/io/bvh.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace demo {

namespace {

struct played {
    anim::scene scene;
    anim::scene_node* root = nullptr;
    std::shared_ptr<const anim::animation> clip;
};

bool import_into(const std::string& file, played& p) {
    auto imported = anim::io::import_bvh(file, p.scene, p.scene.root());
    if (!imported || !imported->root || imported->animations.empty()) {
        std::fprintf(stderr, "error: root motion: cannot import %s\n", file.c_str());
        return false;
    }
    p.root = imported->root;
    p.clip = imported->animations.front();
    return true;
}

glm::vec2 ground(const glm::vec3& v) { return {v.x, v.z}; }

}  // namespace

bool write_root_motion_path(const std::string& clip, const std::string& png, float from, float to, float seconds) {
    played with, without;
    if (!import_into(clip, with) || !import_into(clip, without)) return false;
    const auto play = [&](played& p) {
        return anim::animation_parameters(p.clip).set_looped().set_time_range(from, to).set_time(from);
    };

    // The controllers sit on the imported root, whose own track ("Hips") is the root track.
    anim::animation_controller moving(with.scene, *with.root);
    anim::animation_controller still(without.scene, *without.root);
    anim::root_motion_settings settings;
    settings.bone = with.root->name();
    settings.mode = anim::root_motion_mode::ground_translation | anim::root_motion_mode::yaw;
    settings.keep_root_in_place = true;
    if (const auto s = moving.set_root_motion(settings); !s) {
        std::fprintf(stderr, "error: %s\n", s.message().c_str());
        return false;
    }
    moving.add_animation(play(with));
    still.add_animation(play(without));
    if (!moving.update(0.0f) || !still.update(0.0f)) return false;

    // The character starts where the clip's hips stand at `from`, facing their heading, so
    // that the first loop of both paths coincides; then root motion carries it on.
    anim::transform character;
    const anim::transform start = without.root->local_transform();
    character.position = glm::vec3(start.position.x, 0.0f, start.position.z);
    character.rotation = anim::default_root_motion::yaw_of(start.rotation, settings.up);

    constexpr float dt = 1.0f / 30.0f;
    const int frames = static_cast<int>(std::lround(seconds / dt));
    std::vector<glm::vec2> path{ground(character.position)}, pose{ground(start.position)}, seams;
    float kept_off = 0.0f;  // how far the kept-in-place hips stray from the origin in x-z
    for (int f = 0; f < frames; ++f) {
        const float before = moving.get_animation_parameters(0)->get_time();
        if (!moving.update(dt) || !still.update(dt)) return false;
        anim::apply_root_motion(character, moving.root_motion());
        path.push_back(ground(character.position));
        pose.push_back(ground(without.root->local_transform().position));
        if (moving.get_animation_parameters(0)->get_time() < before) seams.push_back(path.back());
        kept_off = std::max(kept_off, glm::length(ground(with.root->local_transform().position)));
    }

    // One scale for both paths, the picture's y axis is the scene's z (a view from above).
    glm::vec2 lo = path.front(), hi = path.front();
    for (const auto* points : {&path, &pose})
        for (const glm::vec2& p : *points) {
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
    constexpr int width = 1000, height = 760, margin = 60, title_h = 90;
    const float span = std::max({hi.x - lo.x, hi.y - lo.y, 1e-3f});
    const float scale = std::min((width - 2.0f * margin) / std::max(hi.x - lo.x, span * 0.2f),
                                 (height - title_h - 2.0f * margin) / std::max(hi.y - lo.y, span * 0.2f));
    const glm::vec2 centre = (lo + hi) * 0.5f;
    const auto px = [&](glm::vec2 p) {
        return glm::vec2(width * 0.5f + (p.x - centre.x) * scale,
                         title_h + (height - title_h) * 0.5f + (p.y - centre.y) * scale);
    };
    const rgb white{255, 255, 255}, ink{40, 40, 48}, grid{228, 228, 236}, grey{150, 150, 162}, band{205, 205, 214},
        blue{45, 95, 215}, red{215, 55, 55};
    canvas img(width, height, white);
    // Grid lines every power of ten of scene units that gives at least 8 lines across.
    const float step = std::pow(10.0f, std::floor(std::log10(span / 8.0f)));
    for (float x = std::floor(lo.x / step) * step - step; x <= hi.x + step; x += step) {
        const float at = px({x, 0.0f}).x;
        img.line(at, static_cast<float>(title_h), at, static_cast<float>(height), 1.0f, grid);
    }
    for (float z = std::floor(lo.y / step) * step - step; z <= hi.y + step; z += step) {
        const float at = px({0.0f, z}).y;
        if (at >= title_h) img.line(0.0f, at, static_cast<float>(width), at, 1.0f, grid);
    }
    const auto polyline = [&](const std::vector<glm::vec2>& points, float thickness, rgb c) {
        for (std::size_t i = 1; i < points.size(); ++i) {
            // The pose path's jump back at a seam is not a path: leave it out.
            if (glm::length(points[i] - points[i - 1]) > span * 0.1f) continue;
            const glm::vec2 a = px(points[i - 1]), b = px(points[i]);
            img.line(a.x, a.y, b.x, b.y, thickness, c);
        }
    };
    polyline(pose, 14.0f, band);  // wide, so it shows under the first loop of the path
    polyline(path, 4.0f, blue);
    for (const glm::vec2& s : seams) {
        const glm::vec2 at = px(s);
        img.disc(at.x, at.y, 6.0f, red);
    }
    const glm::vec2 first = px(path.front()), last = px(path.back());
    img.disc(first.x, first.y, 8.0f, ink);
    img.disc(last.x, last.y, 8.0f, blue);
    const std::string name = clip.substr(clip.find_last_of("/\\") + 1);
    char line[200];
    std::snprintf(line, sizeof line, "%s, seconds %.0f-%.0f looped for %.0f s, seen from above (x-z)", name.c_str(),
                  static_cast<double>(from), static_cast<double>(to), static_cast<double>(seconds));
    img.text(margin / 2, 12, line, ink, 2);
    img.text(margin / 2, 40, "blue: the character moved by root_motion() (red: loop seams)", blue, 2);
    std::snprintf(line, sizeof line, "grey band: the hips without root motion, back every loop (grid %g)",
                  static_cast<double>(step));
    img.text(margin / 2, 64, line, grey, 2);
    if (!write_png(png, img)) {
        std::fprintf(stderr, "error: cannot write %s\n", png.c_str());
        return false;
    }
    const glm::vec2 travelled = path.back() - path.front();
    std::printf(
        "\nroot motion: %zu loops, the character travelled %.1f units (%.1f, %.1f) in x-z; the kept-in-place "
        "hips stayed within %.3f units of the origin\n",
        seams.size(), static_cast<double>(glm::length(travelled)), static_cast<double>(travelled.x),
        static_cast<double>(travelled.y), static_cast<double>(kept_off));
    return kept_off < 1e-3f;
}

}  // namespace demo
