#pragma once
#include "doc_snippets/common.hpp"

#include <anim/io/compact.hpp>
#include <anim/resource/compact/compact_build.hpp>
#include <anim/resource/key_reduction.hpp>

#include <cstdio>
