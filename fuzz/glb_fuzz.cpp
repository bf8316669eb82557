// libFuzzer target: anim::io::import_gltf_memory on arbitrary bytes (GLB when they start
// with "glTF", glTF JSON otherwise) must return a value or an error, never crash; a failed
// import must leave the scene untouched.
#include <anim/io/gltf.hpp>

#include <cstddef>
#include <cstdint>
#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    anim::scene scene;
    // No base directory: external buffer URIs must not reach the file system.
    auto r = anim::io::import_gltf_memory(std::as_bytes(std::span(data, size)), "fuzz.glb", "/nonexistent-anim-fuzz",
                                          scene, scene.root());
    if (!r.ok() && scene.root().child_count() != 0) std::abort();
    return 0;
}
