// The implementation unit of a program built from the single header in separate-compilation
// mode (docs/build_modes.md): it defines ANIM_IMPLEMENTATION and so instantiates the defaults
// that the other units only declare.

#define ANIM_IMPLEMENTATION
#include <anim/anim.hpp>
