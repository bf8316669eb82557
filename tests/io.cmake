# Importer tests (tests/io_*_test.cpp) join anim_tests; those needing an optional dependency
# compile to nothing without it (see cmake/anim_io_dependencies.cmake for the messages).
include(${PROJECT_SOURCE_DIR}/cmake/anim_io_dependencies.cmake)
if(ANIM_HAVE_ASSIMP)
  target_link_libraries(anim_tests PRIVATE assimp::assimp)
  target_compile_definitions(anim_tests PRIVATE ANIM_TEST_HAVE_ASSIMP=1)
endif()
if(ANIM_HAVE_TINYGLTF)
  target_link_libraries(anim_tests PRIVATE TinyGLTF::TinyGLTF)
  target_compile_definitions(anim_tests PRIVATE ANIM_TEST_HAVE_TINYGLTF=1)
endif()
if(ANIM_ASSIMP_MODELS_DIR)
  target_compile_definitions(anim_tests PRIVATE "ANIM_ASSIMP_MODELS_DIR=\"${ANIM_ASSIMP_MODELS_DIR}\"")
endif()
