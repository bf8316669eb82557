// Must not compile: the blending policy's lerp lacks the `step` and channel parameters. The controller's
// declaration must say so in one message (tests/compile_fail/expect_error.cmake checks it).
#include <anim/anim.hpp>

struct two_argument_blending {
    template <class T>
    static void lerp(T& current, const T& sample, float weight) {
        current = weight > 0.5f ? sample : current;
    }
    template <class T, class Channel>
    static void add(T&, const T&, const T&, float, Channel) {}
};
struct bad_policies : anim::default_policies {
    using blending = two_argument_blending;
};

int main() {
    anim::scene scene;
    anim::basic_embedded_controller<anim::default_value_types, bad_policies> controller(scene, scene.root());
    return static_cast<int>(controller.get_num_animations());
}
