// Compiled with only single_include/ (plus GLM and Boost) on the include path: proves that the
// generated single header is self-contained and behaves like the multi-header library.
// Returns non-zero, naming the failed check, when a value is wrong.

#include "anim/anim.hpp"

#include <cmath>
#include <cstdio>
#include <string>

namespace {

int failures = 0;

void check(bool ok, const char* what) {
    if (!ok) {
        std::fprintf(stderr, "FAILED: %s\n", what);
        ++failures;
    }
}

bool near(float a, float b) { return std::fabs(a - b) < 1e-4f; }
bool near(const glm::vec3& a, const glm::vec3& b) { return near(a.x, b.x) && near(a.y, b.y) && near(a.z, b.z); }
bool near(const glm::quat& a, const glm::quat& b) { return std::fabs(std::fabs(glm::dot(a, b)) - 1.0f) < 1e-4f; }

}  // namespace

int main() {
    anim::animation a("walk");
    check(a.name() == "walk", "animation name");
    check(a.hash() == anim::hash_name("walk"), "animation hash is the hash of its name");
    check(a.set_length(2.0f).ok(), "set_length(2)");
    check(!a.set_length(-1.0f).ok() && a.length() == 2.0f, "negative length rejected, length unchanged");

    // Transform track: keys added out of order end up sorted.
    anim::transform_track& hips = a.add_transform_track("Hips");
    const glm::quat turn = glm::angleAxis(glm::radians(90.0f), glm::vec3(0, 1, 0));
    check(hips.add_key({1.0f, {0, 2, 0}, turn}).ok(), "add key at 1");
    check(hips.add_key({0.0f, {0, 0, 0}}).ok(), "add key at 0 (out of order)");
    check(
        hips.size(anim::channel::position) == 2 && hips.position_times()[0] == 0.0f && hips.position_times()[1] == 1.0f,
        "keys sorted by time");
    check(&a.add_transform_track("Hips") == &hips, "same name returns the existing track");
    check(!hips.add_key({NAN, {0, 0, 0}}).ok(), "non-finite key time rejected");
    check(hips.size(anim::channel::all) == 2, "track unchanged after a rejected key");

    anim::transform_hint h;
    check(near(hips.sample(0.5f, 2.0f, false, h).position, {0, 1, 0}), "linear position at 0.5");
    check(near(hips.sample(0.5f, 2.0f, false, h).rotation, glm::angleAxis(glm::radians(45.0f), glm::vec3(0, 1, 0))),
          "slerped rotation at 0.5");
    check(near(hips.sample(1.5f, 2.0f, false, h).position, {0, 2, 0}), "non-looped holds the last key");
    check(near(hips.sample(1.5f, 2.0f, true, h).position, {0, 1, 0}), "looped wraps from last key to first");
    check(near(hips.sample(5.0f, 2.0f, false, h).position, {0, 2, 0}), "time clamped to length");
    check(near(hips.sample(-1.0f, 2.0f, false, h).position, {0, 0, 0}), "time clamped to 0");

    // Variant tracks of several types.
    auto weight = a.add_variant_track<float>("@/Variables/Weight");
    check(weight.ok(), "float track created");
    check(weight->add_key(0.0f, 1.0f).ok() && weight->add_key(2.0f, 0.0f).ok(), "float keys");
    anim::frame_hint wh;
    check(near(weight->track().sample_as<float>(0.5f, 2.0f, false, wh), 0.75f), "float lerp at 0.5");

    auto phase = a.add_variant_track<std::string>("@/Variables/Phase", anim::interpolation::step);
    check(phase.ok(), "string track created");
    check(phase->add_key(0.0f, std::string("rise")).ok() && phase->add_key(1.0f, std::string("stride")).ok(),
          "string keys");
    anim::frame_hint ph;
    check(phase->track().sample_as<std::string>(0.99f, 2.0f, false, ph) == "rise", "string steps (before)");
    check(phase->track().sample_as<std::string>(1.0f, 2.0f, false, ph) == "stride", "string steps (at key)");

    auto tint = a.add_variant_track<anim::colour>("@StaticModel/Material/Tint");
    check(tint.ok(), "colour track created");
    check(tint->add_key(0.0f, anim::colour{0, 0, 0, 1}).ok() && tint->add_key(1.0f, anim::colour{1, 1, 1, 1}).ok(),
          "colour keys");
    anim::frame_hint th;
    check(near(tint->track().sample_as<anim::colour>(0.25f, 2.0f, false, th).g, 0.25f), "colour lerp at 0.25");
    check(std::holds_alternative<anim::colour>(tint->track().value(1)), "run-time typed key value");

    // Type rules: same name and type returns the same track, another type is an error that
    // names the track; a run-time key of the wrong type is rejected.
    auto again = a.add_variant_track<float>("@/Variables/Weight");
    check(again.ok() && &again->track() == &weight->track(), "same name and type returns the existing track");
    auto clash = a.add_variant_track<int>("@/Variables/Weight");
    check(!clash.ok() && clash.error().code() == anim::errc::duplicate_name &&
              clash.error().message().find("@/Variables/Weight") != std::string::npos,
          "another type under the same name is an error naming the track");
    const anim::status mismatch = weight->track().add_key(1.0f, anim::animation::value_type(std::string("x")));
    check(!mismatch.ok() && mismatch.code() == anim::errc::type_mismatch, "run-time type mismatch rejected");

    check(a.transform_tracks().size() == 1 && a.variant_tracks().size() == 3, "track counts");
    check(a.find_variant_track("@/Variables/Phase") == &phase->track(), "find_variant_track by name");
    check(a.find_transform_track(anim::hash_name("Hips")) == &hips, "find_transform_track by hash");

    check(a.add_trigger(1.0f, anim::animation::value_type(std::string("footstep"))).ok(), "trigger added");
    check(a.validate().ok(), "validate() passes");
    check(a.add_trigger(3.0f, anim::animation::value_type(1.0f)).ok() && !a.validate().ok(),
          "validate() reports a trigger outside [0, length]");

    // The readers without a dependency are in the single header: BVH into a scene, .ani back and forth.
    const std::string bvh =
        "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n"
        " End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.5\n0 0 0\n2 4 6\n";
    anim::scene bvh_scene;
    auto imported = anim::io::import_bvh_text(bvh, "tiny.bvh", bvh_scene);
    check(imported.ok() && imported->root && imported->root->name() == "Hips", "BVH import");
    if (imported.ok() && imported->root) {
        anim::animation_controller c(bvh_scene, *imported->root);
        c.play_new(anim::animation_parameters(imported->animations[0]));
        check(c.update(0.25f) && near(imported->root->position(), glm::vec3(1, 2, 3)), "BVH clip plays");
        auto bytes = anim::io::write_ani(*imported->animations[0]);
        auto back = bytes.ok() ? anim::io::read_ani(*bytes, "tiny.ani")
                               : anim::result<std::shared_ptr<anim::animation>>(bytes.error());
        check(back.ok() && (*back)->transform_tracks().size() == 1, ".ani round trip");
    }

    if (failures == 0) std::puts("single header: all checks passed");
    return failures == 0 ? 0 : 1;
}
