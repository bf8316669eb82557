# The snapshot reader fuzzer (fuzz/snapshot_fuzz.cpp). Include this file from the fuzzer
# directory's CMakeLists.txt when fuzzers are enabled and the compiler is clang:
#   include(${CMAKE_CURRENT_LIST_DIR}/snapshot.cmake)
# It needs the anim and anim_warnings targets of the top-level CMakeLists.txt.
#   ./anim_snapshot_fuzz -max_total_time=60 <corpus-dir> <repo>/fuzz/corpus/snapshot
add_executable(anim_snapshot_fuzz ${CMAKE_CURRENT_LIST_DIR}/snapshot_fuzz.cpp)
target_compile_options(anim_snapshot_fuzz PRIVATE -g -O1 -fsanitize=fuzzer,address,undefined
                       -fno-sanitize-recover=all -fno-omit-frame-pointer)
target_link_options(anim_snapshot_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(anim_snapshot_fuzz PRIVATE anim::anim anim_warnings)
