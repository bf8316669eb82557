#pragma once
// anim: header-only animation playback for game engines. Umbrella header.

#include <anim/core/config.hpp>
#include <anim/core/hash.hpp>
#include <anim/core/math.hpp>
#include <anim/core/status.hpp>
#include <anim/core/type_list.hpp>

#include <anim/resource/animation.hpp>
#include <anim/resource/interpolation.hpp>
#include <anim/resource/sampling.hpp>
#include <anim/resource/transform_track.hpp>
#include <anim/resource/trigger.hpp>
#include <anim/resource/value_traits.hpp>
#include <anim/resource/variant_track.hpp>
