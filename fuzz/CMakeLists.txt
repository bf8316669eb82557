# libFuzzer targets (clang only; see docs/fuzzing.md). Enabled by -DANIM_BUILD_FUZZERS=ON.
# anim_add_fuzzer(<name> <source>) builds one target with the fuzzer, ASan and UBSan.
function(anim_add_fuzzer name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE anim::anim anim_warnings)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer
                                         -fno-sanitize-recover=all)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endfunction()

anim_add_fuzzer(controller_fuzz controller_fuzz.cpp)
anim_add_fuzzer(snapshot_fuzz snapshot_fuzz.cpp)
anim_add_fuzzer(compact_fuzz compact_fuzz.cpp)

# The readers of anim/io (binary .ani, BVH text); the GLB reader needs tinygltf.
anim_add_fuzzer(ani_fuzz ani_fuzz.cpp)
anim_add_fuzzer(bvh_fuzz bvh_fuzz.cpp)
include(${PROJECT_SOURCE_DIR}/cmake/anim_io_dependencies.cmake)
if(ANIM_HAVE_TINYGLTF)
  anim_add_fuzzer(glb_fuzz glb_fuzz.cpp)
  target_link_libraries(glb_fuzz PRIVATE TinyGLTF::TinyGLTF)
else()
  message(STATUS "anim: tinygltf not found; glb_fuzz skipped")
endif()
