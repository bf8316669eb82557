#pragma once
#include "doc_snippets/common.hpp"

#include <anim/io/ani.hpp>
#include <anim/io/bvh.hpp>

#include <cstdio>

struct aiScene;  // the synopsis names assimp's scene type
