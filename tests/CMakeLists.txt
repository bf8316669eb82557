find_package(doctest REQUIRED)
find_package(Threads REQUIRED)

# Every tests/*_test.cpp joins one doctest executable; add a file, re-run cmake, done.
file(GLOB ANIM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(anim_tests main.cpp ${ANIM_TEST_SOURCES})
target_link_libraries(anim_tests PRIVATE anim::anim anim_warnings doctest::doctest Threads::Threads)
target_include_directories(anim_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME anim_tests COMMAND anim_tests)
# Unity groups (docs/benchmarks.md, "Compile time"): every test file instantiates the same
# controller, so compiling a few files per unit does that work once per group instead of once
# per file: the suite builds in about a third of the CPU time. Files in one group must not
# define the same file-local name; a file in no group (a new one, say) is compiled on its own
# (variant_kinds_test is in none on purpose: it plays tracks created only in another unit).
option(ANIM_TESTS_UNITY_BUILD "Compile the anim_tests sources in a few unity groups" ON)
if(ANIM_TESTS_UNITY_BUILD)
  set_target_properties(anim_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
  set(anim_test_groups
      "resource_channels scene_foreign_adapters controller_api controller_extension controller_replication controller_allocation controller_diagrams controller_order snapshot_controller_state"
      "scene_embedded controller_binding resource_limits policy_concepts resource_channels_binding controller_update controller_property controller_safety controller_sampling_plan controller_root_motion blend_sync"
      "adapter_conformance resource_tracks executor_allocation controller_finite snapshot controller_time io_ani io_assimp io_gltf controller_sync controller_mask"
      "resource_sampling executor executor_update resource_validation resource_fast_slerp scene_reflection variant_kinds_clip soa_sampling controller_rename scene_scale controller_move blend_space root_motion_sync controller_fused"
      "io_bvh io_import io_limits io_skinning scene_skinning scene_storage resource_key_reduction resource_compact bone_lanes"
      "controller_compact")
  set(anim_group_number 0)
  foreach(group IN LISTS anim_test_groups)
    math(EXPR anim_group_number "${anim_group_number} + 1")
    string(REPLACE " " ";" group "${group}")
    foreach(name IN LISTS group)
      if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${name}_test.cpp)
        set_source_files_properties(${name}_test.cpp PROPERTIES UNITY_GROUP anim_tests_${anim_group_number})
      endif()
    endforeach()
  endforeach()
endif()
# The scalar fallback of the SSE2 paths (fast_slerp, the 4-wide plan blocks), forced on x86
# too, against the same expectations (docs/benchmarks.md, "What changed, and why this way").
add_executable(anim_tests_scalar main.cpp soa_sampling_test.cpp resource_fast_slerp_test.cpp)
target_link_libraries(anim_tests_scalar PRIVATE anim::anim anim_warnings doctest::doctest Threads::Threads)
target_include_directories(anim_tests_scalar PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(anim_tests_scalar PRIVATE ANIM_FAST_SLERP_SSE=0)
add_test(NAME anim_tests_scalar COMMAND anim_tests_scalar)
# Importers (anim/io) and their optional dependencies.
include(${CMAKE_CURRENT_SOURCE_DIR}/io.cmake)

# Optional foreign scene graphs: their adapter tests are compiled in when the library is found.
find_package(assimp CONFIG QUIET)
if(TARGET assimp::assimp)
  target_link_libraries(anim_tests PRIVATE assimp::assimp)
  target_compile_definitions(anim_tests PRIVATE ANIM_HAVE_ASSIMP)
endif()
# oneTBB: the tests of anim/executors/tbb.hpp are compiled in when it is found.
find_package(TBB CONFIG QUIET)
if(TARGET TBB::tbb)
  target_link_libraries(anim_tests PRIVATE TBB::tbb)
  target_compile_definitions(anim_tests PRIVATE ANIM_HAVE_TBB)
endif()
find_package(OpenSceneGraph QUIET COMPONENTS osg)
if(OpenSceneGraph_FOUND)
  target_include_directories(anim_tests SYSTEM PRIVATE ${OPENSCENEGRAPH_INCLUDE_DIRS})
  target_link_libraries(anim_tests PRIVATE ${OPENSCENEGRAPH_LIBRARIES})
  target_compile_definitions(anim_tests PRIVATE ANIM_HAVE_OSG)
endif()

# --- Repository infrastructure ---------------------------------------------------------------
# These tests keep the generated single header, the README and the install rules honest.

set(ANIM_ROOT_DIR ${PROJECT_SOURCE_DIR})

# (a) single_include/anim/anim.hpp must be what scripts/amalgamate.cmake generates from the
# current headers. `cmake --build <dir> --target anim_amalgamate` regenerates it.
add_test(NAME single_include_fresh
         COMMAND ${CMAKE_COMMAND} -DCHECK=ON -P ${ANIM_ROOT_DIR}/scripts/amalgamate.cmake)
add_custom_target(anim_amalgamate
                  COMMAND ${CMAKE_COMMAND} -P ${ANIM_ROOT_DIR}/scripts/amalgamate.cmake
                  WORKING_DIRECTORY ${ANIM_ROOT_DIR}
                  COMMENT "Regenerating single_include/anim/anim.hpp"
                  VERBATIM)

# (b) A program that sees only single_include/ (not include/) plus GLM and Boost, built once
# as is and once with exceptions disabled (the library must not need them).
function(anim_single_header_program name)
  add_executable(${name} single_include/single_header_program.cpp)
  target_compile_features(${name} PRIVATE cxx_std_20)
  target_compile_options(${name} PRIVATE ${ARGN})
  target_include_directories(${name} PRIVATE ${ANIM_ROOT_DIR}/single_include)
  if(TARGET glm::glm)
    target_link_libraries(${name} PRIVATE glm::glm)
  endif()
  target_link_libraries(${name} PRIVATE Boost::headers anim_warnings)
  add_test(NAME ${name} COMMAND ${name})
endfunction()
anim_single_header_program(single_header_program)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  anim_single_header_program(single_header_program_noexcept -fno-exceptions)
endif()

# (c) The README's first ```cpp block, extracted at configure time, compiled and run. Editing
# README.md re-runs the configure step; #line maps compiler messages back to README.md.
set(ANIM_README ${ANIM_ROOT_DIR}/README.md)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${ANIM_README})
file(READ ${ANIM_README} anim_readme)
string(REPLACE "\r\n" "\n" anim_readme "${anim_readme}")
string(REGEX MATCH "(^|\n)```cpp[ \t]*\n" anim_fence "${anim_readme}")
if(anim_fence STREQUAL "")
  message(FATAL_ERROR "README.md has no ```cpp code block for the readme_example test")
endif()
string(FIND "${anim_readme}" "${anim_fence}" anim_fence_at)
string(LENGTH "${anim_fence}" anim_fence_len)
math(EXPR anim_code_at "${anim_fence_at} + ${anim_fence_len}")
string(SUBSTRING "${anim_readme}" ${anim_code_at} -1 anim_code)
string(FIND "${anim_code}" "\n```" anim_code_end)
if(anim_code_end EQUAL -1)
  message(FATAL_ERROR "README.md: the first ```cpp code block is not closed")
endif()
math(EXPR anim_code_end "${anim_code_end} + 1")
string(SUBSTRING "${anim_code}" 0 ${anim_code_end} anim_code)
string(SUBSTRING "${anim_readme}" 0 ${anim_code_at} anim_before_code)
string(REGEX MATCHALL "\n" anim_newlines "${anim_before_code}")
list(LENGTH anim_newlines anim_code_line)
math(EXPR anim_code_line "${anim_code_line} + 1")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/readme_example.cpp.in
     "#line ${anim_code_line} \"${ANIM_README}\"\n${anim_code}")
