// The clip that variant_kinds_test.cpp plays, built in this unit only: its string and vec2
// tracks get their sampling and blending functions here, and the controller in the other
// unit calls them through the tracks (docs/benchmarks.md, "Compile time").

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include <memory>
#include <string>

namespace anim_test {

/// Length 1 s: "label" (string, step) idle at 0, run at 0.5; "offset" (vec2, linear) from
/// (0, 0) at 0 to (2, 4) at 1.
std::shared_ptr<anim::animation> make_label_clip() {
    auto clip = std::make_shared<anim::animation>("labels");
    if (!clip->set_length(1.0f)) return nullptr;
    auto label = clip->add_variant_track<std::string>("@/Variables/label", anim::interpolation::step);
    auto offset = clip->add_variant_track<glm::vec2>("@/Variables/offset");
    if (!label || !offset) return nullptr;
    if (!label->add_key(0.0f, std::string("idle")) || !label->add_key(0.5f, std::string("run"))) return nullptr;
    if (!offset->add_key(0.0f, glm::vec2(0.0f)) || !offset->add_key(1.0f, glm::vec2(2.0f, 4.0f))) return nullptr;
    return clip;
}

}  // namespace anim_test

TEST_CASE("the label clip holds a string and a vec2 track") {
    const auto clip = anim_test::make_label_clip();
    REQUIRE(clip);
    REQUIRE(clip->variant_tracks().size() == 2);
    const auto& label = clip->variant_tracks()[0];
    CHECK(std::string(label.type_name()) == "string");
    CHECK(label.holds<std::string>());
    CHECK(label.effective_mode() == anim::interpolation::step);
    CHECK(std::get<std::string>(label.value(1)) == "run");
    const auto& offset = clip->variant_tracks()[1];
    CHECK(std::string(offset.type_name()) == "vec2");
    CHECK(std::get<glm::vec2>(offset.value(1)) == glm::vec2(2.0f, 4.0f));
}
