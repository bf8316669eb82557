#pragma once
#include "doc_snippets/common.hpp"

namespace doc_context {
// The clips and the parameter of docs/blend_spaces.md.
inline std::shared_ptr<const anim::animation> idle, run, forward, right, left;
inline float speed = 2.75f;
}  // namespace doc_context
