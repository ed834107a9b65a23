// robot may include only engine/core, not engine/perception.
#include "engine/perception/supervoxels.h"
