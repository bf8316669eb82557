# Configures anim as a top-level project in a fresh WORK_DIR with doctest hidden; ctest checks
# the output for the "tests disabled" message. The directory is removed first: a cached
# ANIM_BUILD_TESTS from an earlier run would skip the lookup the test is about.
file(REMOVE_RECURSE "${WORK_DIR}")
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR} -DCMAKE_DISABLE_FIND_PACKAGE_doctest=ON
                        -DANIM_BUILD_EXAMPLES=OFF -DANIM_INSTALL=OFF -DANIM_BUILD_BENCHMARKS=OFF
                        -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "CMake Error: configuring without doctest failed (${rc})")
endif()
