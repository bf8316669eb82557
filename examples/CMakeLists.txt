find_package(Threads REQUIRED)
# oneTBB is optional: with it, parallel_bones also runs bone evaluation on TBB.
find_package(TBB CONFIG QUIET)

file(GLOB ANIM_EXAMPLE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${ANIM_EXAMPLE_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE anim::anim anim_warnings Threads::Threads)
endforeach()

if(TBB_FOUND)
  target_link_libraries(parallel_bones PRIVATE TBB::tbb)
  target_compile_definitions(parallel_bones PRIVATE ANIM_EXAMPLE_HAS_TBB)
endif()
