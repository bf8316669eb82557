#pragma once
#include "doc_snippets/common.hpp"

// A fading policy of the user's own: the default ramp under another name.
struct my_fading : anim::linear_fading {};
