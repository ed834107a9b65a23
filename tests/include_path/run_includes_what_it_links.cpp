// server/run may include what it links: the store, the robot and the engine
// (the control: the tree of links lets allowed includes build).
#include "db/store.h"
#include "engine/explore/explorer.h"
#include "robot/robot.h"
#include "robot/sim/sim_robot.h"
#include "server/run/run.h"
