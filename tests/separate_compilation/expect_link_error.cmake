# Links separate-compilation units to a main without any implementation unit (cmake -P).
# Passes only if each link fails for want of a function the implementation unit alone
# defines: the units must have left it to that unit (docs/build_modes.md).
#   -DCXX=... -DINCLUDE=<anim include dir> -DSOURCE_DIR=<this directory> -DWORK_DIR=...
file(MAKE_DIRECTORY ${WORK_DIR})

# expect_missing(<unit.cpp> <call in main> <program> <symbol regex> <what the message names>)
function(expect_missing unit call program symbol what)
  file(WRITE ${WORK_DIR}/${program}_main.cpp
       "#include \"scenarios.hpp\"\nint main() { return ${call}.ok ? 0 : 1; }\n")
  execute_process(COMMAND ${CXX} -std=c++20 -O1 -DANIM_SEPARATE_COMPILATION -I${INCLUDE} -I${SOURCE_DIR}
                          ${SOURCE_DIR}/${unit} ${WORK_DIR}/${program}_main.cpp -o ${WORK_DIR}/${program}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc EQUAL 0)
    message(FATAL_ERROR "${unit} linked without the implementation unit: it compiled ${what} itself")
  endif()
  if(NOT err MATCHES "undefined (reference|symbol)[^\n]*${symbol}")
    message(FATAL_ERROR "the link of ${unit} failed, but not for want of ${what}:\n${err}")
  endif()
  message(STATUS "link failed as expected: ${what} is left to the implementation unit")
endfunction()

expect_missing(walk_unit.cpp "scenario::walk()" program
               "basic_animation_controller[^\n]*::update\\(float\\)" "the controller's update()")
# The file formats: a unit writing files must miss write_compact_binary (defined only there).
expect_missing(io_write_unit.cpp "scenario::io::write_line()" io_program
               "write_compact_binary" "write_compact_binary")
