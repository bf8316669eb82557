// Builds a small "walk" animation by hand and samples it, looped and not, printing a table.
// Shows the resource layer on its own: no controller or scene is involved.
//
//   build/examples/sample_animation

#include <anim/anim.hpp>

#include <cmath>
#include <cstdio>
#include <string>

namespace {

/// Prints the status' message and reports whether it failed.
bool failed(const anim::status& s) {
    if (s) return false;
    std::fprintf(stderr, "error: %s\n", s.message().c_str());
    return true;
}

/// Rotation about +Y in degrees, for printing.
float yaw_degrees(const glm::quat& q) { return 2.0f * std::atan2(q.y, q.w) * 57.29578f; }

}  // namespace

int main() {
    anim::animation walk("walk");
    if (failed(walk.set_length(2.0f))) return 1;

    // "Hips": up and turning in the first second, then forward; the last key is at 1.5 s so
    // the interval [1.5, 2] shows the difference between holding and wrapping.
    anim::transform_track& hips = walk.add_transform_track("Hips");
    const glm::quat quarter_turn = glm::angleAxis(glm::radians(90.0f), glm::vec3(0, 1, 0));
    if (failed(hips.add_key({0.0f, {0, 0, 0}})) || failed(hips.add_key({1.0f, {0, 1, 0}, quarter_turn})) ||
        failed(hips.add_key({1.5f, {1, 1, 0}, quarter_turn})))
        return 1;

    // A float variable that fades, and a string that switches (strings always step).
    auto weight = walk.add_variant_track<float>("@/Variables/Weight");
    if (failed(weight.error())) return 1;
    if (failed(weight->add_key(0.0f, 1.0f)) || failed(weight->add_key(1.0f, 0.5f)) ||
        failed(weight->add_key(1.5f, 0.0f)))
        return 1;

    auto phase = walk.add_variant_track<std::string>("@/Variables/Phase", anim::interpolation::step);
    if (failed(phase.error())) return 1;
    if (failed(phase->add_key(0.0f, std::string("rise"))) || failed(phase->add_key(1.0f, std::string("stride"))))
        return 1;

    // Errors are values: a key of the wrong run-time type is rejected with a message.
    const anim::status wrong = weight->track().add_key(0.5f, anim::animation::value_type(std::string("oops")));
    std::printf("adding a string key to a float track: %s\n\n", wrong ? "accepted?!" : wrong.message().c_str());

    if (failed(walk.validate())) return 1;

    std::printf("animation '%s', length %.2f s, %zu transform + %zu variant tracks\n\n", walk.name().c_str(),
                walk.length(), walk.transform_tracks().size(), walk.variant_tracks().size());
    std::printf("%-7s %5s | %6s %6s %6s %7s | %6s  %s\n", "looped", "t", "pos.x", "pos.y", "pos.z", "yaw", "weight",
                "phase");
    std::printf("--------------+-----------------------------+-----------------\n");

    for (const bool looped : {false, true}) {
        // One hint per track and playing instance keeps forward playback O(1).
        anim::transform_hint hips_hint;
        anim::frame_hint weight_hint, phase_hint;
        for (const float t : {0.0f, 0.5f, 1.0f, 1.25f, 1.5f, 1.75f, 2.0f}) {
            const anim::transform pose = hips.sample(t, walk.length(), looped, hips_hint);
            const float w = weight->track().sample_as<float>(t, walk.length(), looped, weight_hint);
            const std::string p = phase->track().sample_as<std::string>(t, walk.length(), looped, phase_hint);
            std::printf("%-7s %5.2f | %6.2f %6.2f %6.2f %7.1f | %6.2f  %s\n", looped ? "yes" : "no", t, pose.position.x,
                        pose.position.y, pose.position.z, yaw_degrees(pose.rotation), w, p.c_str());
        }
    }
    return 0;
}
