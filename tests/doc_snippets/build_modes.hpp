#pragma once
#include <anim/anim.hpp>

using my_adapter = anim::embedded_adapter;
