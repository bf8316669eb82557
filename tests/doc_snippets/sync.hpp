#pragma once
#include "doc_snippets/common.hpp"
// Names the code blocks of docs/sync.md use without declaring them.
namespace doc_context {
inline std::shared_ptr<anim::animation> walk_cycle = std::make_shared<anim::animation>("walk");
inline std::shared_ptr<anim::animation> run_cycle = std::make_shared<anim::animation>("run");
}  // namespace doc_context
