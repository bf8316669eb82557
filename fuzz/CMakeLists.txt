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