# configure_file only touches the output when the text changed: no needless rebuilds.
configure_file(${CMAKE_CURRENT_BINARY_DIR}/readme_example.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/readme_example.cpp
               COPYONLY)
add_executable(readme_example ${CMAKE_CURRENT_BINARY_DIR}/readme_example.cpp)
target_link_libraries(readme_example PRIVATE anim::anim anim_warnings)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  # Users paste it into stricter builds than ours: the header check's warnings.
  target_compile_options(readme_example PRIVATE -Wshadow -Wconversion -Wold-style-cast)
endif()
add_test(NAME readme_example COMMAND readme_example)

# (d) Consumers: find_package(anim) against an installed copy, and add_subdirectory.
set(ANIM_CONSUMER_ARGS
    -DANIM_SOURCE_DIR=${ANIM_ROOT_DIR}
    -DANIM_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/package_consumer
    -DCONFIG=$<CONFIG>
    "-DGENERATOR=${CMAKE_GENERATOR}"
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER})
if(CMAKE_MAKE_PROGRAM)
  list(APPEND ANIM_CONSUMER_ARGS -DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM})
endif()
if(CMAKE_PREFIX_PATH)
  # Forwarded so the consumer finds GLM/Boost where this build did ('|' survives ctest).
  string(REPLACE ";" "|" anim_prefix_path "${CMAKE_PREFIX_PATH}")
  list(APPEND ANIM_CONSUMER_ARGS "-DPREFIX_PATH=${anim_prefix_path}")
