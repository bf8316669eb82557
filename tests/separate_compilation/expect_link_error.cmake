# Links walk_unit.cpp, compiled with ANIM_SEPARATE_COMPILATION, to a main without any
# implementation unit (cmake -P). Passes only if the link fails for want of the controller's
# update(): the unit must have left its instantiation to the implementation unit.
#   -DCXX=... -DINCLUDE=<anim include dir> -DSOURCE_DIR=<this directory> -DWORK_DIR=...
file(MAKE_DIRECTORY ${WORK_DIR})
file(WRITE ${WORK_DIR}/main.cpp
     "#include \"scenarios.hpp\"\nint main() { return scenario::walk().ok ? 0 : 1; }\n")
execute_process(COMMAND ${CXX} -std=c++20 -O1 -DANIM_SEPARATE_COMPILATION -I${INCLUDE} -I${SOURCE_DIR}
                        ${SOURCE_DIR}/walk_unit.cpp ${WORK_DIR}/main.cpp -o ${WORK_DIR}/program
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "a separate-compilation unit linked without the implementation unit: it instantiated the controller itself")
endif()
if(NOT err MATCHES "undefined (reference|symbol)[^\n]*basic_animation_controller[^\n]*::update\\(float\\)")
  message(FATAL_ERROR "the link failed, but not for want of basic_animation_controller<...>::update(float):\n${err}")
endif()
message(STATUS "link failed as expected: the controller's update() is left to the implementation unit")

# The same for the file formats: a unit writing files, linked without the implementation
# unit, must miss write_compact_binary (defined only there in separate mode).
file(WRITE ${WORK_DIR}/io_main.cpp
     "#include \"scenarios.hpp\"\nint main() { return scenario::io::write_line().ok ? 0 : 1; }\n")
execute_process(COMMAND ${CXX} -std=c++20 -O1 -DANIM_SEPARATE_COMPILATION -I${INCLUDE} -I${SOURCE_DIR}
                        ${SOURCE_DIR}/io_write_unit.cpp ${WORK_DIR}/io_main.cpp -o ${WORK_DIR}/io_program
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "a separate-compilation unit linked without the implementation unit: it compiled the file formats itself")
endif()
if(NOT err MATCHES "undefined (reference|symbol)[^\n]*write_compact_binary")
  message(FATAL_ERROR "the link failed, but not for want of write_compact_binary:\n${err}")
endif()
message(STATUS "link failed as expected: write_compact_binary is left to the implementation unit")
