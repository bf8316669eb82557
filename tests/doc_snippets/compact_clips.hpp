#pragma once
#include "doc_snippets/common.hpp"

#include <anim/resource/key_reduction.hpp>

#include <cstdio>