endif()
if(ANIM_INSTALL)
  add_test(NAME package_config
           COMMAND ${CMAKE_COMMAND} ${ANIM_CONSUMER_ARGS} -DMODE=package
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_config
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/package_consumer/run_consumer.cmake)
  set_tests_properties(package_config PROPERTIES TIMEOUT 600)
endif()
add_test(NAME package_subdirectory
         COMMAND ${CMAKE_COMMAND} ${ANIM_CONSUMER_ARGS} -DMODE=subdirectory
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_subdirectory
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/package_consumer/run_consumer.cmake)
set_tests_properties(package_subdirectory PROPERTIES TIMEOUT 600)

# The examples must keep running (the examples directory is added after this one;
# add_test resolves the target name at generate time).
if(ANIM_BUILD_EXAMPLES)
  foreach(example sample_animation synthetic_demo parallel_bones reflected_component)
    if(EXISTS ${ANIM_ROOT_DIR}/examples/${example}.cpp)
      add_test(NAME example_${example} COMMAND ${example})
    endif()
  endforeach()
  # Examples with optional dependencies register their tests in examples/CMakeLists.txt.
endif()

# (e) Configuring anim as the top-level project must work without doctest: the test option
# then defaults to off (with a message) instead of failing.
add_test(NAME configure_without_doctest
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${ANIM_ROOT_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/configure_without_doctest
                 -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/configure_without_doctest.cmake)
set_tests_properties(configure_without_doctest PROPERTIES
                     PASS_REGULAR_EXPRESSION "doctest not found, tests disabled"
                     FAIL_REGULAR_EXPRESSION "CMake Error")

# (f) Every public header compiles as its own translation unit under strict warnings, so a
# header that misses an include, or warns in a user's stricter build, fails here. The
# integration headers over assimp, tinygltf and OpenSceneGraph need those libraries and are
# compiled by their tests and examples instead; the oneTBB executor is checked here when TBB
# is found.
file(GLOB_RECURSE anim_public_headers RELATIVE ${ANIM_ROOT_DIR}/include CONFIGURE_DEPENDS
     ${ANIM_ROOT_DIR}/include/anim/*.hpp)
list(FILTER anim_public_headers EXCLUDE REGEX "^anim/(io/(assimp|gltf)|scene/adapters/(assimp|osg)_adapter)\\.hpp$")
if(NOT TARGET TBB::tbb)
  list(FILTER anim_public_headers EXCLUDE REGEX "^anim/executors/tbb\\.hpp$")
endif()
set(anim_header_check_sources "")
foreach(header IN LISTS anim_public_headers)
  string(MAKE_C_IDENTIFIER "${header}" id)
  set(source ${CMAKE_CURRENT_BINARY_DIR}/header_check/${id}.cpp)
  file(CONFIGURE OUTPUT ${source} CONTENT "#include <${header}>\n#include <${header}>  // include guard\n")
  list(APPEND anim_header_check_sources ${source})
endforeach()
add_library(anim_header_check OBJECT ${anim_header_check_sources})
target_link_libraries(anim_header_check PRIVATE anim::anim)
if(TARGET TBB::tbb)
  target_link_libraries(anim_header_check PRIVATE TBB::tbb)
endif()
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(anim_header_check PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                         -Wdouble-promotion -Wold-style-cast -Werror)
endif()

# (f2) Every code block of docs/ compiles (tests/doc_snippets/doc_snippets.cmake).
include(${CMAKE_CURRENT_SOURCE_DIR}/doc_snippets/doc_snippets.cmake)

add_test(NAME spdx_headers COMMAND ${CMAKE_COMMAND} -DROOT=${ANIM_ROOT_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/spdx_headers.cmake)
add_test(NAME docs_index COMMAND ${CMAKE_COMMAND} -DROOT=${ANIM_ROOT_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/docs_index.cmake)

# (g) Contracts as code: a broken policy bundle is rejected at the controller's declaration,
# with the first error naming what is missing.
set(anim_compile_fail_flags "-I${ANIM_ROOT_DIR}/include")
foreach(name_and_message
        "bad_blending_policy|blending policy needs 'static void lerp"
        "missing_fading_policy|the policy bundle has no member type 'fading'")
  string(REPLACE "|" ";" parts "${name_and_message}")
  list(GET parts 0 name)
  list(GET parts 1 expected)
  add_test(NAME compile_fail_${name}
           COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER} -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/compile_fail/${name}.cpp
                   "-DEXPECT=${expected}" "-DFLAGS=${anim_compile_fail_flags}"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/compile_fail/expect_error.cmake)
endforeach()

# (h) Separate compilation: units built with ANIM_SEPARATE_COMPILATION against anim::anim_compiled
# and against an implementation unit of the single header (docs/build_modes.md).
add_subdirectory(separate_compilation)
