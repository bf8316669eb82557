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
  target_link_libraries(compact_bench PRIVATE anim::anim anim_warnings benchmark::benchmark benchmark::benchmark_main)
  target_compile_definitions(compact_bench PRIVATE "ANIM_ASSIMP_MODELS_DIR=\"${ANIM_ASSIMP_MODELS_DIR}\"")
else()
  message(STATUS "anim: compact_bench skipped (needs assimp-testmodels)")
endif()
