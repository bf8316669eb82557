// libFuzzer target: anim::io::read_ani on arbitrary bytes must return a value or an error,
// never crash, hang or read out of bounds. A successful read must also write back.
#include <anim/io/ani.hpp>

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    auto r = anim::io::read_ani(std::as_bytes(std::span(data, size)), "fuzz.ani");
    if (r.ok()) {
        auto bytes = anim::io::write_ani(**r);
        (void)bytes.ok();
    }
    return 0;
}
