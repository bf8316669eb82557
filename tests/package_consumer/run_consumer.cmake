# Driver of the package_config and package_subdirectory tests (run by ctest with cmake -P).
#
#   MODE=package       install the anim build tree into WORK_DIR/prefix with cmake --install,
#                      then build the consumer with find_package(anim CONFIG REQUIRED)
#   MODE=subdirectory  build the consumer with add_subdirectory(ANIM_SOURCE_DIR)
#
# Either way the consumer executable is run and must exit with 0.

cmake_minimum_required(VERSION 3.20)

foreach(var MODE ANIM_SOURCE_DIR ANIM_BINARY_DIR CONSUMER_SOURCE_DIR WORK_DIR GENERATOR)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "run_consumer.cmake: -D${var}=... is required")
  endif()
endforeach()

function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}): ${ARGN}")
  endif()
endfunction()

file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

set(config_args "")
if(CONFIG)
  set(config_args --config "${CONFIG}")
endif()

set(prefix_path "")
if(DEFINED PREFIX_PATH)
  string(REPLACE "|" ";" prefix_path "${PREFIX_PATH}")
endif()

set(configure_args -S "${CONSUMER_SOURCE_DIR}" -B "${WORK_DIR}/build" -G "${GENERATOR}"
                   "-DANIM_CONSUMER_MODE=${MODE}" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
if(CXX_COMPILER)
  list(APPEND configure_args "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}")
endif()
if(MAKE_PROGRAM)
  list(APPEND configure_args "-DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM}")
endif()
if(CONFIG)
  list(APPEND configure_args "-DCMAKE_BUILD_TYPE=${CONFIG}")
endif()

if(MODE STREQUAL "package")
  set(prefix "${WORK_DIR}/prefix")
  run_step("cmake --install" "${CMAKE_COMMAND}" --install "${ANIM_BINARY_DIR}" --prefix "${prefix}" ${config_args})
  if(NOT EXISTS "${prefix}/include/anim/anim.hpp")
    message(FATAL_ERROR "cmake --install did not install include/anim/anim.hpp into ${prefix}")
  endif()
  list(PREPEND prefix_path "${prefix}")
  list(APPEND configure_args "-DANIM_EXPECTED_PREFIX=${prefix}")
elseif(MODE STREQUAL "subdirectory")
  list(APPEND configure_args "-DANIM_SOURCE_DIR=${ANIM_SOURCE_DIR}")
else()
  message(FATAL_ERROR "run_consumer.cmake: unknown MODE '${MODE}' (package or subdirectory)")
endif()
if(prefix_path)
  list(APPEND configure_args "-DCMAKE_PREFIX_PATH=${prefix_path}")
endif()

run_step("configuring the consumer" "${CMAKE_COMMAND}" ${configure_args})
run_step("building the consumer" "${CMAKE_COMMAND}" --build "${WORK_DIR}/build" ${config_args})

set(exe "${WORK_DIR}/build/anim_consumer${CMAKE_EXECUTABLE_SUFFIX}")
if(CONFIG AND NOT EXISTS "${exe}")
  set(exe "${WORK_DIR}/build/${CONFIG}/anim_consumer${CMAKE_EXECUTABLE_SUFFIX}")
endif()
run_step("running the consumer" "${exe}")
message(STATUS "anim consumer (${MODE}) configured, built and ran")

# The installed pkg-config file must give flags that build the same consumer without CMake
# (with the thread pool executor; -pthread is the thread library it needs, as documented).
if(MODE STREQUAL "package" AND CXX_COMPILER)
  find_program(PKG_CONFIG_EXECUTABLE pkg-config)
  if(PKG_CONFIG_EXECUTABLE)
    set(ENV{PKG_CONFIG_PATH} "${prefix}/share/pkgconfig")
    execute_process(COMMAND "${PKG_CONFIG_EXECUTABLE}" --cflags anim
                    OUTPUT_VARIABLE pc_cflags RESULT_VARIABLE rc OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "pkg-config --cflags anim failed (${rc}) with PKG_CONFIG_PATH=${prefix}/share/pkgconfig")
    endif()
    separate_arguments(pc_flags UNIX_COMMAND "${pc_cflags}")
    file(REAL_PATH "${prefix}/include" expected_include)
    set(found_include OFF)
    foreach(flag IN LISTS pc_flags)
      if(flag MATCHES "^-I(.*)$")
        file(REAL_PATH "${CMAKE_MATCH_1}" dir)
        if(dir STREQUAL expected_include)
          set(found_include ON)
        endif()
      endif()
    endforeach()
    if(NOT found_include)
      message(FATAL_ERROR "pkg-config --cflags anim gave '${pc_cflags}', without -I${expected_include}")
    endif()
    set(pc_exe "${WORK_DIR}/anim_consumer_pkgconfig${CMAKE_EXECUTABLE_SUFFIX}")
    run_step("building the consumer with pkg-config flags"
             "${CXX_COMPILER}" ${pc_flags} "${CONSUMER_SOURCE_DIR}/main.cpp" -o "${pc_exe}" -pthread)
    run_step("running the pkg-config consumer" "${pc_exe}")
    message(STATUS "anim consumer built with pkg-config flags: ${pc_cflags}")
  else()
    message(STATUS "pkg-config not found; the anim.pc check is skipped")
  endif()
endif()
