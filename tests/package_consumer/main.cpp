// The consumer project's program: anything that includes <anim/anim.hpp> and links anim::anim.
#include <anim/anim.hpp>

#include <cmath>
#include <cstdio>

int main() {
    anim::animation a("consumer");
    if (!a.set_length(1.0f)) return 1;
    anim::transform_track& root = a.add_transform_track("");
    if (!root.add_key({0.0f, {0, 0, 0}}) || !root.add_key({1.0f, {2, 0, 0}})) return 2;
    anim::transform_hint hint;
    const float x = root.sample(0.25f, a.length(), false, hint).position.x;
    if (std::fabs(x - 0.5f) > 1e-5f) {
        std::fprintf(stderr, "expected x = 0.5 at t = 0.25, got %f\n", x);
        return 3;
    }
    std::puts("anim consumer: ok");
    return 0;
}
