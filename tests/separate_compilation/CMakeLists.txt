# Separate compilation (docs/build_modes.md), tested three ways:
#  - anim_separate_compilation: two user units in separate mode linked against
#    anim::anim_compiled, next to a header-only unit computing the same scenarios, and a
#    controller over the user's own policies (ANIM_EXTERN_CONTROLLER / ANIM_INSTANTIATE_CONTROLLER);
#  - anim_separate_compilation_single: the same units built from single_include/ only, with
#    this directory's implementation_unit.cpp instead of the CMake target;
#  - separate_compilation_needs_implementation: a separate-mode unit linked without any
#    implementation unit must fail to link for want of the controller, proving that the
#    separate-mode units really leave the controller to the implementation unit.
set(anim_separate_user_units walk_unit.cpp blend_unit.cpp custom_unit.cpp custom_controller.cpp header_only_unit.cpp
                             io_write_unit.cpp io_read_unit.cpp separate_compilation_test.cpp)
# Header-only, so not with the separate-mode precompiled header of ANIM_PRECOMPILE_HEADER.
set_source_files_properties(header_only_unit.cpp PROPERTIES COMPILE_OPTIONS "-UANIM_SEPARATE_COMPILATION"
                                                            SKIP_PRECOMPILE_HEADERS ON)

add_executable(anim_separate_compilation ${anim_separate_user_units})
target_link_libraries(anim_separate_compilation PRIVATE anim::anim_compiled anim_warnings doctest::doctest)
add_test(NAME anim_separate_compilation COMMAND anim_separate_compilation)

add_executable(anim_separate_compilation_single ${anim_separate_user_units} implementation_unit.cpp)
target_compile_features(anim_separate_compilation_single PRIVATE cxx_std_20)
target_include_directories(anim_separate_compilation_single PRIVATE ${ANIM_ROOT_DIR}/single_include)
target_compile_definitions(anim_separate_compilation_single PRIVATE ANIM_SEPARATE_COMPILATION)
if(TARGET glm::glm)
  target_link_libraries(anim_separate_compilation_single PRIVATE glm::glm)
endif()
target_link_libraries(anim_separate_compilation_single PRIVATE Boost::headers anim_warnings doctest::doctest)
add_test(NAME anim_separate_compilation_single COMMAND anim_separate_compilation_single)

if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  add_test(NAME separate_compilation_needs_implementation
           COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER} -DINCLUDE=${ANIM_ROOT_DIR}/include
                   -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/needs_implementation
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_link_error.cmake)
endif()
