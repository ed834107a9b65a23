// engine never includes robot.
#include "robot/robot.h"
