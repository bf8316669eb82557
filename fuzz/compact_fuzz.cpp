// libFuzzer target for the compact clip reader (docs/compact_clips.md, "Binary form").
// Checked on every input:
// - nothing crashes, leaks or hits UB (build with -fsanitize=fuzzer,address,undefined), and
//   no allocation exceeds what the input's size can justify (libFuzzer's -rss_limit_mb);
// - a rejected input has a message naming the byte offset, or the frame group, track or key
//   whose values are wrong;
// - an accepted input is written back byte for byte, its bytes() is the input's size, and
//   sampling every track at a spread of times, forward, backward, looped and not, gives
//   finite values and unit rotations, and the same values through one kept context as
//   through a fresh one (the context's same-segment shortcut changes nothing).

#include <anim/io/compact.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

namespace {

[[noreturn]] void violated(const char* what, const std::string& detail = {}) {
    std::fprintf(stderr, "compact_fuzz: invariant violated: %s %s\n", what, detail.c_str());
    std::abort();
}

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view input(reinterpret_cast<const char*>(data), size);
    const auto clip = anim::io::read_compact_binary(input);
    if (!clip) {
        const std::string& m = clip.error().message();
        if (m.find("offset ") == std::string::npos && m.find("track ") == std::string::npos &&
            m.find("key ") == std::string::npos && m.find("frame group ") == std::string::npos)
            violated("error without a position", clip.error().message());
        return 0;
    }
    const auto written = anim::io::write_compact_binary(*clip);
    if (!written) violated("accepted clip does not write", written.error().message());
    if (*written != input) violated("not reproduced byte for byte");
    if (clip->bytes() != size) violated("bytes() differs from the input's size");

    auto context = clip->make_context();
    std::vector<anim::transform> out(clip->track_count()), fresh(clip->track_count());
    const float length = clip->length();
    const float times[] = {0.0f,          0.25f * length, 0.5f * length, length,
                           0.1f * length, -1.0f,          length * 2.0f, std::nanf("")};
    for (bool looped : {false, true})
        for (float t : times) {
            if (!clip->sample(t, context, out, looped)) violated("sample refused matching spans");
            auto once = clip->make_context();
            if (!clip->sample(t, once, fresh, looped)) violated("sample refused a fresh context");
            for (std::size_t k = 0; k < out.size(); ++k)
                if (!(out[k].position == fresh[k].position) || !(out[k].rotation == fresh[k].rotation) ||
                    !(out[k].scale == fresh[k].scale))
                    violated("a kept context differs from a fresh one");
            for (const anim::transform& x : out) {
                const float n = glm::dot(x.rotation, x.rotation);
                if (!finite(x.position) || !finite(x.scale) || !(std::abs(n - 1.0f) < 1e-3f))
                    violated("non-finite or non-unit sample");
            }
        }
    return 0;
}
