#pragma once
#include "doc_snippets/common.hpp"

namespace doc_context {
// The upper-body clip of docs/masks.md's example.
inline std::shared_ptr<const anim::animation> wave;
}  // namespace doc_context
