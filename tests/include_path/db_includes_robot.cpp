// db may include only engine/core and engine/cmm, not robot.
#include "robot/robot.h"
