cmake_minimum_required(VERSION 3.20)
project(anim VERSION 0.1.0 LANGUAGES CXX)

# Options default on only when anim is the top-level project, so add_subdirectory users get
# just the library target.
set(ANIM_TOP_LEVEL OFF)
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(ANIM_TOP_LEVEL ON)
endif()
# Tests and benchmarks default on only when their framework is installed, so configuring a
# fresh checkout never fails for want of doctest or Google Benchmark (docs/install.md).
set(ANIM_TESTS_DEFAULT OFF)
set(ANIM_BENCHMARKS_DEFAULT OFF)
if(ANIM_TOP_LEVEL AND NOT DEFINED ANIM_BUILD_TESTS)
  find_package(doctest QUIET)
  if(doctest_FOUND)
    set(ANIM_TESTS_DEFAULT ON)
  else()
    message(STATUS "anim: doctest not found, tests disabled (install doctest-dev, or pass -DANIM_BUILD_TESTS=OFF to silence this)")
  endif()
endif()
if(ANIM_TOP_LEVEL AND NOT DEFINED ANIM_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    set(ANIM_BENCHMARKS_DEFAULT ON)
  else()
    message(STATUS "anim: Google Benchmark not found, benchmarks disabled (install libbenchmark-dev)")
  endif()
endif()
option(ANIM_BUILD_TESTS "Build the anim test suite (needs doctest)" ${ANIM_TESTS_DEFAULT})
option(ANIM_BUILD_BENCHMARKS "Build the anim benchmarks (needs Google Benchmark)" ${ANIM_BENCHMARKS_DEFAULT})
option(ANIM_BUILD_EXAMPLES "Build the anim examples" ${ANIM_TOP_LEVEL})
option(ANIM_INSTALL "Generate the install target" ${ANIM_TOP_LEVEL})
option(ANIM_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang only)" OFF)

# GNUInstallDirs must come before CMAKE_INSTALL_INCLUDEDIR is used below (an empty value would
# export an install interface without include directory).
include(GNUInstallDirs)

# GLM: its CMake package when there is one, else the headers must be on the default include
# path (as with Debian's libglm-dev). The installed package config repeats the same choice.
find_package(glm CONFIG QUIET)
find_package(Boost 1.70 REQUIRED)

add_library(anim INTERFACE)
add_library(anim::anim ALIAS anim)
target_compile_features(anim INTERFACE cxx_std_20)
target_include_directories(anim INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set(ANIM_USES_GLM_TARGET OFF)
if(TARGET glm::glm)
  target_link_libraries(anim INTERFACE glm::glm)
  set(ANIM_USES_GLM_TARGET ON)
endif()
target_link_libraries(anim INTERFACE Boost::headers)

# Warnings are errors in the project's own targets, never forced on consumers.
add_library(anim_warnings INTERFACE)
target_compile_options(anim_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang,AppleClang>:-Wall -Wextra -Wpedantic -Werror>
  $<$<CXX_COMPILER_ID:MSVC>:/W4 /WX>)

if(ANIM_INSTALL)
  include(CMakePackageConfigHelpers)
  install(TARGETS anim EXPORT animTargets)
  install(DIRECTORY include/anim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT animTargets NAMESPACE anim:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/anim)
  configure_package_config_file(cmake/animConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/animConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/anim)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/animConfigVersion.cmake
    COMPATIBILITY SameMajorVersion ARCH_INDEPENDENT)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/animConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/animConfigVersion.cmake
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/anim)
  # pkg-config for build systems other than CMake. Header-only, so it goes to the
  # architecture-independent datadir; relative to ${prefix} so the install can be moved.
  configure_file(cmake/anim.pc.in ${CMAKE_CURRENT_BINARY_DIR}/anim.pc @ONLY)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/anim.pc DESTINATION ${CMAKE_INSTALL_DATADIR}/pkgconfig)
endif()

if(ANIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ANIM_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(ANIM_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(ANIM_BUILD_FUZZERS)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    add_subdirectory(fuzz)
  else()
    message(WARNING "ANIM_BUILD_FUZZERS needs clang (libFuzzer); the fuzzers are not built")
  endif()
endif()
