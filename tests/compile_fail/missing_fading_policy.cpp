// Must not compile: a bundle without a `fading` member type.
#include <anim/anim.hpp>

struct no_fading {
    using scheduling = anim::default_scheduling;
    using blending = anim::default_blending;
    static constexpr bool defer_bone_evaluation = false;
};

int main() {
    anim::scene scene;
    anim::basic_embedded_controller<anim::default_value_types, no_fading> controller(scene, scene.root());
    return static_cast<int>(controller.get_num_animations());
}
