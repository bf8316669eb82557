find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "anim: Google Benchmark not found, benchmarks skipped")
  return()
endif()
find_package(Threads REQUIRED)

# import_bench needs assimp and its test models (optional dependencies, see io.cmake).
include(${CMAKE_CURRENT_SOURCE_DIR}/io.cmake)

# Micro-benchmarks: one file each, Google Benchmark's own main().
foreach(name sampling_bench controller_bench)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE anim::anim anim_warnings benchmark::benchmark benchmark::benchmark_main)
endforeach()

# Scenario benchmarks: their own main() prints ns per item and ratios to the in-run peer
# (ratio_report.hpp). See docs/benchmarks.md.
# Blend spaces against the same crowd without them (docs/benchmarks.md, "Blend spaces").
add_executable(blend_space_bench blend_space_bench.cpp)
target_link_libraries(blend_space_bench PRIVATE anim::anim anim_warnings benchmark::benchmark)

add_executable(crowd_bench crowd_bench.cpp)
target_link_libraries(crowd_bench PRIVATE anim::anim anim_warnings benchmark::benchmark Threads::Threads)
# Bone masks on the same crowd, with against without (docs/benchmarks.md, "Bone masks").
add_executable(mask_bench mask_bench.cpp)
target_link_libraries(mask_bench PRIVATE anim::anim anim_warnings benchmark::benchmark Threads::Threads)
# Root motion on vs off on the same crowd (docs/root_motion.md, "Cost").
add_executable(root_motion_bench root_motion_bench.cpp)
target_link_libraries(root_motion_bench PRIVATE anim::anim anim_warnings benchmark::benchmark Threads::Threads)
# The cost of a sync group on the same crowd (docs/sync.md).
add_executable(sync_bench sync_bench.cpp)
target_link_libraries(sync_bench PRIVATE anim::anim anim_warnings benchmark::benchmark Threads::Threads)

# ozz-animation, the crowd's peer, has no Debian package: build it yourself and point
# ANIM_OZZ_ROOT at its install prefix (include/ozz, lib/libozz_animation*), see
# docs/benchmarks.md, "ozz-animation as a peer". Its headers are SYSTEM includes, so that our
# warnings-as-errors do not apply to them.
set(ANIM_OZZ_ROOT "" CACHE PATH "install prefix of ozz-animation for crowd_bench (optional)")
find_path(ANIM_OZZ_INCLUDE_DIR ozz/animation/runtime/sampling_job.h HINTS ${ANIM_OZZ_ROOT} PATH_SUFFIXES include)
find_library(ANIM_OZZ_ANIMATION_LIBRARY ozz_animation HINTS ${ANIM_OZZ_ROOT} PATH_SUFFIXES lib lib64)
find_library(ANIM_OZZ_OFFLINE_LIBRARY ozz_animation_offline HINTS ${ANIM_OZZ_ROOT} PATH_SUFFIXES lib lib64)
find_library(ANIM_OZZ_BASE_LIBRARY ozz_base HINTS ${ANIM_OZZ_ROOT} PATH_SUFFIXES lib lib64)
if(ANIM_OZZ_INCLUDE_DIR AND ANIM_OZZ_ANIMATION_LIBRARY AND ANIM_OZZ_OFFLINE_LIBRARY AND ANIM_OZZ_BASE_LIBRARY)
  target_sources(crowd_bench PRIVATE crowd_ozz.cpp)
  target_include_directories(crowd_bench SYSTEM PRIVATE ${ANIM_OZZ_INCLUDE_DIR})
  target_link_libraries(crowd_bench PRIVATE ${ANIM_OZZ_OFFLINE_LIBRARY} ${ANIM_OZZ_ANIMATION_LIBRARY} ${ANIM_OZZ_BASE_LIBRARY})
  target_compile_definitions(crowd_bench PRIVATE ANIM_BENCH_HAS_OZZ)
  message(STATUS "anim: ozz-animation found in ${ANIM_OZZ_INCLUDE_DIR}, crowd_bench measures it")
else()
  message(STATUS "anim: ozz-animation not found (set ANIM_OZZ_ROOT), crowd_bench runs without it")
endif()

# The node scenario's peers are optional and found through pkg-config; each one is its own
# translation unit so that its headers (system includes, not held to our warnings) stay apart.
add_executable(node_scenario_bench node_scenario_bench.cpp)
target_link_libraries(node_scenario_bench PRIVATE anim::anim anim_warnings benchmark::benchmark)
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(ANIM_OGRE QUIET IMPORTED_TARGET OGRE>=1.12)
  pkg_check_modules(ANIM_OSG QUIET IMPORTED_TARGET openscenegraph-osgAnimation>=3.6 openscenegraph-osgUtil openscenegraph-osg)
endif()
if(ANIM_OGRE_FOUND)
  target_sources(node_scenario_bench PRIVATE node_scenario_ogre.cpp)
  target_link_libraries(node_scenario_bench PRIVATE PkgConfig::ANIM_OGRE)
  target_compile_definitions(node_scenario_bench PRIVATE ANIM_BENCH_HAS_OGRE)
else()
  message(STATUS "anim: Ogre 1.12 (pkg-config OGRE) not found, node_scenario_bench runs without it")
endif()
if(ANIM_OSG_FOUND)
  target_sources(node_scenario_bench PRIVATE node_scenario_osg.cpp)
  target_link_libraries(node_scenario_bench PRIVATE PkgConfig::ANIM_OSG)
  target_compile_definitions(node_scenario_bench PRIVATE ANIM_BENCH_HAS_OSG)
else()
  message(STATUS "anim: osgAnimation 3.6 (pkg-config openscenegraph-osgAnimation) not found, node_scenario_bench runs without it")
endif()

# One translation unit that includes the single header and instantiates one controller; built
# by scripts/compile_time.sh to measure compile time, not part of the default build.
add_library(anim_compile_time_tu OBJECT EXCLUDE_FROM_ALL compile_time_tu.cpp)
target_include_directories(anim_compile_time_tu PRIVATE ${PROJECT_SOURCE_DIR}/single_include)
target_link_libraries(anim_compile_time_tu PRIVATE anim_warnings Boost::headers)
if(TARGET glm::glm)
  target_link_libraries(anim_compile_time_tu PRIVATE glm::glm)
endif()
target_compile_features(anim_compile_time_tu PRIVATE cxx_std_20)
