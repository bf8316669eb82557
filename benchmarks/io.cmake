# Importer benchmark: needs assimp and the assimp test models (01_01.bvh).
include(${PROJECT_SOURCE_DIR}/cmake/anim_io_dependencies.cmake)
if(ANIM_HAVE_ASSIMP AND ANIM_ASSIMP_MODELS_DIR)
  add_executable(import_bench ${CMAKE_CURRENT_SOURCE_DIR}/import_bench.cpp)
  target_link_libraries(import_bench PRIVATE anim::anim anim_warnings assimp::assimp benchmark::benchmark
                                             benchmark::benchmark_main)
  target_compile_definitions(import_bench PRIVATE "ANIM_ASSIMP_MODELS_DIR=\"${ANIM_ASSIMP_MODELS_DIR}\"")
else()
  message(STATUS "anim: import_bench skipped (needs assimp and assimp-testmodels)")
endif()

# Compact clip sampling against float clips of 01_01.bvh (the BVH reader needs no assimp).
if(ANIM_ASSIMP_MODELS_DIR)
  add_executable(compact_bench ${CMAKE_CURRENT_SOURCE_DIR}/compact_bench.cpp)
  target_link_libraries(compact_bench PRIVATE anim::anim anim_warnings benchmark::benchmark)
  target_compile_definitions(compact_bench PRIVATE "ANIM_ASSIMP_MODELS_DIR=\"${ANIM_ASSIMP_MODELS_DIR}\"")
  # ozz-animation 0.16 as the peer when ANIM_OZZ_ROOT points at it (the same look-up as
  # crowd_bench's in CMakeLists.txt; the results are cached, so it runs once).
  find_path(ANIM_OZZ_INCLUDE_DIR ozz/animation/runtime/sampling_job.h HINTS ${ANIM_OZZ_ROOT} PATH_SUFFIXES include)
  find_library(ANIM_OZZ_ANIMATION_LIBRARY ozz_animation HINTS ${ANIM_OZZ_ROOT} PATH_SUFFIXES lib lib64)
  find_library(ANIM_OZZ_OFFLINE_LIBRARY ozz_animation_offline HINTS ${ANIM_OZZ_ROOT} PATH_SUFFIXES lib lib64)
  find_library(ANIM_OZZ_BASE_LIBRARY ozz_base HINTS ${ANIM_OZZ_ROOT} PATH_SUFFIXES lib lib64)
  if(ANIM_OZZ_INCLUDE_DIR AND ANIM_OZZ_ANIMATION_LIBRARY AND ANIM_OZZ_OFFLINE_LIBRARY AND ANIM_OZZ_BASE_LIBRARY)
    target_sources(compact_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/compact_ozz.cpp)
    target_include_directories(compact_bench SYSTEM PRIVATE ${ANIM_OZZ_INCLUDE_DIR})
    target_link_libraries(compact_bench PRIVATE ${ANIM_OZZ_OFFLINE_LIBRARY} ${ANIM_OZZ_ANIMATION_LIBRARY}
                                                ${ANIM_OZZ_BASE_LIBRARY})
    target_compile_definitions(compact_bench PRIVATE ANIM_BENCH_HAS_OZZ)
  endif()
else()
  message(STATUS "anim: compact_bench skipped (needs assimp-testmodels)")
endif()
