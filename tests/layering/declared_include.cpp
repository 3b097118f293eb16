// Must compile: gravel_tree declares particles, so its headers are on the path of whatever links tree.
#include "gravel/particles/particle_set.hpp"
