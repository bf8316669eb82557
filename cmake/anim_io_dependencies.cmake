# Optional dependencies of the importers in include/anim/io (docs/io.md). Each one found
# sets ANIM_HAVE_<NAME> and provides an imported target; whatever needs a missing one is
# skipped with a message. Included from tests/ and benchmarks/: imported targets are
# directory-scoped, so each includer finds the packages itself; the messages appear once.
get_property(anim_io_reported GLOBAL PROPERTY ANIM_IO_DEPENDENCIES_REPORTED)
set_property(GLOBAL PROPERTY ANIM_IO_DEPENDENCIES_REPORTED ON)
function(anim_io_note text)
  if(NOT anim_io_reported)
    message(STATUS "${text}")
  endif()
endfunction()

find_package(assimp CONFIG QUIET)
if(TARGET assimp::assimp)
  set(ANIM_HAVE_ASSIMP ON)
else()
  set(ANIM_HAVE_ASSIMP OFF)
  anim_io_note("anim: assimp not found (Debian: libassimp-dev); anim/io/assimp.hpp is not tested")
endif()

# Debian ships tinygltf as a shared library with a CMake config (the implementation and its
# json/stb dependencies are compiled into it); elsewhere the header alone is enough if the
# user defines TINYGLTF_IMPLEMENTATION in one file, which we do not attempt here.
find_package(TinyGLTF CONFIG QUIET)
if(TARGET TinyGLTF::TinyGLTF)
  set(ANIM_HAVE_TINYGLTF ON)
else()
  set(ANIM_HAVE_TINYGLTF OFF)
  anim_io_note("anim: tinygltf not found (Debian: libtinygltf-dev); anim/io/gltf.hpp is not tested")
endif()

# Debian's assimp-testmodels: real files the importer tests read.
set(anim_models_hints)
foreach(prefix ${CMAKE_SYSTEM_PREFIX_PATH} ${CMAKE_PREFIX_PATH})
  list(APPEND anim_models_hints ${prefix}/share/assimp/models)
endforeach()
find_path(ANIM_ASSIMP_MODELS_DIR NAMES BVH/01_01.bvh HINTS ${anim_models_hints}
          DOC "Directory of assimp's test models (Debian: assimp-testmodels)")
if(NOT ANIM_ASSIMP_MODELS_DIR)
  anim_io_note("anim: assimp test models not found (Debian: assimp-testmodels); tests on real files skipped")
endif()
