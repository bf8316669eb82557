# A minimal project that uses anim the two supported ways (see tests/CMakeLists.txt):
#   -DANIM_CONSUMER_MODE=package       find_package(anim CONFIG REQUIRED) from an installed copy
#   -DANIM_CONSUMER_MODE=subdirectory  add_subdirectory(<anim source>) with -DANIM_SOURCE_DIR
cmake_minimum_required(VERSION 3.20)
project(anim_consumer LANGUAGES CXX)

set(ANIM_CONSUMER_MODE "package" CACHE STRING "package or subdirectory")

if(ANIM_CONSUMER_MODE STREQUAL "package")
  find_package(anim 0.1 CONFIG REQUIRED)
  if(ANIM_EXPECTED_PREFIX)
    # Make sure the copy under test was found, and that it points at installed headers.
    file(REAL_PATH "${anim_DIR}" found_dir)
    file(REAL_PATH "${ANIM_EXPECTED_PREFIX}" expected_prefix)
    string(FIND "${found_dir}" "${expected_prefix}/" at)
    if(NOT at EQUAL 0)
      message(FATAL_ERROR "found anim in ${anim_DIR}, expected it under ${ANIM_EXPECTED_PREFIX}")
    endif()
    get_target_property(include_dirs anim::anim INTERFACE_INCLUDE_DIRECTORIES)
    if(NOT include_dirs OR NOT EXISTS "${include_dirs}/anim/anim.hpp")
      message(FATAL_ERROR "anim::anim has no usable include directory: '${include_dirs}'")
    endif()
  endif()
elseif(ANIM_CONSUMER_MODE STREQUAL "subdirectory")
  add_subdirectory(${ANIM_SOURCE_DIR} anim)
  # As a subproject anim must add only its library, not its tests, examples or benchmarks.
  foreach(target anim_tests single_header_program sample_animation)
    if(TARGET ${target})
      message(FATAL_ERROR "add_subdirectory(anim) created the project target ${target}")
    endif()
  endforeach()
else()
  message(FATAL_ERROR "ANIM_CONSUMER_MODE must be package or subdirectory")
endif()

if(NOT TARGET anim::anim)
  message(FATAL_ERROR "anim::anim is not defined")
endif()

# The optional executors: the std::thread pool needs a thread library; the oneTBB one is used
# when TBB is found.
find_package(Threads REQUIRED)
find_package(TBB CONFIG QUIET)

add_executable(anim_consumer main.cpp)
target_link_libraries(anim_consumer PRIVATE anim::anim Threads::Threads)
if(TARGET TBB::tbb)
  target_link_libraries(anim_consumer PRIVATE TBB::tbb)
  target_compile_definitions(anim_consumer PRIVATE ANIM_CONSUMER_HAS_TBB)
  message(STATUS "anim consumer: with the oneTBB executor")
endif()
