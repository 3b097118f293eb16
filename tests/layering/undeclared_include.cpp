// Must not compile: gravel_tree does not declare handoff, so handoff's headers are not on its path.
#include "gravel/handoff/pipeline.hpp"
