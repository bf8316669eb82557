#pragma once
#include "doc_snippets/common.hpp"

#include <vector>

namespace doc_context {
// The characters' controllers a frame updates.
inline std::vector<std::unique_ptr<anim::animation_controller>> controllers;
}  // namespace doc_context
