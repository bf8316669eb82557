// libFuzzer target: anim::io::import_bvh_text on arbitrary text must return a value or an
// error, never crash, hang or read out of bounds; a failed import leaves the scene untouched,
// a successful one has the root node and one animation with unit rotations.
#include <anim/io/bvh.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    anim::scene scene;
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    auto r = anim::io::import_bvh_text(text, "fuzz.bvh", scene, scene.root());
    if (!r.ok()) {
        if (scene.root().child_count() != 0) std::abort();
        return 0;
    }
    if (!r->root || r->animations.size() != 1) std::abort();
    for (const auto& t : r->animations[0]->transform_tracks())
        for (const auto& q : t.rotations())
            if (!(std::abs(glm::length(q) - 1.0f) < 1e-3f)) std::abort();
    return 0;
}
