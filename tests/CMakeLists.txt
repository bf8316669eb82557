find_package(doctest REQUIRED)

# Every tests/*_test.cpp joins one doctest executable; add a file, re-run cmake, done.
file(GLOB ANIM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(anim_tests main.cpp ${ANIM_TEST_SOURCES})
target_link_libraries(anim_tests PRIVATE anim::anim anim_warnings doctest::doctest)
target_include_directories(anim_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME anim_tests COMMAND anim_tests)
