// The one unit that instantiates game::controller (custom_controller.hpp).

#include "custom_controller.hpp"

ANIM_INSTANTIATE_CONTROLLER(anim::basic_embedded_adapter<anim::default_value_types>, game::policies);
